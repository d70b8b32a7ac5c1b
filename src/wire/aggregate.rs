//! The aggregate response body: every analysed quantity of `z_s` over the runs as mean,
//! SD and 95 % interval, and the mean release-aligned track with its ±SD band. Units are
//! in each quantity's `unit`; the trace is time since release [s] against displacement
//! from rest [m].

use super::class::EstimateView;
use crate::service::aggregates::Aggregated;
use serde::Serialize;

/// One analysed quantity over the runs.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct QuantityView {
    /// `frequency_hz`, `damping_ratio`, `amplitude_m`, `phase_deg` or `rest_value_m`.
    pub name: &'static str,
    pub unit: &'static str,
    pub estimate: EstimateView,
    /// Runs without this quantity (left out of its estimate, not counted as zero).
    pub missing: usize,
}

/// The mean of the released tracks.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct MeanTraceView {
    pub tracks: usize,
    pub t_s: Vec<f64>,
    pub mean_m: Vec<f64>,
    /// Sample SD across tracks at each instant; absent for one track.
    pub sd_m: Option<Vec<f64>>,
}

/// `GET /api/v1/aggregates`.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct AggregateView {
    /// The runs aggregated, in the order read.
    pub runs: Vec<String>,
    /// The quantities at least half of the runs have.
    pub quantities: Vec<QuantityView>,
    /// Absent when no run has a release instant (forced tests).
    pub mean_trace: Option<MeanTraceView>,
}

impl From<Aggregated> for AggregateView {
    fn from(a: Aggregated) -> Self {
        Self {
            runs: a.runs.iter().map(ToString::to_string).collect(),
            quantities: a
                .quantities
                .quantities
                .into_iter()
                .map(|q| QuantityView {
                    name: q.name,
                    unit: q.unit,
                    estimate: q.estimate.into(),
                    missing: q.missing,
                })
                .collect(),
            mean_trace: a.mean_trace.map(|t| MeanTraceView {
                tracks: t.tracks,
                t_s: t.t_s,
                mean_m: t.mean_m,
                sd_m: t.sd_m,
            }),
        }
    }
}
