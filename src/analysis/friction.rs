//! Viscous or Coulomb decay? The shape of the peak amplitudes tells.
//!
//! Viscous damping shrinks the amplitude by a constant *ratio* per cycle,
//! a_k = a_0·e^{−δk}; dry (Coulomb) friction F_c removes a constant *step*: each half
//! cycle of a 1-DOF oscillator with stiffness k is a cosine about ±F_c/k, so successive
//! peaks on one side fall by 4F_c/k per cycle, a_k = a_0 − Δ·k, until the motion sticks.
//!
//! Both models are fitted to the reliable peaks of [`super::free_decay`] (the exponential
//! by the a²-weighted fit of ln a_k, the line by ordinary least squares) and compared by
//! the RMS of their residuals in metres. With at least three peaks, the model whose RMS
//! is under two thirds of the other's is the better fit; otherwise the decay is
//! undetermined. With bench parameters, F_c = k·Δ/4 for the body mode uses the series
//! stiffness of suspension and tire, k = k_s·k_t/(k_s + k_t) (the body bounces on both
//! springs in series); it is given only when the Coulomb model wins.

use serde::Serialize;

use super::free_decay::exponential_fit;
use super::lsq::fit_line;
use crate::model::params::Params;

/// Which decay law fits the peaks better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DecayModel {
    /// Constant ratio per cycle (viscous damping).
    Viscous,
    /// Constant step per cycle (dry friction).
    Coulomb,
    /// Fewer than three peaks, or no clear winner.
    Undetermined,
}

/// The comparison of the two decay laws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DecayClassification {
    pub better_fit: DecayModel,
    pub peaks_used: usize,
    /// RMS residual of a_0·e^{−δk} (m).
    pub viscous_rms_residual_m: f64,
    /// RMS residual of a_0 − Δ·k (m).
    pub coulomb_rms_residual_m: f64,
    /// e^{−δ}, the viscous amplitude ratio per cycle.
    pub amplitude_ratio_per_cycle: f64,
    /// Δ, the Coulomb amplitude drop per cycle (m).
    pub amplitude_drop_per_cycle_m: f64,
    /// k_s·k_t/(k_s + k_t), when params are known (N/m).
    pub series_stiffness_n_per_m: Option<f64>,
    /// F_c = k·Δ/4, when params are known and the Coulomb model wins (N).
    pub friction_force_n: Option<f64>,
}

/// Compares the decay laws on the peak heights `amplitudes_m` (one per cycle, decreasing).
pub(crate) fn classify_decay(
    amplitudes_m: &[f64],
    params: Option<&Params>,
) -> Option<DecayClassification> {
    let n = amplitudes_m.len();
    let exponential = exponential_fit(amplitudes_m)?;
    let k: Vec<f64> = (0..n).map(|k| k as f64).collect();
    let linear = fit_line(&k, amplitudes_m, None)?;
    let viscous_rms = (amplitudes_m
        .iter()
        .enumerate()
        .map(|(k, a)| (a - (exponential.intercept + exponential.slope * k as f64).exp()).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let coulomb_rms = linear.residual_rms;
    let better_fit = if n < 3 {
        DecayModel::Undetermined
    } else if coulomb_rms < 2.0 / 3.0 * viscous_rms {
        DecayModel::Coulomb
    } else if viscous_rms < 2.0 / 3.0 * coulomb_rms {
        DecayModel::Viscous
    } else {
        DecayModel::Undetermined
    };
    let drop = -linear.slope;
    let stiffness = params.map(|p| p.k_s * p.k_t / (p.k_s + p.k_t));
    Some(DecayClassification {
        better_fit,
        peaks_used: n,
        viscous_rms_residual_m: viscous_rms,
        coulomb_rms_residual_m: coulomb_rms,
        amplitude_ratio_per_cycle: exponential.slope.exp(),
        amplitude_drop_per_cycle_m: drop,
        series_stiffness_n_per_m: stiffness,
        friction_force_n: stiffness
            .filter(|_| better_fit == DecayModel::Coulomb && drop > 0.0)
            .map(|k| k * drop / 4.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometric_peaks_are_viscous_and_arithmetic_peaks_are_coulomb() {
        let geometric: Vec<f64> = (0..5).map(|k| 0.18 * 0.3f64.powi(k)).collect();
        let arithmetic: Vec<f64> = (0..5).map(|k| 0.18 - 0.03 * f64::from(k)).collect();
        assert_eq!(
            classify_decay(&geometric, None).unwrap().better_fit,
            DecayModel::Viscous
        );
        let c = classify_decay(&arithmetic, None).unwrap();
        assert_eq!(c.better_fit, DecayModel::Coulomb);
        assert!((c.amplitude_drop_per_cycle_m - 0.03).abs() < 1e-12);
        assert_eq!(
            classify_decay(&geometric[..2], None).unwrap().better_fit,
            DecayModel::Undetermined
        );
    }
}
