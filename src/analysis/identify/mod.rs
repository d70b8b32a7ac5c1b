//! Parameter identification: which k_s, c_s and friction make the model match a track.
//!
//! The data are a tracked sprung-mass height `z_s(t_i)` [m] (and optionally the unsprung
//! one) at the track's own times `t_i` [s], absolute heights in the track's frame. The
//! model predicts
//!
//! ```text
//! ẑ_s(t_i) = offset + z_s,model(t_i − t0)        (z_s,model held at its start for t_i < t0)
//! ẑ_u(t_i) = offset_u + z_u,model(t_i − t0)
//! ```
//!
//! where `z_s,model` is the simulated response (exact linear engine, or the nonlinear one
//! when friction, lift-off or bump stops are on) from a release of `z0` above equilibrium
//! (default) or to a given road excitation from rest. The simulation runs on a 1 kHz grid
//! (or 4× the track's rate when that is higher) and is read at `t_i − t0` by cubic Hermite
//! interpolation on positions and velocities (error ~1e-9 m, far below video noise).
//!
//! Residuals are `ẑ − z` in metres. They are minimised by Levenberg–Marquardt (the
//! `levenberg-marquardt` crate, a MINPACK port) over transformed parameters: positive
//! physical parameters as `ln p`, parameters with `bounds` as `lo + (hi − lo)·σ(u)`, and
//! `offset`, `offset_u`, `t0`, `z0` unchanged; the Jacobian is a forward difference.
//! Uncertainties come from the Jacobian at the optimum in the physical parameters:
//! `cov = s²·(JᵀJ)⁻¹` with `s² = RSS/(m − n)`, standard error `√cov_ii`, correlation
//! `cov_ij/(σ_i·σ_j)`. They are `None` when `JᵀJ` is singular (a parameter the data do not
//! determine).
//!
//! Model choice compares the linear viscous model with viscous + Coulomb friction on the
//! same data by AIC = m·ln(RSS/m) + 2n and BIC = m·ln(RSS/m) + n·ln m (Gaussian errors);
//! friction "explains the track" when the friction model's BIC is lower by more than 10
//! (very strong evidence on the Kass–Raftery scale) and its f_c_s exceeds twice its
//! standard error.
//!
//! The parts: the parameter vocabulary (`parameter`), the request and the answer
//! (`spec`), the parameter transforms (`transform`), the model under fit
//! (`residuals`), the Levenberg–Marquardt adapter (`solver`), the uncertainties
//! (`uncertainty`), the staged friction fit (`staged`) and the model choice
//! (`choice`).

mod choice;
mod parameter;
mod residuals;
mod solver;
mod spec;
mod staged;
#[cfg(test)]
mod test_support;
mod transform;
mod uncertainty;

pub use choice::{
    Candidate, Comparison, ModelChoice, compare_models, fit_or_reuse, information_criteria,
    model_choice, model_choice_specs,
};
pub use parameter::{FitParam, FittedModel};
pub use solver::fit;
pub use spec::{Estimate, FitError, FitOutcome, FitSpec, Track};
pub use staged::{fit_staged, started_from};
