//! Checking the input and putting it on a uniform time grid.
//!
//! The estimators (FFT, peak interpolation, noise) need uniform sampling. Three cases:
//!
//! - **uniform**: every t_i is within 10⁻⁶·Δt of the straight line fitted to (i, t_i);
//!   used as given.
//! - **regularised**: within 0.15·Δt of that line. This is timing jitter, not real
//!   irregularity: Tracker's formatted export rounds t to 1 ms, so 60 fps reads 0.016 s,
//!   0.017 s, … The samples are kept and placed at the fitted times t̂_i = a + b·i.
//! - **resampled**: anything else (dropped frames, a variable frame rate). z is linearly
//!   interpolated onto n uniform times from t_0 to t_{n−1}; the direct damped-sine and
//!   sine fits still use the original samples at their own times.

use serde::Serialize;

use super::AnalysisError;
use super::lsq::fit_line;

/// Fewest samples any analysis accepts.
pub const MIN_SAMPLES: usize = 8;
/// Largest |t| (s) or |z| (m) accepted (31 years, 2.6 times the Moon's distance), so that
/// no sum of squares can overflow.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Timing residuals up to this fraction of Δt count as jitter (see the module doc).
const JITTER_FRACTION: f64 = 0.15;
/// Timing residuals below this fraction of Δt count as uniform.
const UNIFORM_FRACTION: f64 = 1e-6;

/// How the sample times were treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TimingKind {
    /// Uniform as given.
    Uniform,
    /// Jittered (e.g. rounded to 1 ms) and replaced by a fitted uniform grid.
    Regularised,
    /// Irregular, linearly interpolated onto a uniform grid.
    Resampled,
}

/// What was done to the time axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Timing {
    pub kind: TimingKind,
    /// Sample interval of the uniform grid (s).
    pub sample_interval_s: f64,
    /// Largest |t_i − (a + b·i)| of the given times from the fitted uniform grid (s).
    pub max_deviation_s: f64,
}

/// The input on a uniform grid, plus the original samples with the times the fits use.
#[derive(Debug, Clone)]
pub(crate) struct Timebase {
    pub timing: Timing,
    /// Time of uniform sample 0 (s).
    pub t0: f64,
    /// Uniform sample interval (s).
    pub dt: f64,
    /// Displacement on the uniform grid t0 + k·dt (m).
    pub z: Vec<f64>,
    /// Times of the original samples as the fits use them (fitted grid if regularised) (s).
    pub sample_t: Vec<f64>,
    /// The original displacements (m).
    pub sample_z: Vec<f64>,
}

impl Timebase {
    /// Time of uniform sample `k` (s).
    pub fn time(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.dt
    }

    /// Sample rate of the uniform grid (Hz).
    pub fn sample_rate_hz(&self) -> f64 {
        1.0 / self.dt
    }

    /// Index range of the original samples with start_s ≤ t ≤ end_s (a small tolerance
    /// admits the sample the boundary was taken from).
    pub fn original_range(&self, start_s: f64, end_s: f64) -> std::ops::Range<usize> {
        let eps = 1e-6 * self.dt;
        let lo = self.sample_t.partition_point(|&t| t < start_s - eps);
        let hi = self.sample_t.partition_point(|&t| t <= end_s + eps);
        lo..hi.max(lo)
    }

    /// Index of the original sample nearest to time `t_s`.
    pub fn original_index(&self, t_s: f64) -> usize {
        let k = self.sample_t.partition_point(|&t| t < t_s);
        if k == 0 {
            return 0;
        }
        if k >= self.sample_t.len() {
            return self.sample_t.len() - 1;
        }
        if t_s - self.sample_t[k - 1] <= self.sample_t[k] - t_s {
            k - 1
        } else {
            k
        }
    }
}

/// Checks `t` and `z` and builds the uniform grid.
///
/// # Errors
///
/// Unequal lengths, fewer than [`MIN_SAMPLES`] samples, a non-finite value or one beyond
/// [`MAX_MAGNITUDE`], time that does not increase strictly, or a constant `z`.
pub(crate) fn build_timebase(t: &[f64], z: &[f64]) -> Result<Timebase, AnalysisError> {
    validate(t, z)?;
    let n = t.len();
    let index: Vec<f64> = (0..n).map(|i| i as f64).collect();
    // Strictly increasing finite times always fit; only an overflow of t² can fail.
    let line = fit_line(&index, t, None).ok_or(AnalysisError::NonFinite {
        channel: "t",
        index: n - 1,
    })?;
    let fitted_dt = line.slope;
    let deviation = line.max_abs_residual;
    let (kind, t0, dt, uniform_z, sample_t) = if deviation <= UNIFORM_FRACTION * fitted_dt {
        (TimingKind::Uniform, t[0], fitted_dt, z.to_vec(), t.to_vec())
    } else if deviation <= JITTER_FRACTION * fitted_dt {
        let grid: Vec<f64> = (0..n)
            .map(|i| line.intercept + fitted_dt * i as f64)
            .collect();
        (
            TimingKind::Regularised,
            grid[0],
            fitted_dt,
            z.to_vec(),
            grid,
        )
    } else {
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        (
            TimingKind::Resampled,
            t[0],
            dt,
            resample(t, z, t[0], dt),
            t.to_vec(),
        )
    };
    Ok(Timebase {
        timing: Timing {
            kind,
            sample_interval_s: dt,
            max_deviation_s: deviation,
        },
        t0,
        dt,
        z: uniform_z,
        sample_t,
        sample_z: z.to_vec(),
    })
}

fn validate(t: &[f64], z: &[f64]) -> Result<(), AnalysisError> {
    if t.len() != z.len() {
        return Err(AnalysisError::LengthMismatch {
            t_len: t.len(),
            z_len: z.len(),
        });
    }
    if t.len() < MIN_SAMPLES {
        return Err(AnalysisError::TooFewSamples {
            n: t.len(),
            min: MIN_SAMPLES,
        });
    }
    for (channel, values) in [("t", t), ("z", z)] {
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(AnalysisError::NonFinite { channel, index });
        }
        if let Some(index) = values.iter().position(|v| v.abs() > MAX_MAGNITUDE) {
            return Err(AnalysisError::TooLarge { channel, index });
        }
    }
    if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(AnalysisError::NonIncreasingTime {
            index: i + 1,
            previous_s: t[i],
            value_s: t[i + 1],
        });
    }
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        return Err(AnalysisError::ConstantSignal);
    }
    Ok(())
}

/// Linear interpolation of (t, z) at t0 + k·dt for k = 0..t.len().
fn resample(t: &[f64], z: &[f64], t0: f64, dt: f64) -> Vec<f64> {
    let n = t.len();
    let mut j = 0;
    (0..n)
        .map(|k| {
            let tk = (t0 + k as f64 * dt).min(t[n - 1]);
            while j + 2 < n && t[j + 1] < tk {
                j += 1;
            }
            let u = ((tk - t[j]) / (t[j + 1] - t[j])).clamp(0.0, 1.0);
            z[j] + u * (z[j + 1] - z[j])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(t: &[f64]) -> Vec<f64> {
        t.iter().map(|&x| 2.0 * x + 1.0).collect()
    }

    #[test]
    fn times_rounded_to_1_ms_at_60_fps_are_regularised_to_n_over_60() {
        let t: Vec<f64> = (0..120)
            .map(|i| (f64::from(i) / 60.0 * 1000.0).round() / 1000.0)
            .collect();
        let tb = build_timebase(&t, &ramp(&t)).unwrap();
        assert_eq!(tb.timing.kind, TimingKind::Regularised);
        assert!((tb.dt - 1.0 / 60.0).abs() < 1e-5);
        assert!(tb.timing.max_deviation_s <= 0.0006);
    }

    #[test]
    fn a_dropped_frame_is_resampled_linearly() {
        let t: Vec<f64> = (0..40)
            .filter(|&i| i != 20)
            .map(|i| f64::from(i) * 0.01)
            .collect();
        let z = ramp(&t);
        let tb = build_timebase(&t, &z).unwrap();
        assert_eq!(tb.timing.kind, TimingKind::Resampled);
        for (k, &zk) in tb.z.iter().enumerate() {
            assert!((zk - (2.0 * tb.time(k) + 1.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let z: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        assert_eq!(
            build_timebase(&t[..9], &z).unwrap_err(),
            AnalysisError::LengthMismatch {
                t_len: 9,
                z_len: 10
            }
        );
        assert!(matches!(
            build_timebase(&t[..5], &z[..5]),
            Err(AnalysisError::TooFewSamples { n: 5, .. })
        ));
        let mut t_bad = t.clone();
        t_bad[4] = t_bad[3];
        assert!(matches!(
            build_timebase(&t_bad, &z),
            Err(AnalysisError::NonIncreasingTime { index: 4, .. })
        ));
        let mut z_bad = z.clone();
        z_bad[2] = f64::NAN;
        assert_eq!(
            build_timebase(&t, &z_bad).unwrap_err(),
            AnalysisError::NonFinite {
                channel: "z",
                index: 2
            }
        );
        assert_eq!(
            build_timebase(&t, &[0.37; 10]).unwrap_err(),
            AnalysisError::ConstantSignal
        );
    }
}
