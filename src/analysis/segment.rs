//! Which part of the record is analysed, and the rest value.
//!
//! **Free tests** start at the release. The record may begin with the body held still
//! (the hold) or at the release itself. The hold is the initial run of samples within δ
//! of z_0, where δ = max(5σ, 2 % of the range of z) and σ is the marking noise; the first
//! *departure* is the first sample beyond δ that the next sample confirms (same side).
//! If the hold lasts at least three samples the release is its last sample and the held
//! level is the hold's median; otherwise the record starts at the release, which is the
//! extreme (farthest from rest) of the samples before the departure. The rest value is the
//! median of the last 20 % of the record (at least five samples), where a decayed motion
//! has settled.
//!
//! **Forced tests** analyse the steady state. The record is cut into whole cycles of the
//! excitation frequency f; each cycle's phasor (a, b) of a·sin 2πft + b·cos 2πft (+ offset)
//! is compared with the phasor of the last third of the record (at least two cycles). The
//! steady segment starts at the first cycle from which every later cycle is within
//! max(5 % of that amplitude, 5σ·√(2/m)) of it (m samples per cycle; σ√(2/m) is the
//! standard error of a or b), and what comes before (the start-up transient) is dropped.

use serde::Serialize;

use super::forced::{GridWave, phasor_coefficients};
use super::stats::median;
use super::timebase::Timebase;

/// The part of the record that was analysed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// First analysed time (s).
    pub start_s: f64,
    /// Last analysed time (s).
    pub end_s: f64,
    /// Index of the first analysed sample in the input arrays.
    pub start_index: usize,
    /// Index of the last analysed sample in the input arrays (inclusive).
    pub end_index: usize,
    /// Time dropped before the segment: the hold (free) or the transient (forced) (s).
    pub dropped_s: f64,
    /// What the start is.
    pub basis: SegmentBasis,
}

/// How the start of the [`Segment`] was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentBasis {
    /// Free test: a hold was found and the segment starts at its last sample.
    ReleaseAfterHold,
    /// Free test: the record starts at the release (its initial extreme).
    ReleaseAtStart,
    /// Free test without a clear departure from the initial value: the whole record.
    NoReleaseFound,
    /// Forced test: the steady state after the dropped transient.
    SteadyState,
    /// Forced test where no steady state could be told apart: the whole record.
    WholeRecord,
}

impl Segment {
    /// The segment from uniform index `start` to the end of `tb`.
    pub(crate) fn from_uniform(tb: &Timebase, start: usize, basis: SegmentBasis) -> Self {
        let start_s = tb.time(start);
        let end_s = tb.time(tb.z.len() - 1);
        Self {
            start_s,
            end_s,
            start_index: tb.original_index(start_s),
            end_index: tb.sample_t.len() - 1,
            dropped_s: start_s - tb.t0,
            basis,
        }
    }
}

/// Rest value of a free test: median of the last 20 % (at least five samples) (m).
pub(crate) fn free_rest_value(z: &[f64]) -> f64 {
    let tail = (z.len() / 5).max(5).min(z.len());
    median(&mut z[z.len() - tail..].to_vec()).unwrap_or(z[z.len() - 1])
}

/// The largest |z − rest| in the part [`free_rest_value`] uses (m).
pub(crate) fn tail_excursion(z: &[f64], rest: f64) -> f64 {
    let tail = (z.len() / 5).max(5).min(z.len());
    z[z.len() - tail..]
        .iter()
        .fold(0.0, |m: f64, v| m.max((v - rest).abs()))
}

/// The release of a free test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Release {
    /// Uniform index of the release.
    pub index: usize,
    /// Displacement at the release: the hold's median or the initial extreme (m).
    pub level_m: f64,
    pub basis: SegmentBasis,
}

/// Finds the release (see the module doc); `noise` is the marking-noise σ (m).
pub(crate) fn find_release(z: &[f64], noise: f64) -> Release {
    let (lo, hi) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let threshold = (5.0 * noise).max(0.02 * (hi - lo));
    let beyond = |i: usize| {
        let d = z[i] - z[0];
        (d.abs() > threshold).then_some(d.signum())
    };
    let departure =
        (1..z.len()).find(
            |&i| match (beyond(i), z.get(i + 1).map(|_| beyond(i + 1))) {
                (Some(side), Some(Some(next))) => side == next,
                (Some(_), None) => true,
                _ => false,
            },
        );
    let Some(j) = departure else {
        return Release {
            index: 0,
            level_m: z[0],
            basis: SegmentBasis::NoReleaseFound,
        };
    };
    if j >= 3 {
        return Release {
            index: j - 1,
            level_m: median(&mut z[..j].to_vec()).unwrap_or(z[0]),
            basis: SegmentBasis::ReleaseAfterHold,
        };
    }
    // The departure's side tells the direction of motion: the release is the sample
    // farthest the other way.
    let away = -(z[j] - z[0]).signum();
    let index = (0..j)
        .max_by(|&a, &b| (away * z[a]).total_cmp(&(away * z[b])))
        .unwrap_or(0);
    Release {
        index,
        level_m: z[index],
        basis: SegmentBasis::ReleaseAtStart,
    }
}

/// The steady state of a forced test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SteadyState {
    /// Uniform index where the steady segment starts.
    pub start: usize,
    pub basis: SegmentBasis,
}

/// Finds the steady state at excitation frequency `frequency_hz` (see the module doc).
pub(crate) fn find_steady_state(tb: &Timebase, frequency_hz: f64, noise: f64) -> SteadyState {
    let whole = SteadyState {
        start: 0,
        basis: SegmentBasis::WholeRecord,
    };
    let n = tb.z.len();
    let per_cycle = tb.sample_rate_hz() / frequency_hz;
    let cycles = (n as f64 / per_cycle).floor() as usize;
    if per_cycle < 4.0 || cycles < 4 {
        return whole;
    }
    let bound = |k: usize| ((k as f64 * per_cycle).round() as usize).min(n);
    let wave = GridWave::new(tb, frequency_hz);
    let phasor = |from: usize, to: usize| {
        phasor_coefficients(to - from, |i| (wave.on_grid(from + i), tb.z[from + i]))
    };
    let reference_cycles = cycles.div_ceil(3).max(2);
    let Some((a_ref, b_ref)) = phasor(bound(cycles - reference_cycles), bound(cycles)) else {
        return whole;
    };
    let tolerance = (0.05 * a_ref.hypot(b_ref)).max(5.0 * noise * (2.0 / per_cycle).sqrt());
    let first_steady = (0..cycles)
        .rev()
        .take_while(|&k| {
            phasor(bound(k), bound(k + 1))
                .is_some_and(|(a, b)| (a - a_ref).hypot(b - b_ref) <= tolerance)
        })
        .last();
    match first_steady {
        Some(k) if k + reference_cycles <= cycles => SteadyState {
            start: bound(k),
            basis: SegmentBasis::SteadyState,
        },
        _ => whole,
    }
}
