//! `GET /api/v1/fits` and `GET /api/v1/sweeps`: the lists of studies, newest first, a page
//! at a time, optionally of one status.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::locale;
use super::runs::{DEFAULT_LIMIT, MAX_LIMIT, decode_cursor, encode_cursor};
use crate::service::Actor;
use crate::store::{JobKind, JobStatus, StudyFilter};
use crate::wire::views::{StudyPage, StudyView};

/// Query of the fits and sweeps lists (documentation; the query is read by
/// [`parse_study_query`], which names the parameter at fault).
#[derive(Debug, serde::Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct StudyListQuery {
    /// `queued`, `running`, `succeeded`, `failed` or `cancelled`.
    pub status: Option<String>,
    /// Page size, 1–500 (default 50).
    #[param(minimum = 1, maximum = 500)]
    pub limit: Option<i64>,
    /// Opaque cursor from the previous page's `next_cursor`.
    pub cursor: Option<String>,
}

pub(super) fn parse_study_query(raw: Option<&str>) -> ApiResult<StudyFilter> {
    let mut filter = StudyFilter {
        limit: DEFAULT_LIMIT,
        ..StudyFilter::default()
    };
    for (key, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        match key.as_ref() {
            "status" => {
                filter.status = Some(JobStatus::parse(&value).ok_or_else(|| {
                    let names: Vec<&str> = JobStatus::ALL.iter().map(|s| s.name()).collect();
                    ApiError::bad_parameter(
                        "status",
                        format!("status must be one of {}", names.join(", ")),
                    )
                })?);
            }
            "limit" => {
                filter.limit = value
                    .parse::<i64>()
                    .ok()
                    .filter(|l| (1..=MAX_LIMIT).contains(l))
                    .ok_or_else(|| {
                        ApiError::bad_parameter("limit", format!("limit must be 1 to {MAX_LIMIT}"))
                    })?;
            }
            "cursor" => {
                filter.before_seq = Some(decode_cursor(&value).ok_or_else(|| {
                    ApiError::bad_parameter("cursor", "cursor is not one this server issued")
                })?);
            }
            other => {
                return Err(ApiError::bad_parameter(
                    other,
                    format!("unknown query parameter `{other}`"),
                ));
            }
        }
    }
    Ok(filter)
}

/// The page of studies of `kind` that the raw query asks for.
pub(super) async fn list(
    state: &AppState,
    actor: &Actor,
    kind: JobKind,
    raw: Option<&str>,
) -> ApiResult<StudyPage> {
    let filter = parse_study_query(raw)?;
    let jobs = state.service.studies(actor, kind, &filter).await?;
    let next_cursor = (jobs.len() as i64 == filter.limit)
        .then(|| jobs.last().map(|j| encode_cursor(j.seq())))
        .flatten();
    Ok(StudyPage {
        studies: jobs
            .iter()
            .map(|j| StudyView::of(j, locale::current()))
            .collect(),
        next_cursor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_query_names_the_parameter_at_fault() {
        let f = parse_study_query(Some("status=failed&limit=7")).unwrap();
        assert_eq!((f.status, f.limit), (Some(JobStatus::Failed), 7));
        for (query, parameter) in [
            ("status=ok", "status"),
            ("limit=501", "limit"),
            ("page=2", "page"),
        ] {
            let e = parse_study_query(Some(query)).unwrap_err();
            assert_eq!(e.extra["parameter"], parameter, "{query}");
        }
    }
}
