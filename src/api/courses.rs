//! `/api/v1/courses/{id}`: a course, its roster, its release date, its tokens and its
//! audit log (see [`crate::service::courses`] for who may do what).

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{Acting, AppJson, AppPath};
use super::session::TokenView;
use crate::access::roster::links_csv;
use crate::service::accounts::SET_PASSWORD_PATH;
use crate::service::courses::Imported;
use crate::store::{AuditEntry, Course, CourseId, RosterEntry, TokenId};
use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path, RawQuery, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};

/// A course.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CourseView {
    pub id: String,
    pub code: String,
    pub title: String,
    pub term: Option<String>,
    pub term_ends_at: Option<String>,
    /// Before this instant students see their own team's runs only.
    pub results_release_at: Option<String>,
    pub released: bool,
    pub show_team_names: bool,
}

impl From<&Course> for CourseView {
    fn from(c: &Course) -> Self {
        Self {
            id: c.id.to_string(),
            code: c.code.clone(),
            title: c.title.clone(),
            term: c.term.clone(),
            term_ends_at: c.term_ends_at.clone(),
            results_release_at: c.results_release_at.clone(),
            released: c.released,
            show_team_names: c.show_team_names,
        }
    }
}

/// One person of the roster.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RosterView {
    pub person_id: String,
    pub username: String,
    pub name: String,
    /// `student`, `ta` or `instructor`.
    pub role: &'static str,
    pub team: Option<String>,
    /// Whether the person has set a password yet.
    pub has_password: bool,
}

impl From<&RosterEntry> for RosterView {
    fn from(r: &RosterEntry) -> Self {
        Self {
            person_id: r.person.id.to_string(),
            username: r.person.username.clone(),
            name: r.person.display_name.clone(),
            role: r.role.name(),
            team: r.team.as_ref().map(|(_, name)| name.clone()),
            has_password: r.person.has_password,
        }
    }
}

/// One person enrolled from a roster.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ImportedView {
    pub person_id: String,
    pub username: String,
    pub name: String,
    /// `student`, `ta` or `instructor`.
    pub role: &'static str,
    pub team: Option<String>,
    /// The path of the person's one-time set-password link on this server (shown in this
    /// answer only); absent for someone who already has a password. The server does not
    /// know the address students reach it by, so the link is a path: prefix the server's
    /// address before handing it out.
    pub link: Option<String>,
}

impl From<&Imported> for ImportedView {
    fn from(i: &Imported) -> Self {
        Self {
            person_id: i.person.id.to_string(),
            username: i.person.username.clone(),
            name: i.line.name.clone(),
            role: i.line.role.name(),
            team: i.line.team.clone(),
            link: i
                .link
                .as_ref()
                .map(|l| format!("{SET_PASSWORD_PATH}{}", l.expose_secret())),
        }
    }
}

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ReleaseRequest {
    /// RFC 3339, or null for never.
    pub results_release_at: Option<String>,
    #[serde(default)]
    pub show_team_names: bool,
}

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BenchTokenRequest {
    /// The team's name.
    pub team: String,
    /// What the token is for (`bench PC 3`).
    pub name: String,
}

/// One line of the audit log.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct AuditView {
    pub at: String,
    pub actor: String,
    pub action: String,
    pub target: Option<String>,
    pub detail: Option<String>,
}

/// A page of the audit log, newest first.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct AuditPage {
    pub entries: Vec<AuditView>,
    /// Pass as `before` for the next page; absent on the last.
    pub next_before: Option<i64>,
}

impl From<&AuditEntry> for AuditView {
    fn from(a: &AuditEntry) -> Self {
        Self {
            at: a.at.clone(),
            actor: a.actor.clone(),
            action: a.action.clone(),
            target: a.target.clone(),
            detail: a.detail.clone(),
        }
    }
}

fn course_id(id: &str) -> CourseId {
    CourseId::from_client(id)
}

/// A course the caller is in.
#[utoipa::path(get, path = "/courses/{id}", tag = "courses",
    params(("id" = String, Path, description = "course id")),
    responses((status = 200, body = CourseView), (status = 404, description = "not a course of the caller")))]
pub async fn get_course(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<CourseView>> {
    let course = state.service.course(&actor, &course_id(&id)).await?;
    Ok(Json(CourseView::from(&course)))
}

/// The course's people (staff).
#[utoipa::path(get, path = "/courses/{id}/roster", tag = "courses",
    params(("id" = String, Path, description = "course id")),
    responses((status = 200, body = Vec<RosterView>), (status = 403, description = "students")))]
pub async fn get_roster(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<Vec<RosterView>>> {
    let roster = state.service.roster(&actor, &course_id(&id)).await?;
    Ok(Json(roster.iter().map(RosterView::from).collect()))
}

/// Enrolls a roster in the course (instructors): a `text/csv` body of
/// `username,name,team,role` lines, all or nothing. Answers each person with the path of
/// their one-time set-password link; `?format=csv` answers them as CSV
/// (`username,name,team,link`) to hand out, in the format of `decimal`.
#[utoipa::path(post, path = "/courses/{id}/roster", tag = "courses",
    params(("id" = String, Path, description = "course id"),
        ("format" = Option<String>, Query, description = "`json` (default) or `csv`"),
        ("decimal" = Option<String>, Query, description = super::csv::DECIMAL_DESCRIPTION)),
    request_body(content = String, content_type = "text/csv", description = "username,name,team,role"),
    responses((status = 201, body = Vec<ImportedView>), (status = 403, description = "below instructor"),
        (status = 415, description = "not a text/csv or text/plain body"),
        (status = 422, description = "invalid_roster: the first line at fault (`line`), nothing stored")))]
pub async fn post_roster(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    RawQuery(raw): RawQuery,
    headers: HeaderMap,
    body: Bytes,
) -> ApiResult<Response> {
    let course = course_id(&id);
    state.service.may_administer(&actor, &course)?;
    let csv = super::class::csv_query(raw.as_deref())?;
    let content_type = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    if !matches!(
        super::experiments::essence(content_type).as_str(),
        "text/csv" | "text/plain"
    ) {
        return Err(ApiError::unsupported_media_type(format!(
            "send the roster as a text/csv body, not `{content_type}`"
        )));
    }
    let text = std::str::from_utf8(&body).map_err(|_| {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid_roster",
            "Invalid roster",
            "the roster is not UTF-8 text",
        )
    })?;
    let imported = state.service.import_roster(&actor, &course, text).await?;
    let views: Vec<ImportedView> = imported.iter().map(ImportedView::from).collect();
    if let Some(format) = csv {
        let rows = views.iter().map(|v| {
            [
                v.username.as_str(),
                v.name.as_str(),
                v.team.as_deref().unwrap_or(""),
                v.link.as_deref().unwrap_or(""),
            ]
        });
        let mut response = super::csv::download(links_csv(rows, format), "links.csv");
        *response.status_mut() = StatusCode::CREATED;
        return Ok(response);
    }
    Ok((StatusCode::CREATED, Json(views)).into_response())
}

/// Sets the release instant of the course's results (instructors).
#[utoipa::path(put, path = "/courses/{id}/release", tag = "courses",
    params(("id" = String, Path, description = "course id")), request_body = ReleaseRequest,
    responses((status = 200, body = CourseView), (status = 403, description = "below instructor")))]
pub async fn put_release(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppJson(request): AppJson<ReleaseRequest>,
) -> ApiResult<Json<CourseView>> {
    let course = state
        .service
        .set_release(
            &actor,
            &course_id(&id),
            request.results_release_at.as_deref(),
            request.show_team_names,
        )
        .await?;
    Ok(Json(CourseView::from(&course)))
}

/// The course's audit log, newest first (instructors): `?before=SEQ&limit=N`.
#[utoipa::path(get, path = "/courses/{id}/audit", tag = "courses",
    params(("id" = String, Path, description = "course id")),
    responses((status = 200, body = AuditPage), (status = 403, description = "below instructor")))]
pub async fn get_audit(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    RawQuery(raw): RawQuery,
) -> ApiResult<Json<AuditPage>> {
    let (mut before, mut limit) = (None, 100_i64);
    for (key, value) in form_urlencoded::parse(raw.unwrap_or_default().as_bytes()) {
        let number = || {
            value
                .parse::<i64>()
                .ok()
                .filter(|n| *n > 0)
                .ok_or_else(|| ApiError::bad_parameter(&key, "a positive whole number"))
        };
        match key.as_ref() {
            "before" => before = Some(number()?),
            "limit" => limit = number()?.min(1000),
            _ => {
                return Err(ApiError::bad_parameter(
                    "query",
                    format!("unknown parameter `{key}`; this route takes before, limit"),
                ));
            }
        }
    }
    let entries = state
        .service
        .audit_log(&actor, &course_id(&id), before, limit)
        .await?;
    let next_before = (entries.len() as i64 == limit)
        .then(|| entries.last().map(|e| e.seq))
        .flatten();
    Ok(Json(AuditPage {
        entries: entries.iter().map(AuditView::from).collect(),
        next_before,
    }))
}

/// Every token of the course (instructors).
#[utoipa::path(get, path = "/courses/{id}/tokens", tag = "courses",
    params(("id" = String, Path, description = "course id")),
    responses((status = 200, body = Vec<TokenView>), (status = 403, description = "below instructor")))]
pub async fn list_course_tokens(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<Vec<TokenView>>> {
    let tokens = state.service.course_tokens(&actor, &course_id(&id)).await?;
    Ok(Json(tokens.iter().map(TokenView::from).collect()))
}

/// A bench token for one team (instructors); its secret is in this answer only.
#[utoipa::path(post, path = "/courses/{id}/bench-tokens", tag = "courses",
    params(("id" = String, Path, description = "course id")), request_body = BenchTokenRequest,
    responses((status = 201, body = TokenView), (status = 403, description = "below instructor"),
        (status = 422, description = "no such team")))]
pub async fn create_bench_token(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppJson(request): AppJson<BenchTokenRequest>,
) -> ApiResult<Response> {
    let name = request.name.trim();
    if name.is_empty() || name.chars().count() > 100 {
        return Err(ApiError::bad_parameter(
            "name",
            "a token's name has 1 to 100 characters",
        ));
    }
    let created = state
        .service
        .create_bench_token(&actor, &course_id(&id), request.team.trim(), name)
        .await?;
    let mut view = TokenView::from(&created.info);
    view.token = Some(created.token.expose_secret().to_string());
    Ok(super::located(
        StatusCode::CREATED,
        &format!("/api/v1/courses/{id}/tokens"),
        view,
    ))
}

/// Revokes a token of the course (instructors).
#[utoipa::path(delete, path = "/courses/{id}/tokens/{token}", tag = "courses",
    params(("id" = String, Path, description = "course id"), ("token" = String, Path, description = "token id")),
    responses((status = 200, body = TokenView), (status = 404, description = "no such token in the course")))]
pub async fn revoke_course_token(
    State(state): State<AppState>,
    Acting(actor): Acting,
    Path((id, token)): Path<(String, String)>,
) -> ApiResult<Json<TokenView>> {
    let info = state
        .service
        .revoke_course_token(&actor, &course_id(&id), &TokenId::from_client(&token))
        .await?;
    Ok(Json(TokenView::from(&info)))
}
