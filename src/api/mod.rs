//! The HTTP API (JSON under `/api/v1`), its OpenAPI document and the pages.
//!
//! Each handler extracts its request (bodies through [`crate::wire`]), calls one use case
//! of [`crate::service`] and renders the answer. All errors are problem documents (see
//! [`error`]).

pub mod aggregates;
pub mod auth;
pub mod class;
pub mod compare;
mod contract;
pub mod courses;
pub mod csv;
pub mod error;
pub mod experiments;
pub mod extract;
pub mod fits;
pub mod health;
pub mod hosts;
pub mod idempotency;
pub mod jobs;
pub mod locale;
pub mod login_limit;
pub mod model;
pub mod openapi;
pub mod pages;
pub mod plots;
#[cfg(test)]
mod query_fuzz;
pub mod rules;
pub mod runs;
pub mod samples;
pub mod security;
pub mod session;
pub mod simulations;
pub mod spectrum;
mod studies;
pub mod sweeps;

use crate::service::Service;
use axum::Router;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{Request, StatusCode};
use axum::response::{IntoResponse, Response};
use error::ApiError;
use std::sync::Arc;
use std::time::Duration;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::trace::TraceLayer;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

/// Limits of the HTTP layer itself.
#[derive(Debug, Clone)]
pub struct ApiConfig {
    /// Largest JSON request body [bytes].
    pub max_body_bytes: usize,
    /// Largest uploaded Tracker file [bytes].
    pub max_upload_bytes: usize,
    /// Longest pause between two pieces of a request body (then `408 body_timeout`).
    pub body_timeout: Duration,
    /// The host names requests may name (see [`hosts`]).
    pub hosts: Arc<hosts::AllowedHosts>,
}

/// What every handler can reach.
#[derive(Clone)]
pub struct AppState {
    pub service: Service,
    pub config: Arc<ApiConfig>,
    pub auth: Arc<AuthState>,
}

/// What authentication keeps between requests.
pub struct AuthState {
    /// Personal or class mode.
    pub mode: auth::Mode,
    pub sessions: auth::SessionConfig,
    /// Sign-in attempts per address and username.
    pub logins: login_limit::LoginLimits,
}

/// A JSON answer with `status` and the `Location` of the resource it describes.
pub fn located(status: StatusCode, location: &str, body: impl serde::Serialize) -> Response {
    let mut response = (status, axum::Json(body)).into_response();
    if let Ok(location) = axum::http::HeaderValue::from_str(location) {
        response
            .headers_mut()
            .insert(axum::http::header::LOCATION, location);
    }
    response
}

/// Longest a request may take: above the 60 s of `?wait=`.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(90);

/// Answers `503 timeout` to a request not answered within [`REQUEST_TIMEOUT`] (its
/// handler is dropped).
async fn time_limit(request: axum::extract::Request, next: axum::middleware::Next) -> Response {
    match tokio::time::timeout(REQUEST_TIMEOUT, next.run(request)).await {
        Ok(response) => response,
        Err(_) => {
            tracing::warn!("a request was not answered within {REQUEST_TIMEOUT:?}");
            timed_out().into_response()
        }
    }
}

/// `503 timeout`: a request not answered within [`REQUEST_TIMEOUT`].
#[must_use]
pub fn timed_out() -> ApiError {
    ApiError::new(
        StatusCode::SERVICE_UNAVAILABLE,
        "timeout",
        "Request took too long",
        format!(
            "the server did not answer within {} s; retry, or ask for less at once",
            REQUEST_TIMEOUT.as_secs()
        ),
    )
}

/// Bounds the pauses of the request body: reading it fails with
/// `tower_http::timeout::TimeoutError` (answered `408 body_timeout`, see
/// [`extract::read_body`]) when no piece of it arrives for `after`.
async fn body_time_limit(
    State(after): State<Duration>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let request = request
        .map(|body| axum::body::Body::new(tower_http::timeout::TimeoutBody::new(after, body)));
    next.run(request).await
}

/// The routes under `/api/v1` with their OpenAPI descriptions. The upload routes have
/// their own body limit: the file limit plus room for metadata and multipart framing.
fn api_routes(config: &ApiConfig) -> OpenApiRouter<AppState> {
    let uploads = OpenApiRouter::new()
        .routes(routes!(experiments::create_experiment))
        .routes(routes!(experiments::preview_experiment))
        .layer(DefaultBodyLimit::max(
            config
                .max_upload_bytes
                .saturating_add(experiments::UPLOAD_OVERHEAD_BYTES),
        ));
    OpenApiRouter::new()
        .routes(routes!(simulations::create_simulation))
        .routes(routes!(runs::list_runs))
        .routes(routes!(runs::get_run, runs::delete_run))
        .routes(routes!(runs::get_samples))
        .routes(routes!(spectrum::get_spectrum))
        .routes(routes!(experiments::get_original))
        .routes(routes!(jobs::get_job, jobs::cancel_job))
        .routes(routes!(model::compute_modal))
        .routes(routes!(fits::create_fit, fits::list_fits))
        .routes(routes!(fits::get_fit))
        .routes(routes!(sweeps::create_sweep, sweeps::list_sweeps))
        .routes(routes!(sweeps::get_sweep))
        .routes(routes!(model::create_design))
        .routes(routes!(model::scale))
        .routes(routes!(compare::get_compare, compare::post_compare))
        .routes(routes!(plots::run_plot_svg))
        .routes(routes!(plots::run_plot_png))
        .routes(routes!(plots::compare_plot_svg))
        .routes(routes!(plots::compare_plot_png))
        .routes(routes!(
            session::get_session,
            session::create_session,
            session::delete_session
        ))
        .routes(routes!(session::set_password))
        .routes(routes!(session::list_tokens, session::create_token))
        .routes(routes!(session::revoke_token))
        .routes(routes!(courses::get_course))
        .routes(routes!(courses::get_roster, courses::post_roster))
        .routes(routes!(courses::put_release))
        .routes(routes!(courses::get_audit))
        .routes(routes!(courses::list_course_tokens))
        .routes(routes!(courses::create_bench_token))
        .routes(routes!(courses::revoke_course_token))
        .routes(routes!(aggregates::get_aggregate))
        .routes(routes!(class::get_summary))
        .routes(routes!(class::get_export))
        .routes(routes!(class::get_export_json))
        .routes(routes!(class::get_plot))
        .merge(uploads)
}

/// The whole application router and its OpenAPI document.
pub fn router(state: AppState) -> Router {
    let max_body = state.config.max_body_bytes;
    let body_timeout = state.config.body_timeout;
    let allowed_hosts = state.config.hosts.clone();
    let (router, doc) = OpenApiRouter::with_openapi(openapi::base_document())
        .nest("/api/v1", api_routes(&state.config))
        .routes(routes!(health::health))
        .routes(routes!(health::ready))
        .split_for_parts();
    let doc = Arc::new(openapi::document(&doc));
    router
        .route(
            "/api/v1/openapi.json",
            axum::routing::get(move || openapi::serve(doc.clone())),
        )
        .merge(pages::router())
        .route_layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::authenticate,
        ))
        .fallback(|| async {
            ApiError::new(
                StatusCode::NOT_FOUND,
                "not_found",
                "Not found",
                "no such route",
            )
        })
        .method_not_allowed_fallback(|| async {
            ApiError::new(
                StatusCode::METHOD_NOT_ALLOWED,
                "method_not_allowed",
                "Method not allowed",
                "this route does not take that method",
            )
        })
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            health::watch_storage,
        ))
        .with_state(state)
        .layer(DefaultBodyLimit::max(max_body))
        .layer(axum::middleware::from_fn_with_state(
            body_timeout,
            body_time_limit,
        ))
        .layer(axum::middleware::from_fn_with_state(
            allowed_hosts,
            hosts::check,
        ))
        .layer(axum::middleware::from_fn(security::headers))
        .layer(CompressionLayer::new())
        .layer(CatchPanicLayer::custom(|_panic| {
            tracing::error!("a handler panicked");
            ApiError::internal().into_response()
        }))
        .layer(axum::middleware::from_fn(time_limit))
        .layer(axum::middleware::from_fn(locale::negotiate))
        .layer(
            TraceLayer::new_for_http().make_span_with(|req: &Request<_>| {
                let matched = req
                    .extensions()
                    .get::<axum::extract::MatchedPath>()
                    .map(axum::extract::MatchedPath::as_str);
                tracing::info_span!("request", method = %req.method(), uri = %req.uri(), matched)
            }),
        )
}
