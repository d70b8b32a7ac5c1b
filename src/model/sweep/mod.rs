//! Parameter sweeps: a base simulation, a Cartesian grid of parameter values, and summary
//! metrics per grid point (no samples kept).
//!
//! Each varied parameter is a list of values or `{"from", "to", "steps", "scale"}` with
//! `steps` points spaced linearly or logarithmically, both ends included. Points are
//! enumerated row-major in the order `vary` names the parameters: the last one changes
//! fastest. The table's columns are the varied parameters in that order, then the
//! metrics in the order of [`Metric::ALL`] (whatever order a request lists them in).
//! Grids above [`MAX_POINTS`] points, or above [`MAX_WORK`] point-samples, are refused.
//!
//! Linear points run on the batched SIMD engine ([`super::batch`]); when the base has a
//! nonlinear term on, each point runs on the adaptive integrator and is summarised by
//! [`RunSummary::of_series`]. Modal metrics are those of the point's linear part.
//!
//! Metrics (bench scale, SI):
//! `body_f_hz`, `body_zeta`, `wheel_hop_f_hz`, `wheel_hop_zeta` (natural frequency |λ|/2π
//! and damping ratio of each mode), `a_s_rms_m_s2`, `a_s_wk_rms_m_s2` (ISO 2631-1 W_k
//! weighted), `travel_max_m`, `travel_rms_m`, `z_s_rms_m`, `z_s_max_m`,
//! `tire_load_rms_ratio` (RMS dynamic tire force / static load), `lift_off_fraction`.
//! With a `scale`, W_k is applied at full-car-equivalent frequencies (corners × λ_T in
//! bench time) and every metric is also reported at full scale as `NAME_full`.
//!
//! The parts: how one parameter is varied (`axis`), the checked sweep [`SweepSpec`]
//! (`spec`), the grid points (`points`), the metrics (`metric`) and running the sweep into
//! a [`SweepTable`] (`run`). The request body that names all this is `wire::sweep`'s.

mod axis;
mod metric;
mod points;
mod run;
mod spec;
#[cfg(test)]
mod test_support;

pub use axis::{Spacing, Vary};
pub use metric::Metric;
pub use run::{SweepTable, run_sweep, run_sweep_part};
pub use spec::{MAX_POINTS, MAX_TRACES, MAX_WORK, SweepSpec, VARIABLE};
