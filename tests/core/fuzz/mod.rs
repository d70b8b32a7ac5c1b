//! Property-based fuzzing of everything the server reads from outside: the Tracker parser
//! and the samples CSV beside it, every request body a lab script can send, the query
//! strings read without a database, and the roster CSV.
//!
//! Properties, for every target: nothing panics; a refusal is structured (a line and field
//! inside the file, or a JSON pointer into the body that was sent); what is accepted is
//! finite and within the documented bounds; and the work is linear in the input (timed
//! against the same input scaled up, and counted in bytes allocated).
//!
//! The targets, with their case counts:
//!
//! - `tracker`: arbitrary bytes, token soup, mutated fixtures and fixtures with flipped
//!   bytes (256 each), bytes allocated (256), an input repeated 64 times (24), exports
//!   scaled 32-fold along each of eight dimensions (12);
//! - `bodies`: simulations, excitation profiles, sweeps, fits, modal/design/scale,
//!   compare, experiment metadata, session and course bodies (256 each), sweep grids
//!   (64), documents nested past the depth limit (64);
//! - `queries`: compare and plot queries, `?wait=` and download queries, upload metadata
//!   as query parameters (512 each);
//! - `roster`: arbitrary and near-valid rosters (512 each), a roster 32 times as long (12).
//!
//! The query strings read by hand inside the API (runs and studies lists, aggregate
//! selection) are private to it and fuzzed by its own unit tests (`api::query_fuzz`).
//!
//! Case counts are modest so that the whole module runs in seconds in the debug test
//! profile, and the cases come from a fixed seed, so that every run tries the same ones.
//! Every target honours `PROPTEST_CASES`, which replaces its count, and
//! `PROPTEST_RNG_SEED`, which draws other cases:
//!
//! ```text
//! PROPTEST_CASES=5000 PROPTEST_RNG_SEED=7 cargo test --test core fuzz::
//! ```
//!
//! A failure found that way belongs in a plain `#[test]` beside the target, with the
//! minimal input proptest shrank it to.

mod bodies;
mod queries;
mod roster;
mod support;
mod tracker;
