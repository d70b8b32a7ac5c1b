//! Server-rendered plots (SVG and PNG) of a run and of a comparison, for reports and for
//! scripts without a plotting library. Rendering runs on a blocking thread.

use super::AppState;
use super::error::ApiResult;
use super::extract::{Acting, AppPath, AppQuery};
use crate::plot::Figure;
use crate::service::Actor;
use crate::service::plots::{Domain, Encoding, plot_size, render};
use crate::store::RunId;
use crate::wire::compare::{CompareQuery, CompareRequest, CompareSpec};
use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct RunPlotQuery {
    /// Channel (default `z_s`).
    pub channel: Option<String>,
    /// `time` (default) or `frequency`.
    pub domain: Option<Domain>,
    /// Width in pixels (200–4000, default 900).
    #[param(minimum = 200, maximum = 4000)]
    pub width: Option<u32>,
    /// Height in pixels (200–4000, default 520).
    #[param(minimum = 200, maximum = 4000)]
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
    /// Display points per series (10–100000, default 2000).
    #[param(minimum = 10, maximum = 100_000)]
    pub points: Option<usize>,
    /// `time` (default) or `frequency`.
    pub domain: Option<Domain>,
    /// Add a residual panel under the time traces (default true).
    pub residuals: Option<bool>,
    /// Width in pixels (200–4000, default 900).
    #[param(minimum = 200, maximum = 4000)]
    pub width: Option<u32>,
    /// Height in pixels (200–4000, default 520).
    #[param(minimum = 200, maximum = 4000)]
    pub height: Option<u32>,
}

pub(super) async fn respond(figure: Figure, encoding: Encoding) -> ApiResult<Response> {
    let bytes = render(figure, encoding).await?;
    Ok((
        [
            (
                header::CONTENT_TYPE,
                HeaderValue::from_static(encoding.media_type()),
            ),
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        ],
        bytes,
    )
        .into_response())
}

async fn run_figure(
    state: &AppState,
    actor: &Actor,
    id: &str,
    q: RunPlotQuery,
) -> ApiResult<Figure> {
    let size = plot_size(q.width, q.height)?;
    Ok(state
        .service
        .run_plot(
            actor,
            &RunId::from_client(id),
            q.channel.as_deref(),
            q.domain.unwrap_or(Domain::Time),
            size,
        )
        .await?)
}

async fn compare_figure(state: &AppState, actor: &Actor, q: ComparePlotQuery) -> ApiResult<Figure> {
    let size = plot_size(q.width, q.height)?;
    let request = CompareRequest::try_from(CompareQuery {
        runs: q.runs,
        channel: q.channel,
        reference: q.reference,
        align: q.align,
        points: q.points,
    })?;
    let spec = CompareSpec::try_from(request)?;
    Ok(state
        .service
        .compare_plot(
            actor,
            &spec,
            q.domain.unwrap_or(Domain::Time),
            q.residuals.unwrap_or(true),
            size,
        )
        .await?)
}

#[utoipa::path(get, path = "/runs/{id}/plot.svg", tag = "plots",
    params(("id" = String, Path, description = "run id"), RunPlotQuery),
    responses((status = 200, content_type = "image/svg+xml", description = "the plot"),
        (status = 404, description = "no such run"), (status = 422, description = "bad query")))]
pub async fn run_plot_svg(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<RunPlotQuery>,
) -> ApiResult<Response> {
    respond(run_figure(&state, &actor, &id, q).await?, Encoding::Svg).await
}

/// A run's channel as a PNG plot.
#[utoipa::path(get, path = "/runs/{id}/plot.png", tag = "plots",
    params(("id" = String, Path, description = "run id"), RunPlotQuery),
    responses((status = 200, content_type = "image/png", description = "the plot"),
        (status = 404, description = "no such run"), (status = 422, description = "bad query")))]
pub async fn run_plot_png(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppPath(id): AppPath,
    AppQuery(q): AppQuery<RunPlotQuery>,
) -> ApiResult<Response> {
    respond(run_figure(&state, &actor, &id, q).await?, Encoding::Png).await
}

/// A comparison as an SVG plot: overlaid aligned traces with residuals, or spectra.
#[utoipa::path(get, path = "/compare/plot.svg", tag = "plots", params(ComparePlotQuery),
    responses((status = 200, content_type = "image/svg+xml", description = "the plot"),
        (status = 404, description = "unknown run"), (status = 422, description = "bad query")))]
pub async fn compare_plot_svg(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppQuery(q): AppQuery<ComparePlotQuery>,
) -> ApiResult<Response> {
    respond(compare_figure(&state, &actor, q).await?, Encoding::Svg).await
}

/// A comparison as a PNG plot.
#[utoipa::path(get, path = "/compare/plot.png", tag = "plots", params(ComparePlotQuery),
    responses((status = 200, content_type = "image/png", description = "the plot"),
        (status = 404, description = "unknown run"), (status = 422, description = "bad query")))]
pub async fn compare_plot_png(
    State(state): State<AppState>,
    Acting(actor): Acting,
    AppQuery(q): AppQuery<ComparePlotQuery>,
) -> ApiResult<Response> {
    respond(compare_figure(&state, &actor, q).await?, Encoding::Png).await
}
