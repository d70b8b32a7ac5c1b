//! The pages and their assets, embedded in the binary so it serves them offline from any
//! working directory.

use super::AppState;
use axum::Router;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

/// An embedded file: its URL path, media type and bytes.
struct Asset {
    path: &'static str,
    media_type: &'static str,
    body: &'static [u8],
}

/// Media types of the assets.
const HTML: &str = "text/html; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const TEXT: &str = "text/plain; charset=utf-8";
const SVG: &str = "image/svg+xml";

/// Declares an asset by its URL path and its file under `static/`.
macro_rules! asset {
    ($path:literal, $file:literal, $media:expr) => {
        Asset {
            path: $path,
            media_type: $media,
            body: include_bytes!(concat!("../../static/", $file)),
        }
    };
}

const ASSETS: &[Asset] = &[
    asset!("/", "index.html", HTML),
    asset!("/run", "run.html", HTML),
    asset!("/compare", "compare.html", HTML),
    asset!("/simulate", "simulate.html", HTML),
    asset!("/upload", "upload.html", HTML),
    asset!("/docs", "docs.html", HTML),
    asset!("/docs/problems", "docs.html", HTML),
    asset!("/favicon.ico", "favicon.svg", SVG),
    asset!("/static/app.css", "app.css", CSS),
    asset!("/static/docs.js", "docs.js", JS),
    asset!("/static/upload.js", "upload.js", JS),
    asset!("/static/js/common.js", "js/common.js", JS),
    asset!("/static/js/charts.js", "js/charts.js", JS),
    asset!("/static/js/analysis.js", "js/analysis.js", JS),
    asset!("/static/js/runs.js", "js/runs.js", JS),
    asset!("/static/js/run.js", "js/run.js", JS),
    asset!("/static/js/compare.js", "js/compare.js", JS),
    asset!("/static/js/simulate.js", "js/simulate.js", JS),
    asset!(
        "/static/vendor/uplot/uPlot.iife.min.js",
        "vendor/uplot/uPlot.iife.min.js",
        JS
    ),
    asset!(
        "/static/vendor/uplot/uPlot.min.css",
        "vendor/uplot/uPlot.min.css",
        CSS
    ),
    asset!("/static/vendor/uplot/LICENSE", "vendor/uplot/LICENSE", TEXT),
];

fn serve(asset: &'static Asset) -> Response {
    (
        StatusCode::OK,
        [
            (
                header::CONTENT_TYPE,
                HeaderValue::from_static(asset.media_type),
            ),
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        ],
        asset.body,
    )
        .into_response()
}

/// Routes for every embedded asset; `/` is the runs list.
pub fn router() -> Router<AppState> {
    let mut router = Router::new();
    for asset in ASSETS {
        router = router.route(asset.path, get(move || async move { serve(asset) }));
    }
    router
}
