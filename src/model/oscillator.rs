//! Fast sampled sinusoids: `A·sin(ω·k + φ)` for k = 0, 1, 2, … without a `sin` per sample.
//!
//! The phasor `(sin, cos)` is rotated by the fixed per-sample angle and re-anchored with an
//! exact `sin_cos` every [`RESYNC`] samples, so rounding error stays below ~1e-13 relative
//! however long the record.

/// Samples between exact re-anchorings of the rotating phasor.
pub const RESYNC: usize = 256;

/// Independent phasors rotated side by side (samples k, k+1, …, k+PHASORS−1), so the
/// recurrences do not wait on each other and the compiler can vectorise them.
const PHASORS: usize = 4;

/// Adds `amplitude·sin(omega_per_sample·k + phase_rad)` to `out[k]` for every k.
pub fn add_sine(out: &mut [f64], amplitude: f64, omega_per_sample: f64, phase_rad: f64) {
    let (rot_s, rot_c) = (omega_per_sample * PHASORS as f64).sin_cos();
    for (block, chunk) in out.chunks_mut(RESYNC).enumerate() {
        let k0 = block * RESYNC;
        let mut s = [0.0; PHASORS];
        let mut c = [0.0; PHASORS];
        for j in 0..PHASORS {
            (s[j], c[j]) = (omega_per_sample * (k0 + j) as f64 + phase_rad).sin_cos();
        }
        let mut groups = chunk.chunks_exact_mut(PHASORS);
        for group in &mut groups {
            for j in 0..PHASORS {
                group[j] += amplitude * s[j];
                let next_s = s[j] * rot_c + c[j] * rot_s;
                c[j] = c[j] * rot_c - s[j] * rot_s;
                s[j] = next_s;
            }
        }
        for (value, sj) in groups.into_remainder().iter_mut().zip(s) {
            *value += amplitude * sj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_direct_sine_over_a_million_samples() {
        let n = 1_000_000;
        let omega = 2.0 * std::f64::consts::PI * 2.9 / 100_000.0;
        let mut out = vec![0.0; n];
        add_sine(&mut out, 0.01, omega, 0.3);
        let worst = out
            .iter()
            .enumerate()
            .map(|(k, v)| (v - 0.01 * (omega * k as f64 + 0.3).sin()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-15, "{worst}");
    }
}
