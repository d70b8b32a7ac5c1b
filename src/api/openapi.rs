//! The OpenAPI 3 document, generated from the handlers' annotations.

use axum::Json;
use axum::response::IntoResponse;
use serde_json::{Map, Value};
use std::sync::Arc;
use utoipa::OpenApi;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "quartercar",
        description = "Results server of a 1:10 quarter-car suspension bench: simulations of the \
            linear 2-DOF model, Tracker experiments, analysis and comparison. SI units throughout; \
            displacements are deviations from static equilibrium, positive up. Errors are \
            application/problem+json with a stable `code`."
    ),
    tags(
        (name = "simulations", description = "Queue simulations of the 2-DOF model"),
        (name = "experiments", description = "Upload Tracker exports as experiment runs"),
        (name = "runs", description = "Stored runs, their samples, analysis and spectra"),
        (name = "compare", description = "Runs side by side against a reference"),
        (name = "plots", description = "SVG and PNG plots of runs and comparisons"),
        (name = "fits", description = "Identify the model's parameters from a track"),
        (name = "sweeps", description = "Simulate over a grid of parameters"),
        (name = "model", description = "Synchronous model computations: modes, design, scaling"),
        (name = "jobs", description = "Job status and cancellation"),
        (name = "service", description = "Health")
    ),
    // Enumerations that only appear in query parameters: the routes refer to them, so the
    // document must define them.
    components(schemas(crate::service::plots::Domain, crate::api::samples::SampleFormat))
)]
struct ApiDoc;

/// The document before the routes are added.
#[must_use]
pub fn base_document() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// The served document: the generated one, completed with the statuses every operation
/// can answer ([`super::contract::complete`]).
#[must_use]
pub fn document(generated: &utoipa::openapi::OpenApi) -> Value {
    let mut doc = serde_json::to_value(generated).unwrap_or_else(|_| Value::Object(Map::new()));
    super::contract::complete(&mut doc);
    doc
}

/// `GET /api/v1/openapi.json`.
pub async fn serve(doc: Arc<Value>) -> impl IntoResponse {
    Json(doc.as_ref().clone())
}
