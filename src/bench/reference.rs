//! A yardstick for the engine's figures: the same first-order-hold update written as a
//! plain loop, and the processor it runs on.
//!
//! A samples-per-second figure alone says little on a machine nobody has measured before.
//! The reference loop does exactly the engine's arithmetic per step (q ← Φ·q + Γ0·u_k +
//! Γ1·u_{k+1}, row by row, in the order a textbook or a C program writes it) into one
//! preallocated row of four states per sample, with no progress checks and no channels.
//! The ratio engine ÷ reference on the same machine, in the same minute, tells whether
//! the engine is as fast as straightforward compiled code there, whatever the machine.
//!
//! Two ratios are reported per case. `propagation_ratio` times the engine's own loop
//! ([`crate::model::linear::propagate`]) on the reference's inputs, into preallocated
//! outputs: like for like. `ratio` times the whole simulation, which also samples the
//! excitation, discretises the model and allocates its four output channels, work the
//! reference loop does not do (about a third of a 10 000-sample run).

use super::{CaseResult, harmonic_spec, median_time, result};
use crate::model::STATES;
use crate::model::discrete::Discrete;
use crate::model::linear::{StateSlices, propagate, simulate_all};
use serde::Serialize;
use std::time::Duration;

/// The processor the figures were measured on, as the operating system names it.
#[derive(Debug, Clone, Serialize)]
pub struct Cpu {
    /// e.g. "Intel(R) Xeon(R) Platinum 8175M CPU @ 2.50GHz"; "unknown" where not readable.
    pub model_name: String,
    /// x86 family and model numbers (e.g. 6 and 85 for Skylake-SP), where known.
    pub family: Option<u32>,
    pub model: Option<u32>,
    /// Logical processors available to this process.
    pub threads: usize,
}

impl Cpu {
    /// Reads `/proc/cpuinfo` (Linux); other systems give "unknown".
    #[must_use]
    pub fn detect() -> Self {
        let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let field = |name: &str| {
            info.lines()
                .filter_map(|line| line.split_once(':'))
                .find(|(key, _)| key.trim() == name)
                .map(|(_, value)| value.trim().to_string())
        };
        Self {
            model_name: field("model name").unwrap_or_else(|| "unknown".to_string()),
            family: field("cpu family").and_then(|v| v.parse().ok()),
            model: field("model").and_then(|v| v.parse().ok()),
            threads: std::thread::available_parallelism().map_or(1, usize::from),
        }
    }
}

/// The engine's figures on a case against the reference loop's on the same run.
#[derive(Debug, Clone, Serialize)]
pub struct EngineRatio {
    /// The engine case (e.g. `linear_single_10k`).
    pub case: String,
    /// The whole simulation (excitation, discretisation, outputs, propagation).
    pub engine_samples_per_s: f64,
    /// The engine's propagation loop alone, on the reference's inputs.
    pub propagation_samples_per_s: f64,
    pub reference_samples_per_s: f64,
    /// Whole simulation ÷ reference: 1 is as fast as the plain loop, above 1 faster.
    pub ratio: f64,
    /// Propagation ÷ reference: the engine's loop against the plain one, like for like.
    pub propagation_ratio: f64,
}

/// Propagates `q0` through `z_r` with the update of [`crate::model::linear::propagate`],
/// written plainly: Φ, Γ0 and Γ1 as arrays, each new state a row sum, every state stored
/// in `out[k]` (`out.len()` = `z_r.len()`).
pub fn reference_propagate(
    d: &Discrete,
    q0: [f64; STATES],
    z_r: &[f64],
    out: &mut [[f64; STATES]],
) {
    let phi: [[f64; STATES]; STATES] =
        std::array::from_fn(|i| std::array::from_fn(|j| d.phi[(i, j)]));
    let g0: [f64; STATES] = std::array::from_fn(|i| d.gamma0[i]);
    let g1: [f64; STATES] = std::array::from_fn(|i| d.gamma1[i]);
    let mut q = q0;
    out[0] = q;
    for k in 1..z_r.len().min(out.len()) {
        let mut next = [0.0; STATES];
        for i in 0..STATES {
            let mut sum = g0[i] * z_r[k - 1] + g1[i] * z_r[k];
            for j in 0..STATES {
                sum += phi[i][j] * q[j];
            }
            next[i] = sum;
        }
        q = next;
        out[k] = q;
    }
}

/// The single-run engine cases against the reference loop, each timed in turn.
#[must_use]
pub fn run_reference_cases(budget: Duration) -> (Vec<CaseResult>, Vec<EngineRatio>) {
    let mut cases = Vec::new();
    let mut ratios = Vec::new();
    for (engine_case, propagation_case, reference_case, rate) in [
        (
            "linear_single_10k",
            "propagation_10k",
            "reference_loop_10k",
            1000.0,
        ),
        (
            "linear_single_1m",
            "propagation_1m",
            "reference_loop_1m",
            100_000.0,
        ),
    ] {
        let spec = harmonic_spec(rate);
        let z_r = spec.excitation.sample(&spec.grid());
        let d = Discrete::new(&spec.params, spec.step_s());
        let mut out = vec![[0.0; STATES]; z_r.len()];
        let reference = median_time(budget, || {
            reference_propagate(&d, spec.initial, std::hint::black_box(&z_r), &mut out);
            std::hint::black_box(&out);
        });
        let mut states: [Vec<f64>; STATES] = std::array::from_fn(|_| vec![0.0; z_r.len()]);
        let propagation = median_time(budget, || {
            let [z_u, v_u, z_s, v_s] = &mut states;
            let out = StateSlices {
                z_u: &mut z_u[1..],
                v_u: &mut v_u[1..],
                z_s: &mut z_s[1..],
                v_s: &mut v_s[1..],
            };
            std::hint::black_box(propagate(&d, spec.initial, std::hint::black_box(&z_r), out));
        });
        let engine = median_time(budget, || {
            std::hint::black_box(simulate_all(std::hint::black_box(&spec)));
        });
        let samples = spec.n_samples as u64;
        let (reference, propagation, engine) = (
            result(reference_case, samples, reference),
            result(propagation_case, samples, propagation),
            result(engine_case, samples, engine),
        );
        ratios.push(EngineRatio {
            case: engine_case.to_string(),
            engine_samples_per_s: engine.samples_per_s,
            propagation_samples_per_s: propagation.samples_per_s,
            reference_samples_per_s: reference.samples_per_s,
            ratio: engine.samples_per_s / reference.samples_per_s,
            propagation_ratio: propagation.samples_per_s / reference.samples_per_s,
        });
        cases.extend([propagation, reference]);
    }
    (cases, ratios)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    #[test]
    fn the_reference_loop_gives_the_engines_states() {
        let spec = harmonic_spec(1000.0);
        let engine = simulate_all(&spec);
        let z_r = spec.excitation.sample(&spec.grid());
        let d = Discrete::new(&Params::TABLE1, spec.step_s());
        let mut out = vec![[0.0; STATES]; z_r.len()];
        reference_propagate(&d, spec.initial, &z_r, &mut out);
        let channels = [&engine.z_u, &engine.v_u, &engine.z_s, &engine.v_s];
        for (i, channel) in channels.into_iter().enumerate() {
            assert_eq!(channel.len(), out.len());
            let scale = channel.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale > 0.0);
            for (k, (row, b)) in out.iter().zip(channel).enumerate() {
                // The same update summed in another order: rounding apart, after 10 000 steps.
                assert!((row[i] - b).abs() <= 1e-9 * scale, "state {i}, step {k}");
            }
        }
    }

    #[test]
    fn the_cpu_is_named_and_counted() {
        let cpu = Cpu::detect();
        assert!(!cpu.model_name.is_empty());
        assert!(cpu.threads >= 1);
    }
}
