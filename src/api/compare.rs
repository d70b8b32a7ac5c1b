//! `GET|POST /api/v1/compare`: runs put side by side against a reference run, and the
//! comparison plots.
//!
//! Each run's channel is loaded (simulated displacements with a release's `offset_m` added,
//! so they are absolute heights like Tracker's), aligned to the reference (release
//! instants for two free tests, cross-correlation otherwise; rest positions matched),
//! resampled onto a common grid over the span all runs cover, and scored. The answer
//! carries what was applied, the metrics, the differences of the runs' analysed
//! frequency, damping, amplitude and phase, the aligned series decimated for display, and
//! the spectra on one frequency axis. CPU work runs on a blocking thread.

use super::AppState;
use super::error::{ApiError, ApiResult};
use super::extract::{AppJson, AppQuery};
use super::runs::not_found;
use super::samples::load_series;
use super::views::run_channels;
use crate::analysis::amplitude_spectrum;
use crate::compare::decimate::min_max_indices;
use crate::compare::resample::Grid;
use crate::compare::{AlignMode, ComparedRun, Comparison, Trace, compare};
use crate::model::channels::Channel;
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;

/// Most runs in one comparison.
pub const MAX_RUNS: usize = 8;
/// Default and largest number of display points per series.
pub const DEFAULT_POINTS: usize = 2000;
pub const MAX_POINTS: usize = 100_000;
/// Points of each spectrum in the answer.
pub const SPECTRUM_POINTS: usize = 2048;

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
    /// Display points per series (default 2000).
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
    pub points: Option<usize>,
}

impl CompareQuery {
    /// The same request as a body.
    ///
    /// # Errors
    /// `invalid_parameters` when `runs` is missing.
    pub fn into_request(self) -> ApiResult<CompareRequest> {
        let runs = self
            .runs
            .filter(|r| !r.trim().is_empty())
            .ok_or_else(|| ApiError::bad_parameter("runs", "runs is required: runs=ID,ID"))?;
        Ok(CompareRequest {
            runs: runs.split(',').map(|s| s.trim().to_string()).collect(),
            channel: self.channel,
            reference: self.reference,
            align: self.align,
            points: self.points,
        })
    }
}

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
    pub kind: String,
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
fn features(analysis: Option<&Value>) -> BTreeMap<&'static str, f64> {
    let mut out = BTreeMap::new();
    let Some(a) = analysis else { return out };
    let mut put = |key: &'static str, v: &Value| {
        if let Some(x) = v.as_f64() {
            out.insert(key, x);
        }
    };
    if !a["free"].is_null() {
        put("frequency_hz", &a["free"]["natural_frequency_hz"]);
        put("damping_ratio", &a["free"]["damping_ratio"]);
        put("amplitude_m", &a["free"]["damped_sine_fit"]["amplitude_m"]);
    }
    if !a["forced"].is_null() {
        put("frequency_hz", &a["forced"]["frequency_hz"]);
        put("amplitude_m", &a["forced"]["amplitude_m"]);
        put("phase_deg", &a["forced"]["phase_deg"]);
    }
    out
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

/// A loaded run: its row facts, the trace to compare, and its analysed quantities.
struct Loaded {
    name: String,
    kind: String,
    trace: Trace,
    features: BTreeMap<&'static str, f64>,
}

async fn load(state: &AppState, id: &str, channel: Channel) -> ApiResult<Loaded> {
    let run = state
        .store
        .get_run(id)
        .await
        .map_err(|e| not_found("run")(e).with("run", id))?;
    if !run_channels(&run).contains(&channel) {
        return Err(ApiError::bad_parameter(
            "channel",
            format!("run {id} has no channel `{}`", channel.name()),
        )
        .with("run", id));
    }
    let series = load_series(&state.store, &run, &[Channel::T, channel]).await?;
    let (t, y) = match (series.channel(Channel::T), series.channel(channel)) {
        (Some(t), Some(y)) => (t.into_owned(), y.into_owned()),
        _ => return Err(ApiError::internal()),
    };
    let analysis: Option<Value> = run
        .analysis
        .as_deref()
        .and_then(|a| serde_json::from_str(a).ok());
    let channel_analysis = analysis
        .as_ref()
        .map(|a| &a[channel.name()])
        .filter(|a| a.is_object() && a["error"].is_null());
    // A simulated release's displacements become absolute heights, like a track's.
    let offset = if run.kind == "simulation" && channel.is_position() && channel != Channel::ZR {
        run.offset_m.unwrap_or(0.0)
    } else {
        0.0
    };
    let y: Vec<f64> = y.iter().map(|v| v + offset).collect();
    let analysed_rest = channel_analysis
        .and_then(|a| a["rest_value_m"].as_f64())
        .map(|r| r + offset)
        .unwrap_or_else(|| tail_median(&y));
    // A simulation knows its release and its rest: t = 0 and the equilibrium for a release
    // or free response, the step time and height for a step (plus the rest height).
    let excitation: Option<Value> = (run.kind == "simulation")
        .then(|| {
            run.excitation
                .as_deref()
                .and_then(|e| serde_json::from_str(e).ok())
        })
        .flatten();
    let known = excitation.as_ref().and_then(|e| match e["kind"].as_str() {
        Some("release" | "none") => Some((0.0, offset)),
        Some("step") if channel.is_position() => Some((
            e["t0_s"].as_f64().unwrap_or(0.0),
            offset + e["amplitude_m"].as_f64().unwrap_or(0.0),
        )),
        _ => None,
    });
    let (release_s, rest) = match (run.kind.as_str(), known) {
        ("simulation", Some((release, rest))) => (Some(release), rest),
        ("simulation", None) => (None, analysed_rest),
        _ => (
            channel_analysis
                .filter(|a| a["test"] == "free")
                .and_then(|a| a["free"]["release_time_s"].as_f64()),
            analysed_rest,
        ),
    };
    Ok(Loaded {
        name: run.name,
        kind: run.kind,
        features: features(channel_analysis),
        trace: Trace {
            id: run.id,
            t,
            y,
            rest,
            release_s,
        },
    })
}

/// Median of the last fifth of a record: where it settled.
fn tail_median(y: &[f64]) -> f64 {
    let mut tail: Vec<f64> = y[y.len() - (y.len() / 5).max(1)..].to_vec();
    tail.sort_by(f64::total_cmp);
    tail[tail.len() / 2]
}

fn parse_channel(name: Option<&str>) -> ApiResult<Channel> {
    let name = name.unwrap_or("z_s");
    Channel::parse(name)
        .filter(|c| *c != Channel::T)
        .ok_or_else(|| ApiError::bad_parameter("channel", format!("unknown channel `{name}`")))
}

/// Everything a comparison plot or answer needs.
pub struct Compared {
    pub channel: Channel,
    pub reference: usize,
    pub names: Vec<String>,
    pub comparison: Comparison,
    pub response: CompareResponse,
}

/// Loads, aligns, resamples and scores the runs of `request`.
///
/// # Errors
/// 404 for an unknown run, 409 for one not finished, 422 for a bad request, a channel a
/// run lacks, or runs that do not overlap.
pub async fn build(state: &AppState, request: CompareRequest) -> ApiResult<Compared> {
    let channel = parse_channel(request.channel.as_deref())?;
    let ids = request.runs;
    if ids.len() < 2 || ids.len() > MAX_RUNS {
        return Err(ApiError::bad_parameter(
            "runs",
            format!("compare 2 to {MAX_RUNS} runs, got {}", ids.len()),
        ));
    }
    let reference_id = request.reference.unwrap_or_else(|| ids[0].clone());
    let reference = ids.iter().position(|i| *i == reference_id).ok_or_else(|| {
        ApiError::bad_parameter(
            "reference",
            "the reference must be one of the compared runs",
        )
    })?;
    let points = request.points.unwrap_or(DEFAULT_POINTS);
    if !(10..=MAX_POINTS).contains(&points) {
        return Err(ApiError::bad_parameter(
            "points",
            format!("points must be 10 to {MAX_POINTS}"),
        ));
    }
    let align = request.align.unwrap_or(AlignMode::Auto);
    let mut loaded = Vec::with_capacity(ids.len());
    for id in &ids {
        loaded.push(load(state, id, channel).await?);
    }
    tokio::task::spawn_blocking(move || compute(loaded, reference, channel, align, points))
        .await
        .map_err(|_| ApiError::internal())?
}

fn compute(
    loaded: Vec<Loaded>,
    reference: usize,
    channel: Channel,
    align: AlignMode,
    points: usize,
) -> ApiResult<Compared> {
    let traces: Vec<Trace> = loaded.iter().map(|l| l.trace.clone()).collect();
    let comparison = compare(&traces, reference, align).map_err(|e| {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "no_overlap",
            "Runs do not overlap",
            e.to_string(),
        )
    })?;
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
                kind: l.kind.clone(),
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

/// Compares runs given as query parameters.
#[utoipa::path(get, path = "/compare", tag = "compare", params(CompareQuery),
    responses((status = 200, body = CompareResponse),
        (status = 404, description = "unknown run"), (status = 409, description = "a run not finished"),
        (status = 422, description = "bad query, missing channel, no overlap, more than 8 runs")))]
pub async fn get_compare(
    State(state): State<AppState>,
    AppQuery(q): AppQuery<CompareQuery>,
) -> ApiResult<Json<CompareResponse>> {
    Ok(Json(build(&state, q.into_request()?).await?.response))
}

/// Compares runs given as a JSON body.
#[utoipa::path(post, path = "/compare", tag = "compare", request_body = CompareRequest,
    responses((status = 200, body = CompareResponse),
        (status = 404, description = "unknown run"), (status = 422, description = "bad request")))]
pub async fn post_compare(
    State(state): State<AppState>,
    AppJson(request): AppJson<CompareRequest>,
) -> ApiResult<Json<CompareResponse>> {
    Ok(Json(build(&state, request).await?.response))
}
