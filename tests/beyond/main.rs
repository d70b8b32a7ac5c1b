//! Black-box tests of issue 5 (nonlinear runs, fits, sweeps, design, scaling) against the
//! real server on 127.0.0.1:0, each with a fresh SQLite file. One binary, so it links once.

mod design;
mod fits;
mod helpers;
mod nonlinear;
/// The test app shared with the API tests (this binary uses part of it).
#[path = "../api/helpers.rs"]
#[allow(dead_code)]
mod shared;
mod sweeps;
