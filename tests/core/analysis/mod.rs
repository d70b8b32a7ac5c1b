//! Accuracy and robustness of the displacement analysis.

mod common;
mod forced;
mod friction;
mod memory;
mod reference;
mod robustness;
mod synthetic_free;
mod tracker_sample;
