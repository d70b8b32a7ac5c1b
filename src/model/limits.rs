//! The accepted ranges of the linear physical parameters, in SI units (kg, N/m, N·s/m).
//!
//! Values outside them are refused by validation with the field's pointer; they are wide
//! enough for anything from a 1:10 teaching bench to a full-size vehicle.

/// Accepted masses [kg]: from a 1 mg model to a 1 000 t vehicle.
pub const MASS_RANGE_KG: (f64, f64) = (1e-6, 1e6);
/// Accepted stiffnesses [N/m].
pub const STIFFNESS_RANGE_N_M: (f64, f64) = (1e-3, 1e12);
/// Largest accepted damping [N·s/m].
pub const MAX_DAMPING_N_S_M: f64 = 1e9;
