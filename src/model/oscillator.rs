//! Fast sampled sinusoids: `sin(ω·k + φ)` and `cos(ω·k + φ)` for k = 0, 1, 2, … without a
//! `sin` per sample.
//!
//! The phasor `(sin, cos)` is rotated by the fixed per-sample angle and re-anchored with an
//! exact `sin_cos` every [`RESYNC`] samples, so rounding error stays below ~1e-13 relative
//! however long the record.

use std::ops::Range;

/// Samples between exact re-anchorings of the rotating phasor.
pub const RESYNC: usize = 256;

/// Independent phasors rotated side by side (samples k, k+1, …, k+PHASORS−1), so the
/// recurrences do not wait on each other and the compiler can vectorise them.
const PHASORS: usize = 4;

/// Calls `block(k0, sin, cos)` for k in `rows` in consecutive blocks of at most
/// [`RESYNC`] samples, where `sin[j]` and `cos[j]` are `sin(omega_per_sample·(k0 + j) +
/// phase_rad)` and its cosine.
///
/// The phasor is anchored at the multiples of [`RESYNC`] whatever `rows` are, so the
/// values of a sample are the same, bit for bit, in every range that holds it: a part of
/// a record is its part of the whole.
pub fn for_each_phasor_block(
    rows: Range<usize>,
    omega_per_sample: f64,
    phase_rad: f64,
    mut block: impl FnMut(usize, &[f64], &[f64]),
) {
    let (rot_s, rot_c) = (omega_per_sample * PHASORS as f64).sin_cos();
    let mut sin = [0.0; RESYNC];
    let mut cos = [0.0; RESYNC];
    let n = rows.end;
    let first = rows.start - rows.start % RESYNC;
    for k0 in (first..n).step_by(RESYNC) {
        let len = RESYNC.min(n - k0);
        let mut s = [0.0; PHASORS];
        let mut c = [0.0; PHASORS];
        for j in 0..PHASORS {
            (s[j], c[j]) = (omega_per_sample * (k0 + j) as f64 + phase_rad).sin_cos();
        }
        let (sin, cos) = (&mut sin[..len], &mut cos[..len]);
        for (gs, gc) in sin
            .chunks_exact_mut(PHASORS)
            .zip(cos.chunks_exact_mut(PHASORS))
        {
            for j in 0..PHASORS {
                (gs[j], gc[j]) = (s[j], c[j]);
                let next_s = s[j] * rot_c + c[j] * rot_s;
                c[j] = c[j] * rot_c - s[j] * rot_s;
                s[j] = next_s;
            }
        }
        let done = len - len % PHASORS;
        sin[done..].copy_from_slice(&s[..len - done]);
        cos[done..].copy_from_slice(&c[..len - done]);
        let skip = rows.start.saturating_sub(k0);
        block(k0 + skip, &sin[skip..], &cos[skip..]);
    }
}

/// Adds `amplitude·sin(omega_per_sample·k + phase_rad)` to `out[k − first]` for k from
/// `first` on (`out` holds samples `first..first + out.len()`).
pub fn add_sine(
    out: &mut [f64],
    first: usize,
    amplitude: f64,
    omega_per_sample: f64,
    phase_rad: f64,
) {
    let rows = first..first + out.len();
    for_each_phasor_block(rows, omega_per_sample, phase_rad, |k0, sin, _| {
        let at = k0 - first;
        for (value, s) in out[at..at + sin.len()].iter_mut().zip(sin) {
            *value += amplitude * s;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_direct_sine_over_a_million_samples() {
        let n = 1_000_000;
        let omega = 2.0 * std::f64::consts::PI * 2.9 / 100_000.0;
        let mut out = vec![0.0; n];
        add_sine(&mut out, 0, 0.01, omega, 0.3);
        let worst = out
            .iter()
            .enumerate()
            .map(|(k, v)| (v - 0.01 * (omega * k as f64 + 0.3).sin()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-15, "{worst}");
    }

    #[test]
    fn blocks_cover_every_sample_once_with_sine_and_cosine_within_1e_13() {
        let (n, omega, phase) = (1_003, 0.0371, -1.2);
        let mut seen = 0;
        let mut worst: f64 = 0.0;
        for_each_phasor_block(0..n, omega, phase, |k0, sin, cos| {
            assert_eq!(k0, seen);
            assert_eq!(sin.len(), cos.len());
            for (j, (s, c)) in sin.iter().zip(cos).enumerate() {
                let (s0, c0) = (omega * (k0 + j) as f64 + phase).sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
            seen += sin.len();
        });
        assert_eq!(seen, n);
        assert!(worst < 1e-13, "{worst}");
    }

    #[test]
    fn any_part_of_a_record_is_that_part_of_the_whole_bit_for_bit() {
        let (n, omega, phase) = (1_100, 0.0371, -1.2);
        let mut whole = vec![0.0; n];
        add_sine(&mut whole, 0, 0.02, omega, phase);
        for (start, end) in [
            (0, 1),
            (3, 300),
            (255, 257),
            (256, 512),
            (700, 1_100),
            (1_099, 1_100),
        ] {
            let mut part = vec![0.0; end - start];
            add_sine(&mut part, start, 0.02, omega, phase);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&part), bits(&whole[start..end]), "{start}..{end}");
        }
        let mut empty: [f64; 0] = [];
        add_sine(&mut empty, 40, 1.0, omega, phase);
    }
}
