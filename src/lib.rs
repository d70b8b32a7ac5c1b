//! quartercar: the results server of a 1:10 quarter-car suspension teaching bench.
//!
//! The pure core (`model`, `ingest`, `analysis`, `wire`) has no I/O and no async; the shell (`store`, `sim`,
//! `api`, `app`) does the I/O around it. Imports point from the shell to the core only.

/// Pure analysis: spectra, free decay, forced response, parameter identification.
pub mod analysis;
/// The HTTP API and pages.
pub mod api;
/// Building and running the server.
pub mod app;
/// Engine benchmarks shared by `quartercar bench` and `benches/`.
pub mod bench;
/// The command line.
pub mod cli;
/// Comparison of runs: alignment, common grid, metrics, decimation.
pub mod compare;
/// Columnar JSON and CSV renderings of samples.
pub mod export;
/// The Tracker parser: uploaded bytes to the bench's time series, with diagnostics.
pub mod ingest;
/// The linear 2-DOF model: parameters, excitations, exact engine, modes, responses.
pub mod model;
/// SVG and PNG plots.
pub mod plot;
/// The worker pool that runs simulation jobs.
pub mod sim;
/// SQLite storage: migrations, runs, samples, jobs.
pub mod store;
/// Logging set-up.
pub mod telemetry;
/// JSON request bodies with error locations.
pub mod wire;
