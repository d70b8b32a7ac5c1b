//! Server-rendered plots (SVG and PNG) of a run and of a comparison, for reports and for
//! scripts without a plotting library. Rendering runs on a blocking thread.

use super::AppState;
use super::compare::{CompareQuery, build};
use super::error::{ApiError, ApiResult};
use super::extract::{AppPath, AppQuery};
use super::runs::not_found;
use super::samples::load_series;
use super::views::run_channels;
use crate::analysis::amplitude_spectrum;
use crate::model::channels::Channel;
use crate::plot::figures::{DEFAULT_SIZE, comparison_figure, spectrum_figure, time_figure};
use crate::plot::png::svg_to_png;
use crate::plot::{Figure, SIZE_RANGE, Series, render_svg};
use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

/// `time` (default) or `frequency`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    Time,
    Frequency,
}

#[derive(Debug, Clone, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct RunPlotQuery {
    /// Channel (default `z_s`).
    pub channel: Option<String>,
    /// `time` (default) or `frequency`.
    pub domain: Option<Domain>,
    /// Width in pixels (200–4000, default 900).
    pub width: Option<u32>,
    /// Height in pixels (200–4000, default 520).
    pub height: Option<u32>,
}

#[derive(Debug, Clone, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ComparePlotQuery {
    /// Comma-separated run ids, 2 to 8.
    pub runs: Option<String>,
    pub channel: Option<String>,
    pub reference: Option<String>,
    pub align: Option<crate::compare::AlignMode>,
    pub points: Option<usize>,
    /// `time` (default) or `frequency`.
    pub domain: Option<Domain>,
    /// Add a residual panel under the time traces (default true).
    pub residuals: Option<bool>,
    pub width: Option<u32>,
    pub height: Option<u32>,
}

fn size(width: Option<u32>, height: Option<u32>) -> ApiResult<(u32, u32)> {
    let check = |v: Option<u32>, default: u32, name: &str| match v {
        None => Ok(default),
        Some(v) if (SIZE_RANGE.0..=SIZE_RANGE.1).contains(&v) => Ok(v),
        Some(_) => Err(ApiError::bad_parameter(
            name,
            format!("{name} must be {} to {} pixels", SIZE_RANGE.0, SIZE_RANGE.1),
        )),
    };
    Ok((
        check(width, DEFAULT_SIZE.0, "width")?,
        check(height, DEFAULT_SIZE.1, "height")?,
    ))
}

/// The two encodings a plot is served in.
#[derive(Debug, Clone, Copy)]
enum Encoding {
    Svg,
    Png,
}

async fn respond(figure: Figure, encoding: Encoding) -> ApiResult<Response> {
    let body = tokio::task::spawn_blocking(move || {
        let svg = render_svg(&figure);
        match encoding {
            Encoding::Svg => Ok((svg.into_bytes(), "image/svg+xml")),
            Encoding::Png => svg_to_png(&svg).map(|png| (png, "image/png")),
        }
    })
    .await
    .map_err(|_| ApiError::internal())?;
    let (bytes, media) = body.map_err(|e| {
        tracing::error!(error = %e, "plot rendering failed");
        ApiError::internal()
    })?;
    Ok((
        [
            (header::CONTENT_TYPE, HeaderValue::from_static(media)),
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        ],
        bytes,
    )
        .into_response())
}

async fn run_figure(state: &AppState, id: &str, q: RunPlotQuery) -> ApiResult<Figure> {
    let size = size(q.width, q.height)?;
    let run = state.store.get_run(id).await.map_err(not_found("run"))?;
    let name = q.channel.as_deref().unwrap_or("z_s");
    let channel = Channel::parse(name)
        .filter(|c| *c != Channel::T && run_channels(&run).contains(c))
        .ok_or_else(|| {
            ApiError::bad_parameter("channel", format!("this run has no channel `{name}`"))
        })?;
    let series = load_series(&state.store, &run, &[Channel::T, channel]).await?;
    let (Some(t), Some(y)) = (series.channel(Channel::T), series.channel(channel)) else {
        return Err(ApiError::internal());
    };
    let offset = if run.kind == "simulation" && matches!(channel, Channel::ZS | Channel::ZU) {
        run.offset_m.unwrap_or(0.0)
    } else {
        0.0
    };
    let y: Vec<f64> = y.iter().map(|v| v + offset).collect();
    let title = format!("{} ({})", run.name, run.kind);
    match q.domain.unwrap_or(Domain::Time) {
        Domain::Time => Ok(time_figure(
            &title,
            &channel.axis_label(),
            vec![Series {
                label: String::new(),
                x: t.into_owned(),
                y,
            }],
            size,
        )),
        Domain::Frequency => {
            let s = amplitude_spectrum(&t, &y, 8192)
                .map_err(|e| ApiError::bad_parameter("channel", format!("no spectrum: {e}")))?;
            Ok(spectrum_figure(
                &title,
                &format!("amplitude of {} [{}]", channel.name(), channel.unit()),
                &s.frequencies_hz,
                vec![(String::new(), s.amplitudes_m)],
                size,
            ))
        }
    }
}

async fn compare_figure(state: &AppState, q: ComparePlotQuery) -> ApiResult<Figure> {
    let size = size(q.width, q.height)?;
    let request = CompareQuery {
        runs: q.runs,
        channel: q.channel,
        reference: q.reference,
        align: q.align,
        points: q.points,
    }
    .into_request()?;
    let compared = build(state, request).await?;
    let labels: Vec<String> = compared
        .names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if i == compared.reference {
                format!("{n} (reference)")
            } else {
                n.clone()
            }
        })
        .collect();
    let channel = compared.channel;
    let title = format!("comparison of {}", channel.name());
    Ok(match q.domain.unwrap_or(Domain::Time) {
        Domain::Time => comparison_figure(
            &title,
            &channel.axis_label(),
            &compared.comparison.grid.times(),
            labels.into_iter().zip(compared.comparison.values).collect(),
            compared.reference,
            q.residuals.unwrap_or(true),
            size,
        ),
        Domain::Frequency => {
            let spectra = compared.response.spectra;
            let series = compared
                .response
                .runs
                .iter()
                .zip(labels)
                .filter_map(|(r, label)| {
                    spectra
                        .amplitudes
                        .get(&r.compared.id)
                        .map(|a| (label, a.clone()))
                })
                .collect();
            spectrum_figure(
                &title,
                &format!("amplitude of {} [{}]", channel.name(), channel.unit()),
                &spectra.f_hz,
                series,
                size,
            )
        }
    })
}

/// A run's channel as an SVG plot (time history or spectrum).
#[utoipa::path(get, path = "/runs/{id}/plot.svg", tag = "plots",
    params(("id" = String, Path, description = "run id"), RunPlotQuery),
    responses((status = 200, content_type = "image/svg+xml", description = "the plot"),
        (status = 404, description = "no such run"), (status = 422, description = "bad query")))]
pub async fn run_plot_svg(
    State(state): State<AppState>,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<RunPlotQuery>,
) -> ApiResult<Response> {
    respond(run_figure(&state, &id, q).await?, Encoding::Svg).await
}

/// A run's channel as a PNG plot.
#[utoipa::path(get, path = "/runs/{id}/plot.png", tag = "plots",
    params(("id" = String, Path, description = "run id"), RunPlotQuery),
    responses((status = 200, content_type = "image/png", description = "the plot"),
        (status = 404, description = "no such run"), (status = 422, description = "bad query")))]
pub async fn run_plot_png(
    State(state): State<AppState>,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<RunPlotQuery>,
) -> ApiResult<Response> {
    respond(run_figure(&state, &id, q).await?, Encoding::Png).await
}

/// A comparison as an SVG plot: overlaid aligned traces with residuals, or spectra.
#[utoipa::path(get, path = "/compare/plot.svg", tag = "plots", params(ComparePlotQuery),
    responses((status = 200, content_type = "image/svg+xml", description = "the plot"),
        (status = 404, description = "unknown run"), (status = 422, description = "bad query")))]
pub async fn compare_plot_svg(
    State(state): State<AppState>,
    AppQuery(q): AppQuery<ComparePlotQuery>,
) -> ApiResult<Response> {
    respond(compare_figure(&state, q).await?, Encoding::Svg).await
}

/// A comparison as a PNG plot.
#[utoipa::path(get, path = "/compare/plot.png", tag = "plots", params(ComparePlotQuery),
    responses((status = 200, content_type = "image/png", description = "the plot"),
        (status = 404, description = "unknown run"), (status = 422, description = "bad query")))]
pub async fn compare_plot_png(
    State(state): State<AppState>,
    AppQuery(q): AppQuery<ComparePlotQuery>,
) -> ApiResult<Response> {
    respond(compare_figure(&state, q).await?, Encoding::Png).await
}
