//! Pure analysis of runs and tracks: no I/O, no async, no clock.

pub mod fit_request;
pub mod identify;
