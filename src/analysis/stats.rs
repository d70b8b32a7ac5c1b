//! Robust statistics: the median and the marking-noise level of a track.
//!
//! Tracker positions carry white marking noise of about one pixel. Its standard deviation
//! σ is estimated from the fourth differences of the uniformly sampled track:
//! Δ⁴z_i = z_i − 4z_{i+1} + 6z_{i+2} − 4z_{i+3} + z_{i+4}. For white noise Var(Δ⁴z) = 70σ²,
//! while a 2 Hz motion at 60 fps is attenuated by (2π·2/60)⁴ ≈ 2·10⁻³, so the motion
//! hardly leaks into the estimate. The median absolute value (×1.4826, the MAD of a
//! normal law) keeps the few large differences of a release or a jerk from inflating it.

/// Median of `values` (reordered in place); `None` for an empty slice.
pub(crate) fn median(values: &mut [f64]) -> Option<f64> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mid = n / 2;
    let (lower, upper, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    let upper = *upper;
    if n % 2 == 1 {
        Some(upper)
    } else {
        let lower_max = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(0.5 * (lower_max + upper))
    }
}

/// Robust estimate of the white-noise standard deviation of `z` (same unit as `z`).
///
/// Returns 0 for fewer than five samples.
pub(crate) fn noise_sigma(z: &[f64]) -> f64 {
    const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;
    let mut fourth: Vec<f64> = z
        .windows(5)
        .map(|w| (w[0] - 4.0 * w[1] + 6.0 * w[2] - 4.0 * w[3] + w[4]).abs())
        .collect();
    median(&mut fourth).map_or(0.0, |m| MAD_TO_SIGMA * m / 70f64.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }

    #[test]
    fn noise_of_a_smooth_ramp_is_zero() {
        let z: Vec<f64> = (0..50).map(|i| 0.1 + 0.01 * f64::from(i)).collect();
        assert!(noise_sigma(&z) < 1e-15);
    }
}
