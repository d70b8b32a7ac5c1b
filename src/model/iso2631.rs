//! ISO 2631-1:1997 frequency weighting W_k (vertical whole-body vibration, seated).
//!
//! The weighting is the product of the standard's four analog sections (Annex A), with
//! `ω_i = 2π·f_i`:
//!
//! ```text
//! band-limiting high pass  H_h = s² / (s² + ω1·s/Q1 + ω1²)                 f1 = 0.4 Hz,  Q1 = 1/√2
//! band-limiting low pass   H_l = ω2² / (s² + ω2·s/Q2 + ω2²)               f2 = 100 Hz,  Q2 = 1/√2
//! a-v transition           H_t = (s + ω3)·(ω4²/ω3) / (s² + ω4·s/Q4 + ω4²) f3 = f4 = 12.5 Hz, Q4 = 0.63
//! upward step              H_s = (s² + ω5·s/Q5 + ω5²) / (s² + ω6·s/Q6 + ω6²)
//!                                                                        f5 = 2.37 Hz, Q5 = 0.91,
//!                                                                        f6 = 3.35 Hz, Q6 = 0.91
//! ```
//!
//! The step's gain rises from (f5/f6)² ≈ 0.5 at low frequency to 1, which puts the
//! weighting's low-frequency plateau at the table's ~0.48 and its 5–8 Hz peak at ~1.05
//! (checked against the standard's Table 3 in the tests). [`wk_gain`] evaluates |W_k|
//! exactly. [`WkFilter`] is its time-domain discretisation used
//! on sampled accelerations: each section by the bilinear transform prewarped at its own
//! corner (ω1, ω2, ω4, ω6), run as a cascade of biquads. A section whose corner lies
//! above 40 % of the sample rate cannot be represented on the grid and is left out (only
//! the 100 Hz low pass at coarse rates; its effect below that corner is < 1 %).
//!
//! **Scale.** A 1:10 bench vibrates at frequencies the seat of a full car never sees. With
//! the time scale `λ_T = t_full / t_bench` (see [`super::similitude`]), a bench frequency
//! `f` is the full-car frequency `f/λ_T`; the filter is built for full-car frequencies by
//! multiplying every corner by `λ_T` in bench time. `λ_T = 1` weights at the bench's own
//! frequencies.

use std::f64::consts::PI;

/// The four sections as `(numerator, denominator, prewarp corner)` in powers
/// `[s², s, 1]`, for corners `f_i·time_scale` [Hz].
fn sections(time_scale: f64) -> [([f64; 3], [f64; 3], f64); 4] {
    let w = |f: f64| 2.0 * PI * f * time_scale;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let (q1, q2, q4, q5, q6) = (
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
        0.63,
        0.91,
        0.91,
    );
    [
        ([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 * w1], w1),
        ([0.0, 0.0, w2 * w2], [1.0, w2 / q2, w2 * w2], w2),
        ([0.0, w4 * w4 / w3, w4 * w4], [1.0, w4 / q4, w4 * w4], w4),
        ([1.0, w5 / q5, w5 * w5], [1.0, w6 / q6, w6 * w6], w6),
    ]
}

/// |W_k(f)| of the analog weighting at `f_hz` (full-scale frequency) [-].
#[must_use]
pub fn wk_gain(f_hz: f64) -> f64 {
    let s = nalgebra::Complex::new(0.0, 2.0 * PI * f_hz);
    sections(1.0)
        .iter()
        .map(|(b, a, _)| {
            let num = s * s * b[0] + s * b[1] + b[2];
            let den = s * s * a[0] + s * a[1] + a[2];
            (num / den).norm()
        })
        .product()
}

/// One biquad `y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    pub b: [f64; 3],
    pub a: [f64; 2],
}

impl Biquad {
    const IDENTITY: Self = Self {
        b: [1.0, 0.0, 0.0],
        a: [0.0, 0.0],
    };

    /// Bilinear transform of `(B2 s² + B1 s + B0)/(A2 s² + A1 s + A0)` prewarped at `w_p`.
    fn bilinear(num: [f64; 3], den: [f64; 3], w_p: f64, step_s: f64) -> Self {
        let k = w_p / (w_p * step_s / 2.0).tan();
        let k2 = k * k;
        let z = |c: [f64; 3]| {
            [
                c[0] * k2 + c[1] * k + c[2],
                2.0 * (c[2] - c[0] * k2),
                c[0] * k2 - c[1] * k + c[2],
            ]
        };
        let (n, d) = (z(num), z(den));
        Self {
            b: [n[0] / d[0], n[1] / d[0], n[2] / d[0]],
            a: [d[1] / d[0], d[2] / d[0]],
        }
    }
}

/// The discrete W_k cascade for one sample rate and time scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WkFilter {
    pub sections: [Biquad; 4],
}

impl WkFilter {
    /// W_k at full-car frequencies for samples `step_s` apart in bench time, with time
    /// scale `time_scale` = λ_T (1 for the bench's own frequencies).
    #[must_use]
    pub fn new(step_s: f64, time_scale: f64) -> Self {
        let fs = 1.0 / step_s;
        let sections = sections(time_scale).map(|(b, a, w_p)| {
            if w_p / (2.0 * PI) >= 0.4 * fs {
                Biquad::IDENTITY
            } else {
                Biquad::bilinear(b, a, w_p, step_s)
            }
        });
        Self { sections }
    }

    /// Filters `x` (transposed direct form II, from rest).
    #[must_use]
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut state = [[0.0; 2]; 4];
        x.iter()
            .map(|&v| {
                let mut v = v;
                for (s, q) in self.sections.iter().zip(state.iter_mut()) {
                    let y = s.b[0] * v + q[0];
                    q[0] = s.b[1] * v - s.a[0] * y + q[1];
                    q[1] = s.b[2] * v - s.a[1] * y;
                    v = y;
                }
                v
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analog_weighting_matches_the_standards_table_of_w_k() {
        // ISO 2631-1:1997 Table 3, W_k × 1000 (rounded values of the exact weighting).
        for (f, table) in [
            (0.5, 418.0),
            (1.0, 482.0),
            (2.0, 531.0),
            (4.0, 967.0),
            (6.3, 1054.0),
            (8.0, 1036.0),
            (16.0, 768.0),
            (31.5, 405.0),
        ] {
            let g = wk_gain(f) * 1000.0;
            assert!((g / table - 1.0).abs() < 0.01, "{f} Hz: {g} vs {table}");
        }
    }

    fn rms(v: &[f64]) -> f64 {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }

    #[test]
    fn a_sine_through_the_discrete_filter_comes_out_scaled_by_the_analog_gain() {
        let fs = 1000.0;
        let filter = WkFilter::new(1.0 / fs, 1.0);
        for f in [0.8, 2.0, 5.0, 20.0] {
            let x: Vec<f64> = (0..60_000)
                .map(|k| (2.0 * PI * f * f64::from(k) / fs).sin())
                .collect();
            let y = filter.apply(&x);
            // Skip the start-up transient; a unit sine has RMS 1/√2.
            let gain = rms(&y[20_000..]) * 2f64.sqrt();
            assert!(
                (gain / wk_gain(f) - 1.0).abs() < 0.01,
                "{f} Hz: {gain} vs {}",
                wk_gain(f)
            );
        }
    }

    #[test]
    fn scaling_time_moves_the_weighting_to_bench_frequencies() {
        // With λ_T = √10 (Froude, 1:10), a bench sine at 5·√10 Hz is weighted like 5 Hz.
        let fs = 1000.0;
        let lambda_t = 10f64.sqrt();
        let filter = WkFilter::new(1.0 / fs, lambda_t);
        let f = 5.0 * lambda_t;
        let x: Vec<f64> = (0..40_000)
            .map(|k| (2.0 * PI * f * f64::from(k) / fs).sin())
            .collect();
        let gain = rms(&filter.apply(&x)[10_000..]) * 2f64.sqrt();
        assert!((gain / wk_gain(5.0) - 1.0).abs() < 0.01, "{gain}");
    }
}
