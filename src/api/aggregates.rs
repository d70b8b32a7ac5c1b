//! `GET /api/v1/aggregates`: repeated runs summed up, for any caller over the runs they
//! may read (see [`crate::service::aggregates`]).

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::Acting;
use crate::service::aggregates::{MAX_AGGREGATED_RUNS, Selection};
use crate::store::RunId;
use crate::wire::aggregate::AggregateView;
use axum::Json;
use axum::extract::{RawQuery, State};

/// The query of an aggregate (`tag` may repeat).
#[derive(Debug, serde::Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct AggregateQuery {
    /// Comma-separated run ids, 1 to 200.
    pub runs: Option<String>,
    /// `KEY:VALUE`: every finished run the caller may read with all these tags; repeat
    /// for several. Give `runs` or `tag`, not both.
    pub tag: Option<String>,
}

pub(super) fn selection(raw: Option<&str>) -> ApiResult<Selection> {
    let (mut runs, mut tags) = (None, Vec::new());
    for (key, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        match key.as_ref() {
            "runs" => {
                let ids: Vec<RunId> = value
                    .split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(RunId::from_client)
                    .collect();
                if ids.is_empty() || ids.len() > MAX_AGGREGATED_RUNS {
                    return Err(ApiError::bad_parameter(
                        "runs",
                        format!("runs names 1 to {MAX_AGGREGATED_RUNS} run ids: runs=ID,ID"),
                    ));
                }
                runs = Some(ids);
            }
            "tag" => super::runs::push_tag(&mut tags, &value)?,
            other => {
                return Err(ApiError::bad_parameter(
                    "query",
                    format!("unknown parameter `{other}`; this route takes runs or tag"),
                ));
            }
        }
    }
    match (runs, tags.is_empty()) {
        (Some(ids), true) => Ok(Selection::Runs(ids)),
        (None, false) => Ok(Selection::Tags(tags)),
        (Some(_), false) => Err(ApiError::bad_parameter(
            "runs",
            "give runs or tag, not both",
        )),
        (None, true) => Err(ApiError::bad_parameter(
            "runs",
            "name the runs (runs=ID,ID) or their tags (tag=KEY:VALUE)",
        )),
    }
}

/// Mean, SD and 95 % interval of every analysed quantity of repeated runs, and their mean
/// release-aligned track with its band.
#[utoipa::path(get, path = "/aggregates", tag = "compare", params(AggregateQuery),
    responses((status = 200, body = AggregateView),
        (status = 404, description = "a named run the caller may not read"),
        (status = 409, description = "a run not finished"),
        (status = 422, description = "bad query, no runs with these tags, more than 200 runs")))]
pub async fn get_aggregate(
    State(state): State<AppState>,
    Acting(actor): Acting,
    RawQuery(raw): RawQuery,
) -> ApiResult<Json<AggregateView>> {
    let selection = selection(raw.as_deref())?;
    Ok(Json(
        state.service.aggregate(&actor, &selection).await?.into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_or_tags_but_not_both_nor_neither() {
        assert!(matches!(selection(Some("runs=a,b")), Ok(Selection::Runs(ids)) if ids.len() == 2));
        assert_eq!(
            selection(Some("tag=group:3&tag=spring:soft")).ok(),
            Some(Selection::Tags(vec![
                ("group".into(), "3".into()),
                ("spring".into(), "soft".into())
            ]))
        );
        for bad in [
            None,
            Some("runs=a&tag=g:3"),
            Some("runs="),
            Some("tag=g"),
            Some("x=1"),
        ] {
            assert!(selection(bad).is_err(), "{bad:?}");
        }
    }
}
