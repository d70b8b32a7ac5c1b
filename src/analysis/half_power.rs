//! Frequency and damping of a free decay from its Hann spectrum.
//!
//! The interpolated peak of the Hann-windowed spectrum of a decay x(t) = e^{−σt}cos(ω_d t + φ)
//! lies at the damped frequency f_d: near the peak only the positive-frequency pole
//! matters, and its windowed transform
//!
//! S(Δ) = ½·g(Δ) − ¼·g(Δ − Ω) − ¼·g(Δ + Ω),  g(Δ) = (1 − e^{−(σ + jΔ)T})/(σ + jΔ),
//!
//! (Δ = ω − ω_d, Ω = 2π/T, T the record length) is even in Δ. Its half-power width grows
//! with σ from the window's own width (1.44/T Hz at σ = 0) towards ≈ 1.02·σ/π Hz for a
//! decay much shorter than the record, where the window's rise shapes the envelope like
//! t²e^{−σt}. The classical "Δf = 2ζf_n" holds for neither, so σ is found by solving
//! width(σ) = measured half-power width (both sides monotone, bisection), and then
//! ζ = σ/√(ω_d² + σ²), f_n = √(ω_d² + σ²)/2π. The negative-frequency pole is neglected:
//! under the Hann window it contributes ~(σ/2ω_d)³ of the peak, 10⁻³ at ζ = 0.2.
//!
//! The damping is *resolvable* when the measured width exceeds the window's own width
//! by more than 10 %; otherwise (light damping, short record) it is `None`, and so is
//! f_n. The measured width is read where the padded spectrum crosses peak/√2, linearly
//! interpolated between padded bins; if either crossing falls outside the spectrum it is
//! not resolvable either.
//!
//! **Standard error.** White marking noise of σ m adds to every bin of the Hann spectrum
//! (scaled as in [`super::spectrum`]) a component along the signal's phasor of standard
//! deviation σ_a = σ·√(2Σw²)/Σw = σ·√(3/N) for N samples (Σw = N/2, Σw² = 3N/8). A
//! crossing at slope s_i (m/Hz, from the two padded bins around it) moves by σ_a/|s_i|, and
//! an error σ_a in the peak moves the threshold peak/√2, so both crossings, by σ_a/√2:
//! se(W)² = σ_a²·(1/s_l² + 1/s_r²) + ½σ_a²·(1/|s_l| + 1/|s_r|)². The noise at the
//! crossings and the peak is taken as independent (they are about one resolution 1/T
//! apart). se(W) is carried through the width equation by its slope, se(σ_d) = se(W)·dσ_d/dW
//! (a difference quotient of the bisection), and se(ζ) = se(σ_d)·ω_d²/(ω_d² + σ_d²)^{3/2}.
//! Only the noise is counted, not a second mode's or friction's distortion of the peak.

use std::f64::consts::{FRAC_1_SQRT_2, TAU};

use nalgebra::Complex;
use serde::Serialize;

use super::spectrum::PaddedSpectrum;

/// Measured width below this multiple of the window's own width is not resolvable.
const RESOLVABLE_FACTOR: f64 = 1.1;

/// The spectral estimate of a free decay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectralEstimate {
    /// Interpolated Hann peak, the damped frequency f_d (Hz).
    pub damped_frequency_hz: f64,
    /// Peak amplitude (m).
    pub peak_amplitude_m: f64,
    /// Measured half-power (−3 dB) full width (Hz).
    pub half_power_bandwidth_hz: Option<f64>,
    /// Half-power width of the Hann window alone, for an undamped sine (Hz).
    pub window_bandwidth_hz: f64,
    /// ζ from the bandwidth, when resolvable.
    pub damping_ratio: Option<f64>,
    /// Standard error of ζ from the marking noise (module doc).
    pub damping_ratio_se: Option<f64>,
    /// √(ω_d² + σ²)/2π, when the damping is resolvable (Hz).
    pub natural_frequency_hz: Option<f64>,
}

/// The spectral estimate from the padded Hann spectrum of the decay about its rest value,
/// with marking noise σ = `noise` (m).
pub(crate) fn spectral_estimate(spectrum: &PaddedSpectrum, noise: f64) -> Option<SpectralEstimate> {
    let (k, peak) = spectrum.peak()?;
    let length = spectrum.grid.window_length_s();
    let window_width = half_power_width(0.0, length)?;
    let measured = measured_width(spectrum, k, peak.amplitude_m);
    let width = measured.map(|m| m.width_hz);
    let sigma = width.and_then(|w| solve_sigma(TAU * w, length, window_width));
    let omega_d = TAU * peak.frequency_hz;
    let omega_n = sigma.map(|s| omega_d.hypot(s));
    let sigma_se = measured.zip(sigma).and_then(|(m, s)| {
        let width_se = m.standard_error_hz(noise * (3.0 / spectrum.grid.n_samples as f64).sqrt());
        // dσ/dW by a difference quotient over a step well above the bisection's precision.
        let h = 1e-4 * m.width_hz;
        let slope = (solve_sigma(TAU * (m.width_hz + h), length, window_width)? - s) / h;
        super::finite(width_se * slope.abs())
    });
    let damping_ratio_se = sigma_se
        .zip(omega_n)
        .and_then(|(se, w)| super::finite(se * omega_d * omega_d / (w * w * w)));
    Some(SpectralEstimate {
        damped_frequency_hz: peak.frequency_hz,
        peak_amplitude_m: peak.amplitude_m,
        half_power_bandwidth_hz: width,
        window_bandwidth_hz: window_width / TAU,
        damping_ratio: sigma.zip(omega_n).map(|(s, w)| s / w),
        damping_ratio_se,
        natural_frequency_hz: omega_n.map(|w| w / TAU),
    })
}

/// The half-power width as read from the padded spectrum, with the slopes (m/Hz) of the
/// amplitude at its two crossings.
#[derive(Debug, Clone, Copy)]
struct MeasuredWidth {
    width_hz: f64,
    left_slope: f64,
    right_slope: f64,
}

impl MeasuredWidth {
    /// se(W) for an amplitude noise of `amplitude_se` m per bin (module doc).
    fn standard_error_hz(&self, amplitude_se: f64) -> f64 {
        let (l, r) = (1.0 / self.left_slope.abs(), 1.0 / self.right_slope.abs());
        amplitude_se * (l * l + r * r + 0.5 * (l + r) * (l + r)).sqrt()
    }
}

/// Width (Hz) between the crossings of peak/√2 on either side of padded bin `k`.
fn measured_width(
    spectrum: &PaddedSpectrum,
    k: usize,
    peak_amplitude: f64,
) -> Option<MeasuredWidth> {
    let a = &spectrum.amplitudes;
    let half = peak_amplitude * FRAC_1_SQRT_2;
    // Fractional bin where the amplitude crosses `half` between bins i and j = i ± 1, and
    // the amplitude's slope there (m per bin, towards higher frequency).
    let crossing = |i: usize, j: usize| {
        let u = (a[i] - half) / (a[i] - a[j]);
        let slope = (a[j] - a[i]) * (j as f64 - i as f64);
        (i as f64 + u * (j as f64 - i as f64), slope)
    };
    let (right, right_slope) = (k + 1..a.len())
        .find(|&j| a[j] < half)
        .map(|j| crossing(j - 1, j))?;
    let (left, left_slope) = (1..k)
        .rev()
        .find(|&j| a[j] < half)
        .map(|j| crossing(j + 1, j))?;
    Some(MeasuredWidth {
        width_hz: (right - left) * spectrum.grid.bin_hz,
        left_slope: left_slope / spectrum.grid.bin_hz,
        right_slope: right_slope / spectrum.grid.bin_hz,
    })
}

/// The window of length `length` (s) over a decay at rate `sigma` (1/s): S(Δ) of the
/// module doc, with the decay factor e^{−σT} that every term shares computed once.
struct WindowedPole {
    sigma: f64,
    length: f64,
    /// e^{−σT}, the modulus of e^{−aT} (a = σ + iΔ); `None` when σT is not finite.
    decay: Option<f64>,
}

impl WindowedPole {
    fn new(sigma: f64, length: f64) -> Self {
        let decay = (sigma * length)
            .is_finite()
            .then(|| (-(sigma * length)).exp());
        Self {
            sigma,
            length,
            decay,
        }
    }

    /// S(Δ) at Δ = `delta` (rad/s).
    fn at(&self, delta: f64) -> Complex<f64> {
        let (sigma, length) = (self.sigma, self.length);
        let g = |d: f64| {
            let a = Complex::new(sigma, d);
            let at = a * length;
            // |aT| ≥ max(|Re|, |Im|): the modulus is needed only when both are small.
            if at.re.abs() < 1e-4 && at.im.abs() < 1e-4 && at.norm() < 1e-4 {
                // (1 − e^{−x})/a with x = aT, by its series, to avoid cancellation.
                Complex::new(length, 0.0) * (Complex::new(1.0, 0.0) - at / 2.0 + at * at / 6.0)
            } else {
                // e^{−aT} as `Complex::exp` forms it (from_polar), with the shared modulus.
                let e = self.decay.map_or_else(
                    || (-at).exp(),
                    |r| Complex::new(r * (-at.im).cos(), r * (-at.im).sin()),
                );
                (Complex::new(1.0, 0.0) - e) / a
            }
        };
        let omega = TAU / length;
        g(delta) * 0.5 - g(delta - omega) * 0.25 - g(delta + omega) * 0.25
    }
}

/// Full half-power width of |S(Δ)| (rad/s); `None` if it is not found.
fn half_power_width(sigma: f64, length: f64) -> Option<f64> {
    let pole = WindowedPole::new(sigma, length);
    let half = pole.at(0.0).norm() * FRAC_1_SQRT_2;
    let below = |d: f64| pole.at(d).norm() < half;
    let step = TAU / length / 16.0;
    let limit = 64.0 * TAU / length + 16.0 * sigma;
    let mut hi = step;
    while !below(hi) {
        hi += step;
        if hi > limit {
            return None;
        }
    }
    let mut lo = hi - step;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if below(mid) { hi = mid } else { lo = mid }
    }
    Some(lo + hi)
}

/// σ whose width is `width` (rad/s); `None` if not resolvable against `window_width`.
fn solve_sigma(width: f64, length: f64, window_width: f64) -> Option<f64> {
    if !(width.is_finite() && width > RESOLVABLE_FACTOR * window_width) {
        return None;
    }
    let too_narrow = |s: f64| half_power_width(s, length).is_some_and(|w| w < width);
    let mut hi = width;
    let mut doublings = 0;
    while too_narrow(hi) {
        hi *= 2.0;
        doublings += 1;
        if doublings > 60 {
            return None;
        }
    }
    let mut lo = 0.0;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if too_narrow(mid) { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_alone_has_the_hann_half_power_width_of_1_44_over_t() {
        let w = half_power_width(0.0, 10.0).unwrap() / TAU;
        assert!((w - 0.1440).abs() < 1e-3, "{w}");
    }

    #[test]
    fn short_decay_has_the_width_of_a_t_squared_envelope() {
        // T ≫ 1/σ: |S|² ∝ (σ² + Δ²)⁻³, half power at Δ = σ·√(2^{1/3} − 1).
        let sigma = 3.0;
        let w = half_power_width(sigma, 100.0).unwrap();
        let expected = 2.0 * sigma * (2f64.cbrt() - 1.0).sqrt();
        assert!((w / expected - 1.0).abs() < 1e-3, "{w} vs {expected}");
    }

    #[test]
    fn the_shared_decay_factor_gives_exactly_what_complex_exp_gives() {
        // S(Δ) straight from the module doc's formula, each e^{−aT} by `Complex::exp`.
        let direct = |delta: f64, sigma: f64, length: f64| {
            let g = |d: f64| {
                let a = Complex::new(sigma, d);
                let at = a * length;
                if at.norm() < 1e-4 {
                    Complex::new(length, 0.0) * (Complex::new(1.0, 0.0) - at / 2.0 + at * at / 6.0)
                } else {
                    (Complex::new(1.0, 0.0) - (-at).exp()) / a
                }
            };
            let omega = TAU / length;
            g(delta) * 0.5 - g(delta - omega) * 0.25 - g(delta + omega) * 0.25
        };
        for (sigma, length) in [(0.0, 10.0), (2.41, 10.0), (3.0, 100.0), (1e-7, 3.0)] {
            let pole = WindowedPole::new(sigma, length);
            for delta in [0.0, 1e-6, 0.013, 0.37, 1.9, -4.2, 60.0] {
                assert_eq!(
                    pole.at(delta),
                    direct(delta, sigma, length),
                    "{sigma} {delta}"
                );
            }
        }
    }

    #[test]
    fn sigma_is_recovered_from_its_own_width() {
        let (sigma, length) = (2.41, 10.0);
        let width = half_power_width(sigma, length).unwrap();
        let window = half_power_width(0.0, length).unwrap();
        let back = solve_sigma(width, length, window).unwrap();
        assert!((back / sigma - 1.0).abs() < 1e-9);
        assert!(solve_sigma(window * 1.05, length, window).is_none());
    }
}
