//! Time alignment of a run to the reference.
//!
//! Free tests are aligned on their release instants. Otherwise the lag is the maximum of
//! the normalised cross-correlation of the two mean-removed signals (both on the
//! reference's sample interval): the correlation over the overlap divided by the root of
//! the two overlap energies, so long and short overlaps compete fairly. Correlations come
//! from one FFT product, the energies from prefix sums; the peak is refined between
//! samples by a parabola. Lags are searched while the overlap keeps at least half the
//! shorter record.

use super::Trace;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use serde::Serialize;

/// How a run's lag was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Alignment {
    /// The run is the reference.
    Reference,
    /// Release instants of two free tests matched.
    Release,
    /// Maximum of the cross-correlation.
    CrossCorrelation,
    /// Not aligned (align=none).
    None,
}

/// Samples `trace` at `t0 + k·step` over its own span, mean removed.
fn uniform(trace: &Trace, step: f64) -> Vec<f64> {
    let (t0, t1) = (trace.t[0], trace.t[trace.t.len() - 1]);
    let n = ((t1 - t0) / step).floor() as usize + 1;
    let grid = super::resample::Grid {
        start_s: t0,
        step_s: step,
        n,
        method: "",
    };
    let mut v = super::resample::linear(&trace.t, &trace.y, &grid);
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    for x in &mut v {
        *x -= mean;
    }
    v
}

/// Lag [s] of `trace` behind `base`: `trace(t) ≈ base(t − lag) + offset`.
#[must_use]
pub fn lag_by_cross_correlation(base: &Trace, trace: &Trace) -> f64 {
    let step = (base.t[base.t.len() - 1] - base.t[0]) / (base.t.len() - 1) as f64;
    let a = uniform(base, step);
    let b = uniform(trace, step);
    let n = (a.len() + b.len()).next_power_of_two();
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(n);
    let inverse = planner.plan_fft_inverse(n);
    let spectrum = |x: &[f64]| {
        let mut buf = vec![0.0; n];
        buf[..x.len()].copy_from_slice(x);
        let mut out = forward.make_output_vec();
        // Lengths match the plan by construction, so the transform cannot fail.
        let _ = forward.process(&mut buf, &mut out);
        out
    };
    let fa = spectrum(&a);
    let fb = spectrum(&b);
    // r[m] = Σ a[k]·b[k+m]  ⇔  R = conj(A)·B.
    let mut product: Vec<Complex<f64>> = fa.iter().zip(&fb).map(|(x, y)| x.conj() * y).collect();
    let mut r = inverse.make_output_vec();
    let _ = inverse.process(&mut product, &mut r);
    let prefix = |x: &[f64]| {
        let mut acc = vec![0.0; x.len() + 1];
        for (i, v) in x.iter().enumerate() {
            acc[i + 1] = acc[i] + v * v;
        }
        acc
    };
    let (ea, eb) = (prefix(&a), prefix(&b));
    let (na, nb) = (a.len() as isize, b.len() as isize);
    // Overlap of a[k] with b[k + m]: k in [max(0, −m), min(na, nb − m)).
    let at = |m: isize| {
        let lo = (-m).max(0);
        let hi = na.min(nb - m);
        if hi <= lo {
            return f64::NEG_INFINITY;
        }
        let energy_a = ea[hi as usize] - ea[lo as usize];
        let energy_b = eb[(hi + m) as usize] - eb[(lo + m) as usize];
        let norm = (energy_a * energy_b).sqrt();
        if norm > 0.0 {
            r[m.rem_euclid(n as isize) as usize] / norm
        } else {
            0.0
        }
    };
    let min_overlap = na.min(nb) / 2;
    let reach_lo = -(na - min_overlap);
    let reach_hi = nb - min_overlap;
    let reach = (reach_lo, reach_hi);
    let best = (reach.0..=reach.1)
        .max_by(|&x, &y| at(x).total_cmp(&at(y)))
        .unwrap_or(0);
    let (left, mid, right) = (at(best - 1), at(best), at(best + 1));
    let curvature = left - 2.0 * mid + right;
    let curvature = if curvature.is_finite() {
        curvature
    } else {
        0.0
    };
    let refine = if curvature < 0.0 {
        (0.5 * (left - right) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    trace.t[0] - base.t[0] + (best as f64 + refine) * step
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(id: &str, delay: f64, t0: f64, n: usize, dt: f64) -> Trace {
        let t: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt).collect();
        let y = t
            .iter()
            .map(|&t| {
                (2.0 * std::f64::consts::PI * 1.3 * (t - delay)).sin()
                    * (0.5 + 0.1 * (t - delay).sin())
            })
            .collect();
        Trace {
            id: id.into(),
            t,
            y,
            rest: 0.0,
            release_s: None,
        }
    }

    #[test]
    fn finds_a_sub_sample_delay_between_differently_sampled_records() {
        let base = sine("a", 0.0, 0.0, 2000, 0.005);
        let late = sine("b", 0.2337, 0.1, 500, 1.0 / 60.0);
        let lag = lag_by_cross_correlation(&base, &late);
        assert!((lag - 0.2337).abs() < 0.002, "{lag}");
    }
}
