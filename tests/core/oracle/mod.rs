//! The engine against independent oracles: scipy's `reference.json` (lsim with its
//! first-order hold, eigen-analysis, frequency response) and analytic properties.

mod engine_vs_scipy;
mod properties;
mod reference;
