//! The 2-DOF quarter-car model, linear and with the bench's nonlinear terms: pure code, no I/O, no async, no clock.
//!
//! Conventions used throughout the crate:
//! - SI units everywhere (m, s, kg, N/m, N·s/m, Hz). Phases are in degrees, negative is lag.
//! - Displacements are deviations from static equilibrium, positive up, so gravity drops out.
//! - The state vector is `q = [z_u, v_u, z_s, v_s]` (the paper's `[x, ẋ, y, ẏ]`):
//!   unsprung displacement and velocity, then sprung displacement and velocity.
//! - The road input is `z_r(t)`; the tire acts between the road and the unsprung mass.
//!
//! Equations of motion (the paper's (1)–(2) with tire damping `c_t` added):
//!
//! ```text
//! m_u·z̈_u + (c_s + c_t)·ż_u + (k_s + k_t)·z_u = c_s·ż_s + k_s·z_s + k_t·z_r + c_t·ż_r
//! m_s·z̈_s + c_s·ż_s + k_s·z_s = c_s·ż_u + k_s·z_u
//! ```

pub mod batch;
pub mod budget;
pub mod channels;
pub mod design;
pub mod discrete;
pub mod dopri;
pub mod engine;
pub mod excitation;
pub mod force;
pub mod grid;
pub mod iso2631;
pub mod limits;
pub mod linear;
pub mod modal;
pub mod nonlinear;
pub mod oscillator;
pub mod params;
pub mod response;
pub mod road;
pub mod series;
pub mod similitude;
pub mod smooth_road;
pub mod spec;
pub mod sweep;
pub mod terms;
pub mod trig;
pub mod validation;

/// Number of state variables: `[z_u, v_u, z_s, v_s]`.
pub const STATES: usize = 4;

/// Index of `z_u` in the state vector.
pub const Z_U: usize = 0;
/// Index of `v_u` in the state vector.
pub const V_U: usize = 1;
/// Index of `z_s` in the state vector.
pub const Z_S: usize = 2;
/// Index of `v_s` in the state vector.
pub const V_S: usize = 3;
