//! quartercar: the results server of a 1:10 quarter-car suspension teaching bench.
//!
//! The pure core (`model`, `analysis`, `ingest`, `compare`, `class`, `plot`, `i18n`) has
//! no I/O, no async and no wire types. The shell around it: `wire` (request and response
//! bodies), `store` (the database), `jobs` (the durable queue and its workers), `service`
//! (the use cases), `api` and `cli` (the two front ends), `app` (assembly). Imports point one way:
//! `api`/`cli` → `service` → `jobs` → `store` → core, with `wire` beside them over the core.

/// Roles, token scopes, the acting caller and who may do what.
pub mod access;
/// Pure analysis: spectra, free decay, forced response, parameter identification.
pub mod analysis;
/// The HTTP API and pages.
pub mod api;
/// Building and running the server.
pub mod app;
/// Credential primitives: API tokens, random secrets, password hashes.
pub mod auth;
/// Engine benchmarks shared by `quartercar bench` and `benches/`.
pub mod bench;
/// The instructor's class view: statistics, team summaries, aggregates, course tables.
pub mod class;
/// The command line.
pub mod cli;
/// Comparison of runs: alignment, common grid, metrics, decimation.
pub mod compare;
/// Columnar JSON of samples, and CSV tables in the decimal-point or decimal-comma format.
pub mod export;
/// The languages of problem details: negotiation and the pt-BR catalogue of messages.
pub mod i18n;
/// The Tracker parser: uploaded bytes to the bench's time series, with diagnostics.
pub mod ingest;
/// Durable jobs (simulations, fits, sweeps) and the workers that run them.
pub mod jobs;
/// The linear 2-DOF model: parameters, excitations, exact engine, modes, responses.
pub mod model;
/// SVG and PNG plots.
pub mod plot;
/// Serving HTTP/1.1 connections: the connection cap, head timeouts and limits, drains.
pub mod server;
/// The use cases, called by the API and the command line.
pub mod service;
/// SQLite storage: migrations, runs, samples, jobs.
pub mod store;
/// Logging set-up.
pub mod telemetry;
/// Request and response bodies, and their conversion into domain values.
pub mod wire;
