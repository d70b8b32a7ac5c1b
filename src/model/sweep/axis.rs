//! How one parameter is varied: a list of values in its own SI unit, or a range
//! `{"from", "to", "steps", "scale"}` with both ends included, spaced linearly or
//! logarithmically.

use serde::{Deserialize, Serialize};

/// Spacing of a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    Linear,
    Log,
}

/// The values of one varied parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum Vary {
    List(Vec<f64>),
    Range {
        from: f64,
        to: f64,
        steps: usize,
        #[serde(default)]
        scale: Spacing,
    },
}
