//! The comparison request: `GET /api/v1/compare` takes it as query parameters, `POST` as
//! a body; both become one [`CompareSpec`].

use super::WireError;
use crate::compare::AlignMode;
use crate::model::channels::Channel;
use crate::store::RunId;
use serde::Deserialize;

/// Most runs in one comparison.
pub const MAX_RUNS: usize = 8;
/// Default and largest number of display points per series.
pub const DEFAULT_POINTS: usize = 2000;
pub const MAX_POINTS: usize = 100_000;

/// The comparison as query parameters (`GET`).
#[derive(Debug, Clone, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct CompareQuery {
    /// Comma-separated run ids, 2 to 8.
    pub runs: Option<String>,
    /// Channel to compare (default `z_s`).
    pub channel: Option<String>,
    /// The reference run (default: the first).
    pub reference: Option<String>,
    /// `auto` (default) or `none`.
    pub align: Option<AlignMode>,
    /// Display points per series (10–100000, default 2000).
    #[param(minimum = 10, maximum = 100_000)]
    pub points: Option<usize>,
}

/// The comparison as a JSON body (`POST`), same fields.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    pub runs: Vec<String>,
    pub channel: Option<String>,
    pub reference: Option<String>,
    pub align: Option<AlignMode>,
    /// Display points per series (10–100000, default 2000).
    #[schema(minimum = 10, maximum = 100_000)]
    pub points: Option<usize>,
}

/// A checked comparison: which runs, which channel, against which reference.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareSpec {
    pub runs: Vec<RunId>,
    pub channel: Channel,
    /// Index of the reference in `runs`.
    pub reference: usize,
    pub align: AlignMode,
    /// Display points per series.
    pub points: usize,
}

impl TryFrom<CompareQuery> for CompareRequest {
    type Error = WireError;

    fn try_from(q: CompareQuery) -> Result<Self, WireError> {
        let runs = q
            .runs
            .filter(|r| !r.trim().is_empty())
            .ok_or_else(|| WireError::parameter("runs", "runs is required: runs=ID,ID"))?;
        Ok(Self {
            runs: runs.split(',').map(|s| s.trim().to_string()).collect(),
            channel: q.channel,
            reference: q.reference,
            align: q.align,
            points: q.points,
        })
    }
}

impl TryFrom<CompareRequest> for CompareSpec {
    type Error = WireError;

    fn try_from(r: CompareRequest) -> Result<Self, WireError> {
        let name = r.channel.as_deref().unwrap_or("z_s");
        let channel = Channel::parse(name)
            .filter(|c| *c != Channel::T)
            .ok_or_else(|| WireError::parameter("channel", format!("unknown channel `{name}`")))?;
        if r.runs.len() < 2 || r.runs.len() > MAX_RUNS {
            return Err(WireError::parameter(
                "runs",
                format!("compare 2 to {MAX_RUNS} runs, got {}", r.runs.len()),
            ));
        }
        let reference_id = r.reference.unwrap_or_else(|| r.runs[0].clone());
        let reference = r
            .runs
            .iter()
            .position(|i| *i == reference_id)
            .ok_or_else(|| {
                WireError::parameter(
                    "reference",
                    "the reference must be one of the compared runs",
                )
            })?;
        let points = r.points.unwrap_or(DEFAULT_POINTS);
        if !(10..=MAX_POINTS).contains(&points) {
            return Err(WireError::parameter(
                "points",
                format!("points must be 10 to {MAX_POINTS}"),
            ));
        }
        Ok(Self {
            runs: r.runs.iter().map(|id| RunId::from_client(id)).collect(),
            channel,
            reference,
            align: r.align.unwrap_or(AlignMode::Auto),
            points,
        })
    }
}
