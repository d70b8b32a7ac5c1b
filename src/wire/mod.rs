//! The wire: every request and response body of the API (and the spec files of the CLI),
//! as serde types with their OpenAPI schemas, and their conversion into the plain domain
//! values of the core, with the JSON pointer of each field at fault.
//!
//! Requests are read with [`parse_json`] (syntax errors keep line and column, shape
//! errors the pointer of the field), then turned into domain values by `TryFrom` or a
//! `validate` method where a server limit applies. Views turn stored runs and jobs into
//! the documents clients read.

pub mod aggregate;
pub mod class;
pub mod compare;
pub mod excitation;
pub mod experiment;
pub mod fit;
pub mod job_problem;
mod json;
pub mod model;
mod objects;
pub mod simulation;
pub mod sweep;
pub mod views;

pub use json::{JsonError, parse_json, pointer_of};
pub(crate) use objects::Objects;

use crate::model::validation::ValidationError;

/// Why a request could not be turned into domain values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
    #[error(transparent)]
    Json(#[from] JsonError),
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// A query parameter or form field at fault.
    #[error("{detail}")]
    Parameter {
        parameter: &'static str,
        detail: String,
    },
}

impl WireError {
    pub(crate) fn parameter(parameter: &'static str, detail: impl Into<String>) -> Self {
        Self::Parameter {
            parameter,
            detail: detail.into(),
        }
    }
}
