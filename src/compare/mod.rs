//! Comparison of runs against a reference run (pure): alignment, resampling onto a common
//! grid, error metrics, and peak-preserving decimation for display.
//!
//! Conventions: times in s, displacements in m. Each run's signal is shifted in time by
//! its lag (`t_aligned = t − lag_s`) and in height by its offset
//! (`y_aligned = y + offset_m`, the difference of rest positions, reference minus run), so
//! Tracker's absolute heights and a simulation's deviations meet on the reference's scale.

pub mod align;
pub mod decimate;
pub mod metrics;
pub mod resample;

use align::{Alignment, lag_by_cross_correlation};
use metrics::{ErrorMetrics, error_metrics};
use resample::{Grid, overlap_grid};
use serde::Serialize;

/// One run's signal and what its analysis knows about it.
#[derive(Debug, Clone)]
pub struct Trace {
    pub id: String,
    /// Sample times [s], strictly increasing.
    pub t: Vec<f64>,
    /// Values [m or the channel's unit].
    pub y: Vec<f64>,
    /// Where the signal settles [same unit as `y`]: its rest position.
    pub rest: f64,
    /// The release instant of a free test [s], if the run is one.
    pub release_s: Option<f64>,
}

/// How runs are aligned to the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum AlignMode {
    /// Release instants for free tests, cross-correlation otherwise; rest positions matched.
    Auto,
    /// Times and values as stored.
    None,
}

/// Why a comparison cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    #[error("run {id} does not overlap the reference in time once aligned")]
    NoOverlap { id: String },
    #[error("run {id} has fewer than 2 samples")]
    TooShort { id: String },
}

/// A run after alignment, with its metrics against the reference.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ComparedRun {
    pub id: String,
    /// How the lag was found: `reference`, `release`, `cross_correlation` or `none`.
    pub alignment: Alignment,
    /// Time shift subtracted from the run's times [s].
    pub lag_s: f64,
    /// Height added to the run's values (reference rest − run rest).
    pub offset_m: f64,
    /// Errors against the reference on the common grid; `None` for the reference itself.
    pub metrics: Option<ErrorMetrics>,
}

/// Every run on the common grid (full resolution), for metrics, plots and spectra.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub grid: Grid,
    pub runs: Vec<ComparedRun>,
    /// Values on `grid`, one vector per run, in the order of `runs`.
    pub values: Vec<Vec<f64>>,
}

fn aligned(trace: &Trace, lag_s: f64, offset: f64) -> (Vec<f64>, Vec<f64>) {
    (
        trace.t.iter().map(|t| t - lag_s).collect(),
        trace.y.iter().map(|y| y + offset).collect(),
    )
}

/// Compares `traces` against `traces[reference]`.
///
/// # Errors
/// When a run has too few samples or does not overlap the reference.
pub fn compare(
    traces: &[Trace],
    reference: usize,
    mode: AlignMode,
) -> Result<Comparison, CompareError> {
    for trace in traces {
        if trace.t.len() < 2 {
            return Err(CompareError::TooShort {
                id: trace.id.clone(),
            });
        }
    }
    let base = &traces[reference];
    let mut shifted = Vec::with_capacity(traces.len());
    let mut runs = Vec::with_capacity(traces.len());
    for (i, trace) in traces.iter().enumerate() {
        let (alignment, lag_s, offset_m) = if i == reference {
            (Alignment::Reference, 0.0, 0.0)
        } else {
            match mode {
                AlignMode::None => (Alignment::None, 0.0, 0.0),
                AlignMode::Auto => {
                    let offset = base.rest - trace.rest;
                    match (base.release_s, trace.release_s) {
                        (Some(r0), Some(r1)) => (Alignment::Release, r1 - r0, offset),
                        _ => (
                            Alignment::CrossCorrelation,
                            lag_by_cross_correlation(base, trace),
                            offset,
                        ),
                    }
                }
            }
        };
        shifted.push(aligned(trace, lag_s, offset_m));
        runs.push(ComparedRun {
            id: trace.id.clone(),
            alignment,
            lag_s,
            offset_m,
            metrics: None,
        });
    }
    let spans: Vec<(&[f64], &str)> = shifted
        .iter()
        .zip(traces)
        .map(|((t, _), trace)| (t.as_slice(), trace.id.as_str()))
        .collect();
    let step = base.t[1..]
        .iter()
        .zip(&base.t)
        .map(|(b, a)| b - a)
        .fold(f64::INFINITY, f64::min)
        .max(1e-9);
    let grid = overlap_grid(&spans, step).map_err(|id| CompareError::NoOverlap { id })?;
    let values: Vec<Vec<f64>> = shifted
        .iter()
        .map(|(t, y)| resample::linear(t, y, &grid))
        .collect();
    for (i, run) in runs.iter_mut().enumerate() {
        if i != reference {
            run.metrics = Some(error_metrics(&values[reference], &values[i]));
        }
    }
    Ok(Comparison { grid, runs, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decay(id: &str, t0: f64, rest: f64, n: usize, dt: f64) -> Trace {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let y = t
            .iter()
            .map(|&t| {
                let s = (t - t0).max(0.0);
                rest + 0.18 * (-2.0 * s).exp() * (2.0 * std::f64::consts::PI * 1.7 * s).cos()
            })
            .collect();
        Trace {
            id: id.into(),
            t,
            y,
            rest,
            release_s: Some(t0),
        }
    }

    #[test]
    fn release_alignment_removes_the_lag_and_the_rest_offset() {
        let reference = decay("sim", 0.0, 0.0, 1001, 0.01);
        let track = decay("track", 0.75, 0.37, 601, 1.0 / 60.0);
        let c = compare(&[reference, track], 0, AlignMode::Auto).unwrap();
        let run = &c.runs[1];
        assert_eq!(run.alignment, Alignment::Release);
        assert!((run.lag_s - 0.75).abs() < 1e-12);
        assert!((run.offset_m + 0.37).abs() < 1e-12);
        let m = run.metrics.as_ref().unwrap();
        // Only the linear interpolation of the 60 Hz track differs from the reference.
        assert!(m.rmse < 2e-3, "{m:?}");
        assert!(m.r2 > 0.99, "{m:?}");
        assert!((c.grid.start_s - 0.0).abs() < 1e-12);
        assert!(c.grid.end_s() <= 10.0 - 0.75 + 1e-9);
    }

    #[test]
    fn no_overlap_is_an_error_naming_the_run() {
        let a = decay("a", 0.0, 0.0, 100, 0.01);
        let mut b = decay("b", 0.0, 0.0, 100, 0.01);
        for t in &mut b.t {
            *t += 50.0;
        }
        let err = compare(&[a, b], 0, AlignMode::None).unwrap_err();
        assert_eq!(err, CompareError::NoOverlap { id: "b".into() });
    }
}
