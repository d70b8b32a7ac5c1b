//! The pages and their assets, embedded in the binary so it serves them offline from any
//! working directory.

use super::AppState;
use axum::Router;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::get;

/// An embedded file: its URL path, media type and bytes.
struct Asset {
    path: &'static str,
    media_type: &'static str,
    body: &'static [u8],
}

const ASSETS: &[Asset] = &[
    Asset {
        path: "/docs",
        media_type: "text/html; charset=utf-8",
        body: include_bytes!("../../static/docs.html"),
    },
    Asset {
        path: "/docs/problems",
        media_type: "text/html; charset=utf-8",
        body: include_bytes!("../../static/docs.html"),
    },
    Asset {
        path: "/upload",
        media_type: "text/html; charset=utf-8",
        body: include_bytes!("../../static/upload.html"),
    },
    Asset {
        path: "/static/upload.js",
        media_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../static/upload.js"),
    },
    Asset {
        path: "/static/app.css",
        media_type: "text/css; charset=utf-8",
        body: include_bytes!("../../static/app.css"),
    },
    Asset {
        path: "/static/docs.js",
        media_type: "text/javascript; charset=utf-8",
        body: include_bytes!("../../static/docs.js"),
    },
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

/// Routes for every embedded asset, and `/` to the docs for now.
pub fn router() -> Router<AppState> {
    let mut router = Router::new().route("/", get(|| async { Redirect::to("/docs") }));
    for asset in ASSETS {
        router = router.route(asset.path, get(move || async move { serve(asset) }));
    }
    router
}
