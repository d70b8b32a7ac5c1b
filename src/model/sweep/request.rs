//! The sweep request as it arrives on the wire or in a spec file: serde types only, checked
//! by [`SweepRequest::validate`] (in `spec`).
//!
//! A varied parameter is a list of values in its own SI unit, or a range
//! `{"from", "to", "steps", "scale"}` with both ends included.

use super::metric::Metric;
use crate::model::similitude::ScaleInput;
use crate::model::spec::SimulationRequest;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Spacing of a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    Linear,
    Log,
}

/// The values of one varied parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum Vary {
    List(Vec<f64>),
    Range {
        from: f64,
        to: f64,
        steps: usize,
        #[serde(default)]
        scale: Spacing,
    },
}

/// Body of `POST /api/v1/sweeps` and of a `quartercar sweep` spec file.
#[derive(Debug, Clone, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    /// The simulation every point starts from.
    pub base: SimulationRequest,
    /// Per parameter (`m_s m_u k_s c_s k_t c_t f_c_s f_c_u`): a list of values or a range.
    #[schema(value_type = Object)]
    pub vary: BTreeMap<String, Vary>,
    /// Metrics to report (default all).
    #[serde(default)]
    pub metrics: Option<Vec<Metric>>,
    /// Report at full-car scale too, with W_k at full-car frequencies.
    #[serde(default)]
    pub scale: Option<ScaleInput>,
    /// Indices of points whose full traces are stored as runs.
    #[serde(default)]
    pub store_traces: Vec<usize>,
}
