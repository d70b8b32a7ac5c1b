//! The exact linear engine: first-order-hold propagation of one parameter set.
//!
//! A single run is a chain of dependent updates, so its speed is bound by the latency of
//! one step. The loop keeps Φ, Γ0 and Γ1 in locals, writes the sums as short trees and
//! walks the input and outputs with iterators (no bounds checks, no allocation).

use super::STATES;
use super::channels::SimulatedSeries;
use super::discrete::Discrete;
use super::spec::SimSpec;
use std::ops::ControlFlow;

/// Samples propagated between two calls of the progress callback.
pub const PROGRESS_CHUNK: usize = 1 << 16;

/// The run was stopped by its progress callback.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("simulation cancelled")]
pub struct Cancelled;

/// Output slices for the four states, each as long as the input.
pub struct StateOut<'a> {
    pub z_u: &'a mut [f64],
    pub v_u: &'a mut [f64],
    pub z_s: &'a mut [f64],
    pub v_s: &'a mut [f64],
}

/// Propagates `q0` through the road samples `z_r`: `out[k]` is the state at sample k
/// (`out[0] = q0`). Returns the state at the last sample.
pub fn propagate(d: &Discrete, q0: [f64; STATES], z_r: &[f64], out: StateOut<'_>) -> [f64; STATES] {
    let n = z_r.len();
    assert!(
        out.z_u.len() == n && out.v_u.len() == n && out.z_s.len() == n && out.v_s.len() == n,
        "output slices must match the input length"
    );
    if n == 0 {
        return q0;
    }
    let p = &d.phi;
    let (p00, p01, p02, p03) = (p[(0, 0)], p[(0, 1)], p[(0, 2)], p[(0, 3)]);
    let (p10, p11, p12, p13) = (p[(1, 0)], p[(1, 1)], p[(1, 2)], p[(1, 3)]);
    let (p20, p21, p22, p23) = (p[(2, 0)], p[(2, 1)], p[(2, 2)], p[(2, 3)]);
    let (p30, p31, p32, p33) = (p[(3, 0)], p[(3, 1)], p[(3, 2)], p[(3, 3)]);
    let (a0, a1, a2, a3) = (d.gamma0[0], d.gamma0[1], d.gamma0[2], d.gamma0[3]);
    let (b0, b1, b2, b3) = (d.gamma1[0], d.gamma1[1], d.gamma1[2], d.gamma1[3]);
    let [mut x0, mut x1, mut x2, mut x3] = q0;
    out.z_u[0] = x0;
    out.v_u[0] = x1;
    out.z_s[0] = x2;
    out.v_s[0] = x3;
    let outputs = out.z_u[1..]
        .iter_mut()
        .zip(out.v_u[1..].iter_mut())
        .zip(out.z_s[1..].iter_mut())
        .zip(out.v_s[1..].iter_mut());
    for (w, (((zu, vu), zs), vs)) in z_r.windows(2).zip(outputs) {
        let (u0, u1) = (w[0], w[1]);
        let y0 = (p00 * x0 + p01 * x1) + (p02 * x2 + p03 * x3) + (a0 * u0 + b0 * u1);
        let y1 = (p10 * x0 + p11 * x1) + (p12 * x2 + p13 * x3) + (a1 * u0 + b1 * u1);
        let y2 = (p20 * x0 + p21 * x1) + (p22 * x2 + p23 * x3) + (a2 * u0 + b2 * u1);
        let y3 = (p30 * x0 + p31 * x1) + (p32 * x2 + p33 * x3) + (a3 * u0 + b3 * u1);
        (x0, x1, x2, x3) = (y0, y1, y2, y3);
        *zu = x0;
        *vu = x1;
        *zs = x2;
        *vs = x3;
    }
    [x0, x1, x2, x3]
}

/// Simulates `spec` on its grid. `control` is called with the fraction done (0–1) every
/// [`PROGRESS_CHUNK`] samples and may stop the run.
///
/// # Errors
/// [`Cancelled`] when `control` breaks.
pub fn simulate(
    spec: &SimSpec,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SimulatedSeries, Cancelled> {
    let n = spec.n_samples;
    let z_r = spec.excitation.sample(&spec.grid());
    let d = Discrete::new(&spec.params, spec.step_s());
    let mut series = SimulatedSeries::zeroed(z_r, spec.params, spec.sample_rate_hz);
    let mut q = spec.initial;
    // Chunks overlap by one sample so each starts from the previous chunk's last state.
    let mut start = 0;
    loop {
        if control(start as f64 / n as f64).is_break() {
            return Err(Cancelled);
        }
        let end = (start + PROGRESS_CHUNK).min(n);
        let s = &mut series;
        q = propagate(
            &d,
            q,
            &s.z_r[start..end],
            StateOut {
                z_u: &mut s.z_u[start..end],
                v_u: &mut s.v_u[start..end],
                z_s: &mut s.z_s[start..end],
                v_s: &mut s.v_s[start..end],
            },
        );
        if end == n {
            break;
        }
        start = end - 1;
    }
    let _ = control(1.0);
    Ok(series)
}

/// Simulates without progress reporting.
#[must_use]
pub fn simulate_all(spec: &SimSpec) -> SimulatedSeries {
    match simulate(spec, &mut |_| ControlFlow::Continue(())) {
        Ok(series) => series,
        Err(Cancelled) => unreachable!("the callback never breaks"),
    }
}
