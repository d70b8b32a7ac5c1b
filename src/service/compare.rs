//! Comparing runs against a reference run.
//!
//! Each run's channel is loaded (simulated displacements with a release's `offset_m` added,
//! so they are absolute heights like Tracker's), aligned to the reference (release
//! instants for two free tests, cross-correlation otherwise; rest positions matched),
//! resampled onto a common grid over the span all runs cover, and scored. The answer
//! carries what was applied, the metrics, the differences of the runs' analysed
//! frequency, damping, amplitude and phase, the aligned series decimated for display, and
//! the spectra on one frequency axis. CPU work runs on a blocking thread.

use super::{Actor, Service, ServiceError, blocking};
use crate::analysis::{TestKind, amplitude_spectrum};
use crate::compare::decimate::min_max_indices;
use crate::compare::resample::Grid;
use crate::compare::{AlignMode, ComparedRun, Comparison, Trace, compare};
use crate::model::channels::Channel;
use crate::model::excitation::Excitation;
use crate::store::{ChannelFacts, RunKind, RunSource, StoreError};
use crate::wire::compare::CompareSpec;
use serde::Serialize;
use std::collections::BTreeMap;

/// Points of each spectrum in the answer.
pub const SPECTRUM_POINTS: usize = 2048;
/// Most samples of a run a comparison reads: a longer run is read every k-th sample
/// (k the least that fits), before anything is copied or aligned, so eight runs of 2 M
/// samples cost what eight of 400 000 do.
pub const MAX_COMPARED_SAMPLES: usize = 400_000;

/// Analysed quantities of one run, and their differences from the reference.
#[derive(Debug, Clone, Copy, Serialize, utoipa::ToSchema)]
pub struct Difference {
    pub run: f64,
    pub reference: f64,
    /// run − reference.
    pub abs: f64,
    /// (run − reference)/|reference|; absent when the reference is 0.
    pub rel: Option<f64>,
}

/// Display series of one run: aligned times and values, decimated keeping peaks.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct DisplaySeries {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
}

/// One run in the answer.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct RunComparison {
    pub name: String,
    pub kind: RunKind,
    #[serde(flatten)]
    pub compared: ComparedRun,
    /// Differences of `frequency_hz`, `damping_ratio`, `amplitude_m`, `phase_deg` from the
    /// reference, where both analyses have them.
    pub differences: BTreeMap<&'static str, Difference>,
    pub series: DisplaySeries,
    /// Run minus reference on the common grid, decimated; absent for the reference.
    pub residual: Option<DisplaySeries>,
}

/// Spectra of every aligned run on one frequency axis.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Spectra {
    pub f_hz: Vec<f64>,
    /// Amplitudes per run id, in the channel's unit.
    pub amplitudes: BTreeMap<String, Vec<f64>>,
}

/// The answer of the compare routes.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct CompareResponse {
    pub channel: &'static str,
    pub unit: &'static str,
    pub reference: String,
    pub align: AlignMode,
    pub grid: Grid,
    pub runs: Vec<RunComparison>,
    pub spectra: Spectra,
}

/// A run's analysed quantities for the channel, from its stored analysis.
fn features(facts: Option<&ChannelFacts>) -> BTreeMap<&'static str, f64> {
    let Some(f) = facts else {
        return BTreeMap::new();
    };
    [
        ("frequency_hz", f.frequency_hz),
        ("damping_ratio", f.damping_ratio),
        ("amplitude_m", f.amplitude_m),
        ("phase_deg", f.phase_deg),
    ]
    .into_iter()
    .filter_map(|(k, v)| Some((k, v?)))
    .collect()
}

fn differences(
    run: &BTreeMap<&'static str, f64>,
    reference: &BTreeMap<&'static str, f64>,
) -> BTreeMap<&'static str, Difference> {
    run.iter()
        .filter_map(|(k, v)| {
            let r = *reference.get(k)?;
            Some((
                *k,
                Difference {
                    run: *v,
                    reference: r,
                    abs: v - r,
                    rel: (r != 0.0).then(|| (v - r) / r.abs()),
                },
            ))
        })
        .collect()
}

/// A loaded run: its name and kind, the trace to compare, and its analysed quantities.
pub(super) struct Loaded {
    name: String,
    kind: RunKind,
    pub(super) trace: Trace,
    features: BTreeMap<&'static str, f64>,
}

impl Service {
    pub(super) async fn load_compared(
        &self,
        actor: &Actor,
        id: &crate::store::RunId,
        channel: Channel,
    ) -> Result<Loaded, ServiceError> {
        let run = self.run(actor, id).await.map_err(|e| match e {
            ServiceError::NotFound { what, .. } => ServiceError::NotFound {
                what,
                id: Some(id.to_string()),
            },
            other => other,
        })?;
        if !run.channels().contains(&channel) {
            return Err(ServiceError::BadParameter {
                parameter: "channel",
                detail: format!("run {id} has no channel `{}`", channel.name()),
                run: Some(id.to_string()),
            });
        }
        let series = self.series(&run, &[Channel::T, channel], None).await?;
        let (Some(t), Some(y)) = (series.channel(Channel::T), series.channel(channel)) else {
            return Err(StoreError::NotFound.into());
        };
        let facts = run.analysis.as_ref().and_then(|a| a.channel(channel));
        // A simulated release's displacements become absolute heights, like a track's.
        let offset = if channel.is_position() && channel != Channel::ZR {
            run.offset_m().unwrap_or(0.0)
        } else {
            0.0
        };
        let stride = t.len().div_ceil(MAX_COMPARED_SAMPLES).max(1);
        let y: Vec<f64> = y.iter().step_by(stride).map(|v| v + offset).collect();
        let t: Vec<f64> = t.iter().step_by(stride).copied().collect();
        let analysed_rest = facts
            .and_then(|f| f.rest_value_m)
            .map_or_else(|| tail_median(&y), |r| r + offset);
        // A simulation knows its release and its rest: t = 0 and the equilibrium for a
        // release or free response, the step time and height for a step (plus the rest
        // height); a track's release is where its analysis found it.
        let (release_s, rest) = match &run.source {
            RunSource::Simulation(s) => match s.spec.excitation.whole() {
                Some(Excitation::None | Excitation::Release(_)) => (Some(0.0), offset),
                Some(Excitation::Step(step)) if channel.is_position() => {
                    (Some(step.t0_s), offset + step.amplitude_m)
                }
                _ => (None, analysed_rest),
            },
            RunSource::Experiment(_) => (
                facts
                    .filter(|f| f.test == Some(TestKind::Free))
                    .and_then(|f| f.release_time_s),
                analysed_rest,
            ),
        };
        Ok(Loaded {
            name: run.meta.name.clone(),
            kind: run.kind(),
            features: features(facts),
            trace: Trace {
                id: run.id.to_string(),
                t,
                y,
                rest,
                release_s,
            },
        })
    }

    /// Loads, aligns, resamples and scores the runs of `spec`.
    ///
    /// # Errors
    /// `not_found` for an unknown run, `not_ready` for one not finished, a bad parameter
    /// for a channel a run lacks, `no_overlap` for runs that share no time span.
    pub async fn compare(
        &self,
        actor: &Actor,
        spec: &CompareSpec,
    ) -> Result<Compared, ServiceError> {
        let mut loaded = Vec::with_capacity(spec.runs.len());
        for id in &spec.runs {
            loaded.push(self.load_compared(actor, id, spec.channel).await?);
        }
        let (reference, channel, align, points) =
            (spec.reference, spec.channel, spec.align, spec.points);
        blocking(move || compute(loaded, reference, channel, align, points)).await?
    }
}

/// Median of the last fifth of a record: where it settled.
fn tail_median(y: &[f64]) -> f64 {
    let mut tail: Vec<f64> = y[y.len() - (y.len() / 5).max(1)..].to_vec();
    tail.sort_by(f64::total_cmp);
    tail[tail.len() / 2]
}

/// Everything a comparison plot or answer needs.
pub struct Compared {
    pub channel: Channel,
    pub reference: usize,
    pub names: Vec<String>,
    pub comparison: Comparison,
    pub response: CompareResponse,
}

fn compute(
    loaded: Vec<Loaded>,
    reference: usize,
    channel: Channel,
    align: AlignMode,
    points: usize,
) -> Result<Compared, ServiceError> {
    let traces: Vec<Trace> = loaded.iter().map(|l| l.trace.clone()).collect();
    let comparison =
        compare(&traces, reference, align).map_err(|e| ServiceError::NoOverlap(e.to_string()))?;
    let t = comparison.grid.times();
    let mut spectra = Spectra {
        f_hz: Vec::new(),
        amplitudes: BTreeMap::new(),
    };
    for (run, values) in comparison.runs.iter().zip(&comparison.values) {
        if let Ok(s) = amplitude_spectrum(&t, values, SPECTRUM_POINTS) {
            if spectra.f_hz.is_empty() {
                spectra.f_hz = s.frequencies_hz;
            }
            spectra.amplitudes.insert(run.id.clone(), s.amplitudes_m);
        }
    }
    let runs: Vec<RunComparison> = loaded
        .iter()
        .zip(&comparison.runs)
        .zip(&comparison.values)
        .enumerate()
        .map(|(i, ((l, compared), values))| {
            let keep = min_max_indices(values, points);
            let residual = (i != reference).then(|| {
                let r: Vec<f64> = values
                    .iter()
                    .zip(&comparison.values[reference])
                    .map(|(a, b)| a - b)
                    .collect();
                let keep = min_max_indices(&r, points);
                DisplaySeries {
                    t: keep.iter().map(|&k| t[k]).collect(),
                    y: keep.iter().map(|&k| r[k]).collect(),
                }
            });
            RunComparison {
                residual,
                name: l.name.clone(),
                kind: l.kind,
                compared: compared.clone(),
                differences: differences(&l.features, &loaded[reference].features),
                series: DisplaySeries {
                    t: keep.iter().map(|&k| t[k]).collect(),
                    y: keep.iter().map(|&k| values[k]).collect(),
                },
            }
        })
        .collect();
    let response = CompareResponse {
        channel: channel.name(),
        unit: channel.unit(),
        reference: loaded[reference].trace.id.clone(),
        align,
        grid: comparison.grid,
        runs,
        spectra,
    };
    Ok(Compared {
        channel,
        reference,
        names: loaded.iter().map(|l| l.name.clone()).collect(),
        comparison,
        response,
    })
}
