//! The exact linear engine: first-order-hold propagation of one parameter set.
//!
//! A single run is a chain of dependent updates, so its speed is bound by the latency of
//! one step. The loop keeps Φ, Γ0 and Γ1 in locals, writes the sums as short trees and
//! walks the input and the preallocated outputs with iterators, writing each state in
//! place (no bounds checks, no allocation, no length kept up to date per sample).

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

/// The four state series being written, one slice each: `z_r.len() − 1` samples after
/// the state the propagation starts from.
pub struct StateSlices<'a> {
    pub z_u: &'a mut [f64],
    pub v_u: &'a mut [f64],
    pub z_s: &'a mut [f64],
    pub v_s: &'a mut [f64],
}

/// Propagates `q0` through the road samples `z_r`, writing the state after each of the
/// `z_r.len() − 1` steps to `out` (steps beyond the shortest slice are not taken).
/// Returns the last state.
pub fn propagate(
    d: &Discrete,
    q0: [f64; STATES],
    z_r: &[f64],
    out: StateSlices<'_>,
) -> [f64; STATES] {
    let p = &d.phi;
    let (p00, p01, p02, p03) = (p[(0, 0)], p[(0, 1)], p[(0, 2)], p[(0, 3)]);
    let (p10, p11, p12, p13) = (p[(1, 0)], p[(1, 1)], p[(1, 2)], p[(1, 3)]);
    let (p20, p21, p22, p23) = (p[(2, 0)], p[(2, 1)], p[(2, 2)], p[(2, 3)]);
    let (p30, p31, p32, p33) = (p[(3, 0)], p[(3, 1)], p[(3, 2)], p[(3, 3)]);
    let (a0, a1, a2, a3) = (d.gamma0[0], d.gamma0[1], d.gamma0[2], d.gamma0[3]);
    let (b0, b1, b2, b3) = (d.gamma1[0], d.gamma1[1], d.gamma1[2], d.gamma1[3]);
    let [mut x0, mut x1, mut x2, mut x3] = q0;
    let outputs = out
        .z_u
        .iter_mut()
        .zip(out.v_u.iter_mut())
        .zip(out.z_s.iter_mut().zip(out.v_s.iter_mut()));
    for (w, ((z_u, v_u), (z_s, v_s))) in z_r.windows(2).zip(outputs) {
        let (u0, u1) = (w[0], w[1]);
        // The input terms do not depend on the state: added last, they stay off the chain.
        let y0 = (p00 * x0 + p01 * x1) + (p02 * x2 + p03 * x3) + (a0 * u0 + b0 * u1);
        let y1 = (p10 * x0 + p11 * x1) + (p12 * x2 + p13 * x3) + (a1 * u0 + b1 * u1);
        let y2 = (p20 * x0 + p21 * x1) + (p22 * x2 + p23 * x3) + (a2 * u0 + b2 * u1);
        let y3 = (p30 * x0 + p31 * x1) + (p32 * x2 + p33 * x3) + (a3 * u0 + b3 * u1);
        (x0, x1, x2, x3) = (y0, y1, y2, y3);
        (*z_u, *v_u, *z_s, *v_s) = (x0, x1, x2, x3);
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
    let q0 = spec.initial;
    // Zeroed up front (fresh pages from the allocator) and written in place.
    let mut states: [Vec<f64>; STATES] = std::array::from_fn(|i| {
        let mut v = vec![0.0; n.max(1)];
        v[0] = q0[i];
        v
    });
    let mut q = q0;
    // Chunks overlap by one sample: each step needs the road at both of its ends.
    let mut start = 0;
    while start + 1 < n {
        if control(start as f64 / n as f64).is_break() {
            return Err(Cancelled);
        }
        let end = (start + PROGRESS_CHUNK).min(n - 1);
        let [z_u, v_u, z_s, v_s] = &mut states;
        let after = start + 1..=end;
        let out = StateSlices {
            z_u: &mut z_u[after.clone()],
            v_u: &mut v_u[after.clone()],
            z_s: &mut z_s[after.clone()],
            v_s: &mut v_s[after],
        };
        q = propagate(&d, q, &z_r[start..=end], out);
        start = end;
    }
    let _ = control(1.0);
    let [z_u, v_u, z_s, v_s] = states;
    Ok(SimulatedSeries {
        z_r,
        z_u,
        v_u,
        z_s,
        v_s,
        z_r_dot: Vec::new(),
        params: spec.params,
        terms: super::terms::Terms::NONE,
        sample_rate_hz: spec.sample_rate_hz,
        n_samples: n,
        first_sample: 0,
    })
}

/// Simulates without progress reporting.
#[must_use]
pub fn simulate_all(spec: &SimSpec) -> SimulatedSeries {
    match simulate(spec, &mut |_| ControlFlow::Continue(())) {
        Ok(series) => series,
        Err(Cancelled) => unreachable!("the callback never breaks"),
    }
}
