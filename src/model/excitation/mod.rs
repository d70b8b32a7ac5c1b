//! Road excitations `z_r(t)` and the free-vibration release, with their validation.
//!
//! Every excitation is sampled on the run's grid `t_k = k / sample_rate_hz`; the engine holds
//! the samples linearly in between (first-order hold). Displacements are in metres, positive
//! up, deviations from the static equilibrium of the bench.
//!
//! The parts: the kinds and their fields (`kinds`), their validation against the run's
//! grid (`validate`), sampling `z_r` on the grid (`sample`), the initial states and the
//! release readings (`initial`).

mod initial;
mod kinds;
mod sample;
mod validate;

pub use initial::{Initial, check_release_lift};
pub use kinds::{
    Bump, Cam, Chirp, Excitation, Harmonic, Lift, Profile, ProfileSummary, Release, Step, Sweep,
};
pub use validate::{MAX_DISPLACEMENT_M, MAX_PROFILE_POINTS};
