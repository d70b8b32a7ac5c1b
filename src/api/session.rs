//! Signing in and out of the pages, who the caller is, setting a password through a
//! one-time link, and a person's own API tokens:
//!
//! - `GET /api/v1/session`: the mode (`personal` or `class`) and, when signed in, the
//!   caller with their courses.
//! - `POST /api/v1/session` `{username, password}`: a session cookie (`HttpOnly`,
//!   `SameSite=Lax`, `Path=/`, and `Secure` with the `__Host-` name over HTTPS). Limited
//!   per client address and per username; beyond it `429` with `Retry-After`.
//! - `DELETE /api/v1/session`: signs out (the session is deleted, the cookie cleared).
//! - `POST /api/v1/account/password` `{link, password}`: spends a set-password link.
//! - `GET|POST /api/v1/account/tokens`, `DELETE /api/v1/account/tokens/{id}`: the caller's
//!   tokens; a new one's secret is in the answer to its creation only.

use super::AppState;
use super::auth::cookie;
use super::error::{ApiError, ApiResult};
use super::extract::{Acting, AppJson, AppPath};
use crate::access::{Actor, Scopes};
use crate::store::{TokenHolder, TokenId, TokenInfo};
use axum::Json;
use axum::extract::{ConnectInfo, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LoginRequest {
    pub username: String,
    pub password: String,
}

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PasswordRequest {
    /// The `link` parameter of the set-password link.
    pub link: String,
    pub password: String,
}

/// Who is calling.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct SessionView {
    /// `personal` (no accounts: everything is the local owner's) or `class`.
    pub mode: &'static str,
    pub signed_in: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub username: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub display_name: Option<String>,
    pub site_admin: bool,
    /// How the caller proved who they are: `session`, `token`, `bench_token`, or absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub credential: Option<&'static str>,
    pub courses: Vec<CourseMembershipView>,
}

#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CourseMembershipView {
    pub course_id: String,
    pub code: String,
    /// `student`, `ta` or `instructor`.
    pub role: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub team_id: Option<String>,
    pub released: bool,
}

impl SessionView {
    fn of(actor: Option<&Actor>) -> Self {
        let courses = actor
            .map(|a| {
                a.memberships()
                    .iter()
                    .map(|m| CourseMembershipView {
                        course_id: m.course.to_string(),
                        code: m.course_code.clone(),
                        role: m.role.name(),
                        team_id: m.team.as_ref().map(ToString::to_string),
                        released: m.released,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let (mode, signed_in, username, display_name, site_admin, credential) = match actor {
            Some(Actor::LocalOwner) => ("personal", true, None, None, true, None),
            Some(Actor::Person(p)) => (
                "class",
                true,
                Some(p.username.clone()),
                Some(p.display_name.clone()),
                p.site_admin,
                Some(if p.credential == crate::access::Credential::Session {
                    "session"
                } else {
                    "token"
                }),
            ),
            Some(Actor::Bench(b)) => (
                "class",
                true,
                Some(format!("token:{}", b.name)),
                None,
                false,
                Some("bench_token"),
            ),
            None => ("class", false, None, None, false, None),
        };
        Self {
            mode,
            signed_in,
            username,
            display_name,
            site_admin,
            credential,
            courses,
        }
    }
}

/// The caller (an anonymous answer when signed out).
#[utoipa::path(get, path = "/session", tag = "accounts",
    responses((status = 200, body = SessionView)))]
pub async fn get_session(actor: Option<Acting>) -> Json<SessionView> {
    Json(SessionView::of(actor.as_ref().map(|a| &a.0)))
}

fn session_cookie(state: &AppState, value: &str, max_age_s: u64) -> HeaderValue {
    let config = &state.auth.sessions;
    let secure = if config.secure { "; Secure" } else { "" };
    let cookie = format!(
        "{}={value}; Path=/; HttpOnly; SameSite=Lax; Max-Age={max_age_s}{secure}",
        config.cookie_name()
    );
    HeaderValue::from_str(&cookie).unwrap_or_else(|_| HeaderValue::from_static(""))
}

/// Signs in to the pages.
#[utoipa::path(post, path = "/session", tag = "accounts", request_body = LoginRequest,
    responses((status = 200, body = SessionView, description = "signed in; the cookie is set"),
        (status = 401, description = "unknown username or wrong password"),
        (status = 429, description = "too many attempts: see Retry-After")))]
pub async fn create_session(
    State(state): State<AppState>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
    AppJson(request): AppJson<LoginRequest>,
) -> ApiResult<Response> {
    if super::security::is_cross_site(&headers) {
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "cross_site",
            "Cross-site request",
            "signing in must come from this server's own pages",
        ));
    }
    if let Err(wait_s) = state.auth.logins.check(peer.ip(), &request.username) {
        let mut err = ApiError::new(
            StatusCode::TOO_MANY_REQUESTS,
            "too_many_attempts",
            "Too many sign-in attempts",
            format!("too many sign-in attempts: try again in {wait_s} s"),
        );
        err.retry_after_s = Some(wait_s);
        return Err(err);
    }
    let lifetime = state.auth.sessions.absolute;
    let session = state
        .service
        .login(&request.username, &request.password, lifetime)
        .await?;
    let actor = state
        .service
        .session_actor(&session.person)
        .await
        .map_err(ApiError::from)?;
    let mut response = Json(SessionView::of(Some(&actor))).into_response();
    response.headers_mut().insert(
        header::SET_COOKIE,
        session_cookie(&state, session.secret.expose_secret(), lifetime.as_secs()),
    );
    Ok(response)
}

/// Signs out.
#[utoipa::path(delete, path = "/session", tag = "accounts",
    responses((status = 204, description = "signed out; the cookie is cleared")))]
pub async fn delete_session(
    State(state): State<AppState>,
    Acting(actor): Acting,
    headers: HeaderMap,
) -> ApiResult<Response> {
    if let Some(secret) = cookie(&headers, state.auth.sessions.cookie_name()) {
        state.service.logout(&actor, secret).await?;
    }
    let mut response = StatusCode::NO_CONTENT.into_response();
    response
        .headers_mut()
        .insert(header::SET_COOKIE, session_cookie(&state, "", 0));
    Ok(response)
}

/// Sets a password through a one-time link.
#[utoipa::path(post, path = "/account/password", tag = "accounts",
    request_body = PasswordRequest,
    responses((status = 204, description = "the password is set; sign in with it"),
        (status = 404, description = "unknown, used or expired link"),
        (status = 422, description = "a password outside the rules")))]
pub async fn set_password(
    State(state): State<AppState>,
    AppJson(request): AppJson<PasswordRequest>,
) -> ApiResult<StatusCode> {
    state
        .service
        .set_password(&request.link, &request.password)
        .await?;
    Ok(StatusCode::NO_CONTENT)
}

#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TokenRequest {
    /// What the token is for (`lab PC`, `analysis notebook`).
    pub name: String,
    /// Space-separated scopes (`runs:read runs:write`); default `runs:read runs:write`,
    /// never more than the caller holds.
    pub scopes: Option<String>,
    /// RFC 3339; default: the end of the course's term.
    pub expires_at: Option<String>,
}

/// A token as listed (never its secret).
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct TokenView {
    pub id: String,
    pub name: String,
    /// `qc_` and the token's first characters, to tell tokens apart.
    pub prefix: String,
    pub scopes: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub team: Option<String>,
    pub created_at: String,
    pub expires_at: Option<String>,
    pub last_used_at: Option<String>,
    pub revoked_at: Option<String>,
    /// The token itself: only in the answer that created it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub token: Option<String>,
}

impl From<&TokenInfo> for TokenView {
    fn from(t: &TokenInfo) -> Self {
        Self {
            id: t.id.to_string(),
            name: t.name.clone(),
            prefix: format!("qc_{}", t.lookup),
            scopes: t.scopes.to_string(),
            team: match &t.holder {
                TokenHolder::Team { name, .. } => Some(name.clone()),
                TokenHolder::Person { .. } => None,
            },
            created_at: t.created_at.clone(),
            expires_at: t.expires_at.clone(),
            last_used_at: t.last_used_at.clone(),
            revoked_at: t.revoked_at.clone(),
            token: None,
        }
    }
}

/// The caller's tokens.
#[utoipa::path(get, path = "/account/tokens", tag = "accounts",
    responses((status = 200, body = Vec<TokenView>)))]
pub async fn list_tokens(
    State(state): State<AppState>,
    Acting(actor): Acting,
) -> ApiResult<Json<Vec<TokenView>>> {
    let tokens = state.service.my_tokens(&actor).await?;
    Ok(Json(tokens.iter().map(TokenView::from).collect()))
}

/// Creates a token for the caller; its secret is shown in this answer only.
#[utoipa::path(post, path = "/account/tokens", tag = "accounts", request_body = TokenRequest,
    responses((status = 201, body = TokenView), (status = 422, description = "bad scopes or expiry")))]
pub async fn create_token(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppJson(request): AppJson<TokenRequest>,
) -> ApiResult<Response> {
    let name = request.name.trim();
    if name.is_empty() || name.chars().count() > 100 {
        return Err(ApiError::bad_parameter(
            "name",
            "a token's name has 1 to 100 characters",
        ));
    }
    let scopes = match request.scopes.as_deref() {
        None => Scopes::RUNS,
        Some(text) => Scopes::parse(text).map_err(|bad| {
            ApiError::bad_parameter(
                "scopes",
                format!("unknown scope `{bad}`; scopes: runs:read, runs:write, course:admin"),
            )
        })?,
    };
    let created = state
        .service
        .create_my_token(&actor, name, scopes, request.expires_at.as_deref())
        .await?;
    let mut view = TokenView::from(&created.info);
    view.token = Some(created.token.expose_secret().to_string());
    Ok(super::located(
        StatusCode::CREATED,
        "/api/v1/account/tokens",
        view,
    ))
}

/// Revokes one of the caller's tokens.
#[utoipa::path(delete, path = "/account/tokens/{id}", tag = "accounts",
    params(("id" = String, Path, description = "token id")),
    responses((status = 200, body = TokenView), (status = 404, description = "not the caller's token")))]
pub async fn revoke_token(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
) -> ApiResult<Json<TokenView>> {
    let info = state
        .service
        .revoke_my_token(&actor, &TokenId::from_client(&id))
        .await?;
    Ok(Json(TokenView::from(&info)))
}
