//! One-sided amplitude spectrum of a displacement channel.
//!
//! # Convention
//!
//! - The record is put on a uniform grid first (see [`super::timebase`]: times jittered by
//!   Tracker's 1 ms rounding are regularised, irregular times are linearly interpolated
//!   and [`Spectrum::timing`] says so).
//! - A baseline is subtracted: the mean for [`amplitude_spectrum`], the rest value for the
//!   free-vibration analysis.
//! - The N samples are multiplied by a periodic Hann window w_i = ½ − ½·cos(2πi/N), zero-
//!   padded to n_fft = the power of two ≥ 8·N (capped at 2¹⁸, but never below N) and
//!   transformed with `realfft` (X_k = Σ_i x_i·w_i·e^{−2πj·ik/n_fft}, no normalisation).
//! - **Amplitude scaling**: |X_k|·2/Σw_i (|X_0|/Σw_i at DC), in metres. A sine of amplitude
//!   A m at a bin of the unpadded record reads A m at its bin; off-bin it reads up to 15 %
//!   less between padded bins (the Hann scalloping loss, which the 8× padding reduces to
//!   < 0.3 %). Bins are f_k = k·fs/n_fft Hz, k = 0 … n_fft/2 (DC to Nyquist).
//! - **Peak**: the largest bin at or above 2/T (T = N/fs; the Hann main lobe around DC is
//!   2/T wide), refined by a parabola through the logarithms of that bin and its two
//!   neighbours (Gaussian interpolation). The Hann main lobe is close to a Gaussian, so the
//!   refined frequency is far finer than the 1/T of the record (10 s gives 0.1 Hz bins;
//!   the refined peak of a pure sine is within 10⁻⁴ Hz) and the amplitude is corrected
//!   for the scalloping loss.
//! - **Served points**: the padded spectrum can have 131 073 bins; [`Spectrum`] keeps at
//!   most `max_points`, taking the largest bin of each run of consecutive bins, so peaks
//!   survive the thinning. Frequencies therefore increase but are not exactly evenly
//!   spaced.
//! - [`unpadded_fft_peak`] is the plain FFT peak the paper read (no window, no padding,
//!   argmax over k ≥ 1 of |rfft(z − mean)|), the `fft_method` of `reference.json`.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use serde::Serialize;

use super::AnalysisError;
use super::gaps::find_gaps;
use super::timebase::{Timing, build_timebase};

/// Largest zero-padded FFT length, unless the record itself is longer.
pub const MAX_FFT_LEN: usize = 1 << 18;
/// Zero-padding factor: n_fft is the power of two at least this many times the record.
pub const PADDING_FACTOR: usize = 8;

/// A spectral peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectralPeak {
    /// Interpolated peak frequency (Hz).
    pub frequency_hz: f64,
    /// Interpolated peak amplitude (m) (one-sided, Hann-corrected).
    pub amplitude_m: f64,
}

/// The peak of a plain FFT: no window, no padding.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UnpaddedPeak {
    /// Bin index k ≥ 1.
    pub bin: usize,
    /// FFT length (the number of samples).
    pub n_fft: usize,
    /// k·fs/n_fft (Hz).
    pub frequency_hz: f64,
    /// 2·|X_k|/n (m).
    pub amplitude_m: f64,
}

/// One-sided amplitude spectrum (convention in the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// Frequencies of the served points (Hz), increasing, from 0 to Nyquist (left out of
    /// a run's stored analysis: the spectrum route serves them).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub frequencies_hz: Vec<f64>,
    /// Amplitudes at those frequencies (m).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub amplitudes_m: Vec<f64>,
    /// Always `"hann"`.
    pub window: &'static str,
    /// Samples transformed (the analysed segment, on the uniform grid).
    pub n_samples: usize,
    /// Zero-padded FFT length.
    pub n_fft: usize,
    /// Sample rate of the uniform grid (Hz).
    pub sample_rate_hz: f64,
    /// Spacing of the padded bins, fs/n_fft (Hz).
    pub bin_spacing_hz: f64,
    /// Resolution of the record itself, 1/T = fs/N (Hz).
    pub resolution_hz: f64,
    /// How the time axis was made uniform.
    pub timing: Timing,
    /// The interpolated dominant peak at or above 2/T.
    pub peak: Option<SpectralPeak>,
    /// What a plain FFT of the same samples gives.
    pub unpadded_peak: Option<UnpaddedPeak>,
}

/// The amplitude spectrum of (t, z) about its mean, with at most `max_points` points
/// (values below 2 count as 2). A `z` with gaps (NaN) is read on its longest gap-free
/// stretch (see [`super::gaps`]).
///
/// # Errors
///
/// The input errors of [`super::analyse_displacement`].
pub fn amplitude_spectrum(
    t: &[f64],
    z: &[f64],
    max_points: usize,
) -> Result<Spectrum, AnalysisError> {
    let (t, z) = match find_gaps(t, z) {
        Some((_, stretch)) if t.len() == z.len() => (&t[stretch.clone()], &z[stretch]),
        _ => (t, z),
    };
    let tb = build_timebase(t, z)?;
    let mean = tb.z.iter().sum::<f64>() / tb.z.len() as f64;
    Ok(PaddedSpectrum::new(&tb.z, tb.dt, mean).summary(&tb.z, tb.timing, max_points))
}

/// The plain FFT peak of uniformly sampled `z`: rfft of (z − mean), no window, no padding,
/// argmax of |X_k| over k ≥ 1, f = k·fs/n. `None` for fewer than 3 samples or a
/// non-positive sample rate.
#[must_use]
pub fn unpadded_fft_peak(z: &[f64], sample_rate_hz: f64) -> Option<UnpaddedPeak> {
    let n = z.len();
    if n < 3 || !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return None;
    }
    let mean = z.iter().sum::<f64>() / n as f64;
    let (bin, value) = forward_fft(n, z.iter().map(|v| v - mean), |x| {
        x.iter()
            .enumerate()
            .skip(1)
            .map(|(k, c)| (k, c.norm_sqr().sqrt()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    })?;
    Some(UnpaddedPeak {
        bin,
        n_fft: n,
        frequency_hz: bin as f64 * sample_rate_hz / n as f64,
        amplitude_m: 2.0 * value / n as f64,
    })
}

/// An FFT plan's buffers, kept with it: zeroed megabyte-sized vectors allocated for every
/// transform cost as much as the transform of a padded 10 s record.
struct FftBuffers {
    input: Vec<f64>,
    output: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

thread_local! {
    /// FFT plans by size, kept per thread: planning a 2¹⁷-point transform computes its
    /// twiddle factors, which costs more than the transform itself. A pure cache: the
    /// results do not depend on it.
    static PLANNER: std::cell::RefCell<RealFftPlanner<f64>> =
        std::cell::RefCell::new(RealFftPlanner::new());
    /// The buffers of the last transform this thread ran, reused when large enough.
    static BUFFERS: std::cell::RefCell<FftBuffers> = const {
        std::cell::RefCell::new(FftBuffers {
            input: Vec::new(),
            output: Vec::new(),
            scratch: Vec::new(),
        })
    };
}

/// `read(X)` of X = rfft of `values` zero-padded to `n_fft` (bins 0 … n_fft/2).
pub(crate) fn forward_fft<R>(
    n_fft: usize,
    values: impl Iterator<Item = f64>,
    read: impl FnOnce(&[Complex<f64>]) -> R,
) -> R {
    let r2c = PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n_fft));
    BUFFERS.with(|buffers| {
        let buffers = &mut *buffers.borrow_mut();
        buffers.input.clear();
        buffers.input.extend(values.take(n_fft));
        buffers.input.resize(n_fft, 0.0);
        // The transform overwrites all of its output and scratch, so only their lengths
        // are set (`resize` zeroes only what it adds); the input is its scratch too, so it
        // is filled again every time.
        let zero = Complex::new(0.0, 0.0);
        buffers.output.resize(n_fft / 2 + 1, zero);
        buffers.scratch.resize(r2c.get_scratch_len(), zero);
        r2c.process_with_scratch(
            &mut buffers.input,
            &mut buffers.output,
            &mut buffers.scratch,
        )
        .expect("buffers are sized by the plan itself");
        read(&buffers.output)
    })
}

/// Length of the zero-padded transform of an `n`-sample record (module doc).
pub(crate) fn padded_length(n: usize) -> usize {
    (PADDING_FACTOR * n)
        .next_power_of_two()
        .min(MAX_FFT_LEN)
        .max(n)
}

/// (z_i − baseline)·w_i with the periodic Hann window w_i = ½ − ½·cos(2πi/N), and Σw_i.
pub(crate) fn hann_windowed(z: &[f64], baseline: f64) -> (Vec<f64>, f64) {
    let step = std::f64::consts::TAU / z.len() as f64;
    let mut window_sum = 0.0;
    let windowed = z
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let w = 0.5 - 0.5 * (step * i as f64).cos();
            window_sum += w;
            (v - baseline) * w
        })
        .collect();
    (windowed, window_sum)
}

/// What a padded spectrum is, apart from its values: the record, the transform's length
/// and its bins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PaddedGrid {
    pub n_samples: usize,
    /// Zero-padded FFT length.
    pub n_fft: usize,
    pub sample_rate_hz: f64,
    /// fs/n_fft (Hz).
    pub bin_hz: f64,
}

impl PaddedGrid {
    /// The grid of an `n`-sample record at interval `dt` (s).
    pub fn new(n: usize, dt: f64) -> Self {
        let n_fft = padded_length(n);
        let sample_rate_hz = 1.0 / dt;
        Self {
            n_samples: n,
            n_fft,
            sample_rate_hz,
            bin_hz: sample_rate_hz / n_fft as f64,
        }
    }

    /// Frequency of padded bin `k` (Hz).
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.bin_hz
    }

    /// Bins 0 … n_fft/2.
    pub fn bins(&self) -> usize {
        self.n_fft / 2 + 1
    }

    /// Amplitude (m) of bin `k` from the modulus of its transform value, for window sum
    /// `window_sum`: DC and (even n_fft) Nyquist have no negative-frequency twin.
    pub fn amplitude(&self, k: usize, modulus: f64, window_sum: f64) -> f64 {
        let one_sided = if k == 0 || (k == self.bins() - 1 && self.n_fft.is_multiple_of(2)) {
            1.0
        } else {
            2.0
        };
        one_sided * modulus / window_sum
    }

    /// Record length T = N/fs, the period of the Hann window (s).
    pub fn window_length_s(&self) -> f64 {
        self.n_samples as f64 / self.sample_rate_hz
    }

    /// Lowest frequency searched for peaks: 2/T, the edge of the DC main lobe (Hz).
    pub fn min_peak_hz(&self) -> f64 {
        2.0 / self.window_length_s()
    }

    /// First bin searched for peaks, the one at or above [`Self::min_peak_hz`].
    pub fn first_peak_bin(&self) -> usize {
        (self.min_peak_hz() / self.bin_hz).ceil() as usize
    }

    /// The peak at bin `k` of amplitude `a`, refined by a parabola through the logarithms
    /// of `k` and its neighbours (their amplitudes from `amplitude_at`), when both exist
    /// and are positive.
    pub fn interpolated_peak(
        &self,
        k: usize,
        a: f64,
        mut amplitude_at: impl FnMut(usize) -> f64,
    ) -> SpectralPeak {
        if k > 0 && k + 1 < self.bins() {
            let (l, r) = (amplitude_at(k - 1), amplitude_at(k + 1));
            if l > 0.0 && r > 0.0 {
                let (l, c, r) = (l.ln(), a.ln(), r.ln());
                let curvature = l - 2.0 * c + r;
                let p = if curvature < 0.0 {
                    (0.5 * (l - r) / curvature).clamp(-0.5, 0.5)
                } else {
                    0.0
                };
                return SpectralPeak {
                    frequency_hz: (k as f64 + p) * self.bin_hz,
                    amplitude_m: (c - 0.25 * (l - r) * p).exp(),
                };
            }
        }
        SpectralPeak {
            frequency_hz: self.frequency(k),
            amplitude_m: a,
        }
    }
}

/// The padded spectrum's dominant peak: its bin and interpolated value, with the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PeakReading {
    pub grid: PaddedGrid,
    pub peak: Option<(usize, SpectralPeak)>,
}

impl PeakReading {
    /// The served form of a spectrum with the points `points` (frequencies, amplitudes)
    /// of the record `z` it was made from, made uniform as `timing` says.
    pub fn document(&self, z: &[f64], timing: Timing, points: (Vec<f64>, Vec<f64>)) -> Spectrum {
        let grid = &self.grid;
        Spectrum {
            frequencies_hz: points.0,
            amplitudes_m: points.1,
            window: "hann",
            n_samples: grid.n_samples,
            n_fft: grid.n_fft,
            sample_rate_hz: grid.sample_rate_hz,
            bin_spacing_hz: grid.bin_hz,
            resolution_hz: grid.sample_rate_hz / grid.n_samples as f64,
            timing,
            peak: self.peak.map(|(_, p)| p),
            unpadded_peak: unpadded_fft_peak(z, grid.sample_rate_hz),
        }
    }
}

/// The full zero-padded Hann amplitude spectrum, before thinning.
#[derive(Debug, Clone)]
pub(crate) struct PaddedSpectrum {
    pub grid: PaddedGrid,
    /// Amplitude of bin k = 0 … n_fft/2 (m).
    pub amplitudes: Vec<f64>,
}

impl PaddedSpectrum {
    /// Hann-windowed, zero-padded spectrum of `z` (uniform, interval `dt`) about `baseline`.
    pub fn new(z: &[f64], dt: f64, baseline: f64) -> Self {
        let grid = PaddedGrid::new(z.len(), dt);
        let (windowed, window_sum) = hann_windowed(z, baseline);
        let amplitudes = forward_fft(grid.n_fft, windowed.into_iter(), |x| {
            x.iter()
                .enumerate()
                .map(|(k, c)| grid.amplitude(k, c.norm_sqr().sqrt(), window_sum))
                .collect()
        });
        Self { grid, amplitudes }
    }

    /// Bin of the largest amplitude at or above [`PaddedGrid::min_peak_hz`], and the
    /// interpolated peak there.
    pub fn peak(&self) -> Option<(usize, SpectralPeak)> {
        let (k, &a) = self
            .amplitudes
            .iter()
            .enumerate()
            .skip(self.grid.first_peak_bin())
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        (a.is_finite() && a > 0.0)
            .then(|| (k, self.grid.interpolated_peak(k, a, |j| self.amplitudes[j])))
    }

    /// The dominant peak with the grid.
    pub fn peak_reading(&self) -> PeakReading {
        PeakReading {
            grid: self.grid,
            peak: self.peak(),
        }
    }

    /// The served form: at most `max_points` points (none for 0, at least 2 otherwise),
    /// plus both peaks.
    pub fn summary(&self, z: &[f64], timing: Timing, max_points: usize) -> Spectrum {
        let max_points = if max_points == 0 {
            0
        } else {
            max_points.max(2)
        };
        let group = self.amplitudes.len().div_ceil(max_points.max(1));
        let points = self
            .amplitudes
            .chunks(group)
            .take(max_points)
            .enumerate()
            .map(|(g, chunk)| {
                let (j, &a) = chunk
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.total_cmp(b.1))
                    .unwrap_or((0, &0.0));
                (self.grid.frequency(g * group + j), a)
            })
            .unzip();
        self.peak_reading().document(z, timing, points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn sine(n: usize, fs: f64, f: f64, amplitude: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let z = t
            .iter()
            .map(|&t| 0.37 + amplitude * (TAU * f * t + 0.3).sin())
            .collect();
        (t, z)
    }

    #[test]
    fn bin_centred_sine_of_amplitude_a_reads_a_at_its_peak() {
        // 10 s at 60 Hz: bins of 0.1 Hz; 2.0 Hz is bin 20.
        let (t, z) = sine(600, 60.0, 2.0, 0.012);
        let s = amplitude_spectrum(&t, &z, 4096).unwrap();
        let peak = s.peak.unwrap();
        assert!((peak.amplitude_m / 0.012 - 1.0).abs() < 1e-3, "{peak:?}");
        assert!((peak.frequency_hz - 2.0).abs() < 1e-4, "{peak:?}");
        // The served point nearest 2 Hz reads A too (the padded grid holds 2 Hz within
        // 1/16 of a record bin).
        let k = s
            .frequencies_hz
            .iter()
            .position(|&f| (f - 2.0).abs() < s.bin_spacing_hz)
            .unwrap();
        assert!((s.amplitudes_m[k] / 0.012 - 1.0).abs() < 3e-3);
    }

    #[test]
    fn unpadded_bin_centred_sine_reads_a_at_its_bin_exactly() {
        let n = 512;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / 64.0).collect();
        let z: Vec<f64> = t.iter().map(|&t| 0.005 * (TAU * 3.125 * t).cos()).collect();
        let p = PaddedSpectrum::new(&z, 1.0 / 64.0, 0.0);
        // n_fft = 4096 = 8 n, so record bin 25 is padded bin 200.
        assert_eq!(p.grid.n_fft, 4096);
        assert!((p.amplitudes[200] / 0.005 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn off_bin_sine_peak_is_within_0_01_hz_over_10_s() {
        for f in [1.7234, 2.4439, 2.9, 3.95, 7.77] {
            let (t, z) = sine(600, 60.0, f, 0.02);
            let peak = amplitude_spectrum(&t, &z, 1024).unwrap().peak.unwrap();
            assert!((peak.frequency_hz - f).abs() < 0.01, "{f}: {peak:?}");
            assert!((peak.frequency_hz - f).abs() < 1e-3, "{f}: {peak:?}");
            assert!(
                (peak.amplitude_m / 0.02 - 1.0).abs() < 2e-3,
                "{f}: {peak:?}"
            );
        }
    }

    #[test]
    fn served_spectrum_is_capped_and_spans_dc_to_nyquist() {
        let (t, z) = sine(10_000, 1000.0, 2.9, 0.01);
        let s = amplitude_spectrum(&t, &z, 4096).unwrap();
        assert_eq!(s.n_fft, 131_072);
        assert!(s.frequencies_hz.len() <= 4096);
        assert_eq!(s.frequencies_hz.len(), s.amplitudes_m.len());
        assert!(s.frequencies_hz[0] < 0.1);
        assert!(*s.frequencies_hz.last().unwrap() > 499.0);
        assert!(s.frequencies_hz.windows(2).all(|w| w[1] > w[0]));
        let (fmax, amax) = s
            .frequencies_hz
            .iter()
            .zip(&s.amplitudes_m)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        assert!((fmax - 2.9).abs() < 0.1 && (amax / 0.01 - 1.0).abs() < 5e-3);
    }

    #[test]
    fn fft_length_is_a_power_of_two_at_least_8_times_the_record_capped_at_2_18() {
        for (n, expected) in [
            (601, 8192),
            (10_000, 131_072),
            (40_000, 262_144),
            (300_000, 300_000),
        ] {
            let z: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin()).collect();
            assert_eq!(PaddedSpectrum::new(&z, 0.01, 0.0).grid.n_fft, expected);
        }
    }
}
