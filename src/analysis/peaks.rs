//! Extremes of an oscillation, one per lobe, refined between samples.
//!
//! A lobe of y_i = sign·(z_i − level) opens when y rises above +h after having been below
//! −h (or never inside a lobe since `start`), and closes when y falls below −h again. The
//! hysteresis h (a few noise σ) keeps marking noise near the level from splitting a lobe.
//! Each lobe gives one peak: its largest sample, refined by the parabola through it and
//! its two neighbours (vertex offset p = ½(y₋ − y₊)/(y₋ − 2y₀ + y₊), |p| ≤ ½, height
//! y₀ − ¼(y₋ − y₊)p).

/// One extreme of y = sign·(z − level).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peak {
    /// Refined time (s).
    pub time_s: f64,
    /// Refined height of y (m), > 0 about the level.
    pub amplitude: f64,
}

/// The peaks of the lobes of sign·(z − level) in z[start..] (uniform, z[k] at t0 + k·dt).
///
/// A lobe already open at `start` is skipped (its peak is before `start`); a lobe still
/// open at the end counts only if its largest sample is not the last one.
pub(crate) fn lobe_peaks(
    z: &[f64],
    (t0, dt): (f64, f64),
    start: usize,
    (level, sign): (f64, f64),
    hysteresis: f64,
) -> Vec<Peak> {
    let y = |i: usize| sign * (z[i] - level);
    let refine = |m: usize| {
        let (l, c, r) = (y(m - 1), y(m), y(m + 1));
        let curvature = l - 2.0 * c + r;
        let p = if curvature < 0.0 {
            (0.5 * (l - r) / curvature).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        Peak {
            time_s: t0 + (m as f64 + p) * dt,
            amplitude: c - 0.25 * (l - r) * p,
        }
    };
    let mut peaks = Vec::new();
    let mut armed = start < z.len() && y(start) < hysteresis;
    let mut lobe_max: Option<usize> = None;
    for i in start..z.len() {
        let yi = y(i);
        match lobe_max {
            Some(m) => {
                if yi < -hysteresis {
                    peaks.push(refine(m));
                    lobe_max = None;
                    armed = true;
                } else if yi > y(m) {
                    lobe_max = Some(i);
                }
            }
            None => {
                if yi < -hysteresis {
                    armed = true;
                } else if armed && yi > hysteresis && i > start {
                    lobe_max = Some(i);
                    armed = false;
                }
            }
        }
    }
    if let Some(m) = lobe_max.filter(|&m| m + 1 < z.len()) {
        peaks.push(refine(m));
    }
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn peaks_of_a_sampled_cosine_are_refined_between_samples() {
        // cos(2π·1.7·t) at 60 Hz: true maxima at k/1.7 s, height 1.
        let z: Vec<f64> = (0..300)
            .map(|i| (TAU * 1.7 * f64::from(i) / 60.0).cos())
            .collect();
        let peaks = lobe_peaks(&z, (0.0, 1.0 / 60.0), 0, (0.0, 1.0), 0.01);
        // The lobe open at t = 0 is skipped; 1/1.7 … 8/1.7 s remain in the 5 s.
        assert_eq!(peaks.len(), 8);
        for (k, p) in peaks.iter().enumerate() {
            assert!((p.time_s - (k + 1) as f64 / 1.7).abs() < 2e-4, "{p:?}");
            assert!((p.amplitude - 1.0).abs() < 2e-3, "{p:?}");
        }
        let troughs = lobe_peaks(&z, (0.0, 1.0 / 60.0), 0, (0.0, -1.0), 0.01);
        assert!((troughs[0].time_s - 0.5 / 1.7).abs() < 2e-4);
    }
}
