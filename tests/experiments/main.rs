//! Black-box tests of the experiments API against the real server on 127.0.0.1:0 with a
//! fresh SQLite file per test (one test binary).

mod helpers;
mod rejections;
/// The test app shared with the API tests (this binary uses part of it).
#[path = "../api/helpers.rs"]
#[allow(dead_code)]
mod shared;
mod simulated;
mod uploads;
