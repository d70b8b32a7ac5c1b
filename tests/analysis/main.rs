//! Accuracy and robustness tests of the displacement analysis (one test binary).

mod common;
mod forced;
mod friction;
mod reference;
mod robustness;
mod synthetic_free;
mod tracker_sample;
