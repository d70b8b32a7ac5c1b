//! quartercar: the results server of a 1:10 quarter-car suspension teaching bench.
//!
//! The pure core (`model`, `wire`) has no I/O and no async; the shell (`store`, `sim`,
//! `api`, `app`) does the I/O around it. Imports point from the shell to the core only.

/// The linear 2-DOF model: parameters, excitations, exact engine, modes, responses.
pub mod model;
/// JSON request bodies with error locations.
pub mod wire;
