//! The dominant peak of the zero-padded Hann spectrum (see [`super::spectrum`]) without
//! computing every padded bin.
//!
//! Where only the peak is wanted (a forced test's spectrum, whose stored analysis keeps no
//! points), the padded transform of n_fft points is mostly wasted: a 10 s record at 1 kHz
//! is padded to 131 072 points to read the three bins around one maximum. Here:
//!
//! 1. the same windowed record is transformed with a coarse length n_c, the power of two
//!    at least [`COARSE_FACTOR`]·N (N the record's samples), no larger than n_fft. Both are
//!    powers of two, so coarse bin j is padded bin R·j (R = n_fft/n_c) at the same
//!    frequency, and the coarse bins sample the spectrum at least twice per record
//!    resolution 1/T: a Hann main lobe (4/T wide) spans 8 coarse bins or more, and its
//!    largest coarse sample is within 0.4 dB of its peak;
//! 2. candidates are the coarse local maxima (among bins at or above 2/T, the first one
//!    included) of at least [`CANDIDATE_SHARE`] of the largest; around each, the padded
//!    bins strictly between its two coarse neighbours are evaluated directly, as sums
//!    Σ_i x_i·e^{−2πj·ik/n_fft} over the windowed record;
//! 3. the largest evaluated bin at or above 2/T is the peak, refined as the full spectrum
//!    refines it, from its two padded neighbours.
//!
//! This reads the padded bin the full spectrum reads whenever that bin lies within one
//! coarse bin of a coarse local maximum of at least half the largest, which holds for
//! every spectrum made of Hann main lobes (the peak of a lobe is within one coarse bin of
//! its largest coarse sample); the tests compare both on sines, two close modes, decays
//! and noise. Values agree with the full transform's to rounding (~1e−12 relative).
//! Records whose padded length is not a power of two (longer than the padding cap) are
//! transformed in full.

use super::spectrum::{PaddedGrid, PaddedSpectrum, PeakReading, forward_fft, hann_windowed};

/// The coarse transform holds at least this many points per record sample.
const COARSE_FACTOR: usize = 2;
/// Coarse local maxima below this share of the largest coarse bin are not candidates.
const CANDIDATE_SHARE: f64 = 0.5;
/// Samples between exact phasors when summing one bin (the rotation's rounding stays
/// below ~1e−14 over a block).
const RESYNC: usize = 256;
/// Bins summed in one pass over the record.
const LANES: usize = 8;

/// The peak [`PaddedSpectrum::new`]`(z, dt, baseline).peak()` reads, with its grid.
pub(crate) fn padded_peak(z: &[f64], dt: f64, baseline: f64) -> PeakReading {
    let grid = PaddedGrid::new(z.len(), dt);
    let coarse_len = (COARSE_FACTOR * z.len()).next_power_of_two();
    if !grid.n_fft.is_power_of_two() || coarse_len >= grid.n_fft {
        return PaddedSpectrum::new(z, dt, baseline).peak_reading();
    }
    let ratio = grid.n_fft / coarse_len;
    let (windowed, window_sum) = hann_windowed(z, baseline);
    let coarse: Vec<f64> = forward_fft(coarse_len, windowed.iter().copied(), |x| {
        x.iter().map(|c| c.norm_sqr().sqrt()).collect()
    });
    let first = grid.first_peak_bin();
    let last = grid.bins() - 1;
    // Coarse bins from the one at or before the first searched padded bin.
    let low = first / ratio;
    let largest = coarse
        .iter()
        .skip(first.div_ceil(ratio))
        .copied()
        .fold(0.0, f64::max);
    if !(largest.is_finite() && largest > 0.0) {
        return PeakReading { grid, peak: None };
    }
    let mut bins: Vec<usize> = Vec::new();
    for j in low..coarse.len() {
        let value = coarse[j];
        let left = if j > low { coarse[j - 1] } else { 0.0 };
        let right = coarse.get(j + 1).copied().unwrap_or(0.0);
        if value >= CANDIDATE_SHARE * largest && value >= left && value >= right {
            let from = (ratio * j.saturating_sub(1) + 1).max(first);
            let to = (ratio * (j + 1) - 1).min(last);
            bins.extend(from..=to);
        }
    }
    bins.sort_unstable();
    bins.dedup();
    let mut amplitudes = padded_bins(&windowed, &grid, window_sum, &bins);
    let Some((k, a)) = amplitudes
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .filter(|&(_, a)| a.is_finite() && a > 0.0)
    else {
        return PeakReading { grid, peak: None };
    };
    let neighbours: Vec<usize> = [k.wrapping_sub(1), k + 1]
        .into_iter()
        .filter(|j| *j <= last && !bins.contains(j))
        .collect();
    amplitudes.extend(padded_bins(&windowed, &grid, window_sum, &neighbours));
    let amplitude_at = |j: usize| {
        amplitudes
            .iter()
            .find(|(i, _)| *i == j)
            .map_or(0.0, |(_, a)| *a)
    };
    PeakReading {
        grid,
        peak: Some((k, grid.interpolated_peak(k, a, amplitude_at))),
    }
}

/// (k, amplitude of padded bin k) for each of `bins`, summed directly over the windowed
/// record: each bin's phasor e^{−2πj·ik/n_fft} is turned sample by sample and set exactly
/// every [`RESYNC`] samples; [`LANES`] bins share each pass over the record, so that their
/// turns run side by side instead of one long dependent chain.
fn padded_bins(
    windowed: &[f64],
    grid: &PaddedGrid,
    window_sum: f64,
    bins: &[usize],
) -> Vec<(usize, f64)> {
    let mut out = Vec::with_capacity(bins.len());
    for group in bins.chunks(LANES) {
        let mut theta = [0.0; LANES];
        for (t, &k) in theta.iter_mut().zip(group) {
            *t = -std::f64::consts::TAU * k as f64 / grid.n_fft as f64;
        }
        let (step_s, step_c): ([f64; LANES], [f64; LANES]) =
            (theta.map(|t| t.sin()), theta.map(|t| t.cos()));
        let (mut re, mut im) = ([0.0; LANES], [0.0; LANES]);
        for (block, values) in windowed.chunks(RESYNC).enumerate() {
            let at = (block * RESYNC) as f64;
            let mut s = theta.map(|t| (t * at).sin());
            let mut c = theta.map(|t| (t * at).cos());
            for &x in values {
                for b in 0..LANES {
                    re[b] += x * c[b];
                    im[b] += x * s[b];
                    (s[b], c[b]) = (
                        s[b] * step_c[b] + c[b] * step_s[b],
                        c[b] * step_c[b] - s[b] * step_s[b],
                    );
                }
            }
        }
        for (b, &k) in group.iter().enumerate() {
            out.push((k, grid.amplitude(k, re[b].hypot(im[b]), window_sum)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// The zoomed reading against the full padded spectrum's: the same bin, the refined
    /// frequency and amplitude to 1e−9 relative.
    fn assert_same_peak(z: &[f64], dt: f64, baseline: f64) {
        let full = PaddedSpectrum::new(z, dt, baseline).peak_reading();
        let zoomed = padded_peak(z, dt, baseline);
        assert_eq!(zoomed.grid, full.grid);
        match (zoomed.peak, full.peak) {
            (Some((k, p)), Some((k0, p0))) => {
                assert_eq!(k, k0, "{p:?} against {p0:?}");
                assert!((p.frequency_hz / p0.frequency_hz - 1.0).abs() < 1e-9);
                assert!((p.amplitude_m / p0.amplitude_m - 1.0).abs() < 1e-9);
            }
            (None, None) => {}
            other => panic!("{other:?}"),
        }
    }

    /// A deterministic uniform value in [−1, 1) (xorshift).
    fn noise(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn sines_on_and_off_the_padded_bins_read_the_same_peak() {
        for (n, fs) in [
            (600, 60.0),
            (10_000, 1000.0),
            (9_973, 1000.0),
            (1_801, 60.0),
        ] {
            for f in [0.9, 1.7234, 2.9, 3.95, 7.77, 20.75] {
                let z: Vec<f64> = (0..n)
                    .map(|i| 0.37 + 0.01 * (TAU * f * i as f64 / fs + 0.3).sin())
                    .collect();
                assert_same_peak(&z, 1.0 / fs, 0.37);
            }
        }
    }

    #[test]
    fn two_close_modes_of_nearly_equal_height_read_the_same_peak() {
        let fs = 1000.0;
        for (f2, a2) in [(2.0, 0.0099), (2.15, 0.01), (2.3, 0.0101), (20.75, 0.0098)] {
            let z: Vec<f64> = (0..10_000)
                .map(|i| {
                    let t = i as f64 / fs;
                    0.01 * (TAU * 1.9 * t).sin() + a2 * (TAU * f2 * t + 1.0).sin()
                })
                .collect();
            assert_same_peak(&z, 1.0 / fs, 0.0);
        }
    }

    #[test]
    fn decays_and_noise_read_the_same_peak() {
        let mut state = 0x9E37_79B9_7F4A_7C15;
        for zeta in [0.01, 0.1, 0.3] {
            let (fs, f) = (60.0, 1.762);
            let w = TAU * f;
            let z: Vec<f64> = (0..600)
                .map(|i| {
                    let t = i as f64 / fs;
                    0.4 + 0.05 * (-zeta * w * t).exp() * (w * t).cos() + 1e-4 * noise(&mut state)
                })
                .collect();
            assert_same_peak(&z, 1.0 / fs, 0.4);
        }
        for n in [300, 4_096, 10_000] {
            let z: Vec<f64> = (0..n).map(|_| noise(&mut state)).collect();
            assert_same_peak(&z, 1e-3, 0.0);
        }
    }

    #[test]
    fn a_record_without_a_peak_reads_none_and_a_long_one_is_transformed_whole() {
        assert_eq!(padded_peak(&[0.2; 512], 0.01, 0.2).peak, None);
        let z: Vec<f64> = (0..300_000).map(|i| (i as f64 * 0.01).sin()).collect();
        assert_same_peak(&z, 1e-3, 0.0);
    }
}
