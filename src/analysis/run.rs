//! The analysis stored with every run: `{"z_s": …, "z_u": …}`, one
//! [`DisplacementAnalysis`] per displacement channel, or the reason it could not be made.
//!
//! A channel that cannot be analysed (a constant signal, too few samples) does not fail
//! the run: its entry is `{"error": {"code", "message"}}` instead. Simulated and
//! experimental runs are analysed by the same code, so their numbers compare field by
//! field; [`AnalysisContext::for_excitation`] says how a simulated excitation is read.

use super::gaps::find_gaps;
use super::{AnalysisContext, DisplacementAnalysis, TestKind, Warning, analyse_displacement};
use crate::model::excitation::Excitation;
use crate::model::params::Params;
use serde::Serialize;

/// Why a channel has no analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisFailure {
    /// Stable code of the [`super::AnalysisError`], e.g. `constant_signal`.
    pub code: &'static str,
    pub message: String,
}

/// The analysis of one channel, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ChannelAnalysis {
    Analysed(Box<DisplacementAnalysis>),
    Failed { error: AnalysisFailure },
}

/// The analyses of a run's displacement channels.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunAnalysis {
    /// Sprung-mass displacement.
    pub z_s: ChannelAnalysis,
    /// Unsprung-mass displacement, when the run has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z_u: Option<ChannelAnalysis>,
}

/// Most samples of a simulated record that its stored analysis reads.
pub const MAX_ANALYSED_SAMPLES: usize = 100_000;

/// Buffers of f64, each as long as the analysed record ([`AnalysedRecord::len`]), that
/// analysing a simulated record holds at most: the record read (t, z_s, z_u) and the
/// analysis's own work (the most measured is 28.75, a forced record at the cap of
/// [`MAX_ANALYSED_SAMPLES`]). A job's memory budget is charged this much for it.
pub const ANALYSIS_BUFFERS: usize = 32;

/// Fewest samples per period of the fastest motion that thinning keeps.
pub const MIN_SAMPLES_PER_PERIOD: f64 = 20.0;

/// Which samples of a long record the analysis reads: every `stride`-th of the first
/// `samples`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct AnalysedRecord {
    pub stride: usize,
    /// Samples from the start that are read (every `stride`-th of them).
    pub samples: usize,
    /// Samples in the record.
    pub of: usize,
}

impl AnalysedRecord {
    /// Samples read: every `stride`-th of the first `samples`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.samples.div_ceil(self.stride)
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// The samples of `channel` (a whole record's) that are read.
    #[must_use]
    pub fn pick(&self, channel: &[f64]) -> Vec<f64> {
        let read = &channel[..self.samples.min(channel.len())];
        read.iter().step_by(self.stride).copied().collect()
    }

    /// The instants [s] of the samples read, on the uniform grid of `sample_rate_hz`.
    #[must_use]
    pub fn times(&self, sample_rate_hz: f64) -> Vec<f64> {
        (0..self.samples)
            .step_by(self.stride)
            .map(|k| k as f64 / sample_rate_hz)
            .collect()
    }
}

/// Thins a record of `n` samples at `sample_rate_hz` by the largest stride that keeps
/// [`MIN_SAMPLES_PER_PERIOD`] per period of `fastest_hz` (the wheel hop or the excitation):
/// finer sampling adds cost but no information to the analysis. If more than
/// [`MAX_ANALYSED_SAMPLES`] remain, only the start of the record is read.
#[must_use]
pub fn analysed_record(n: usize, sample_rate_hz: f64, fastest_hz: f64) -> AnalysedRecord {
    let allowed = if fastest_hz > 0.0 {
        (sample_rate_hz / (MIN_SAMPLES_PER_PERIOD * fastest_hz))
            .floor()
            .max(1.0) as usize
    } else {
        1
    };
    let stride = allowed;
    AnalysedRecord {
        stride,
        samples: n.min(MAX_ANALYSED_SAMPLES * stride),
        of: n,
    }
}

/// Analyses one channel; a channel with gaps on its longest gap-free stretch.
fn analyse_channel(t: &[f64], z: &[f64], ctx: &AnalysisContext) -> ChannelAnalysis {
    let gaps = (t.len() == z.len()).then(|| find_gaps(t, z)).flatten();
    let range = gaps.as_ref().map_or(0..z.len(), |(_, r)| r.clone());
    let analysed = analyse_displacement(&t[range.clone()], &z[range], ctx).map(|mut a| {
        if let Some((g, _)) = gaps {
            a.warnings.push(Warning::new(
                "gaps",
                format!(
                    "{} samples are missing in {} gaps; the longest stretch without one, \
                     {:.3} s to {:.3} s ({} samples), was analysed",
                    g.missing_samples,
                    g.gaps,
                    g.stretch_start_s,
                    g.stretch_end_s,
                    g.stretch_samples
                ),
            ));
            a.gaps = Some(g);
        }
        a
    });
    match analysed {
        Ok(a) => ChannelAnalysis::Analysed(Box::new(a)),
        Err(e) => ChannelAnalysis::Failed {
            error: AnalysisFailure {
                code: e.code(),
                message: e.to_string(),
            },
        },
    }
}

/// Analyses `z_s` and, when given, `z_u` against the times `t` (s); displacements in m,
/// NaN in a gap (a channel with gaps is read on its longest gap-free stretch).
#[must_use]
pub fn analyse_run(
    t: &[f64],
    z_s: &[f64],
    z_u: Option<&[f64]>,
    ctx: &AnalysisContext,
) -> RunAnalysis {
    RunAnalysis {
        z_s: analyse_channel(t, z_s, ctx),
        z_u: z_u.map(|z| analyse_channel(t, z, ctx)),
    }
}

/// The test a road profile makes (it drives the wheel): what a reader that has only a
/// profile's summary, not its samples, takes a run on one for.
pub const PROFILE_TEST: TestKind = TestKind::Forced;

impl AnalysisContext {
    /// How a simulated run is analysed: free after `none`, `release`, `step` and `bump`
    /// (the response decays after the input stops changing); forced at the known
    /// frequency after `harmonic` (road amplitude `amplitude_m`) and `cam`
    /// (`rpm/60·lobes`, road amplitude `lift_m/2`); forced with the frequency found in
    /// the data after `chirp`, `road` and `profile`.
    #[must_use]
    pub fn for_excitation(excitation: &Excitation, params: &Params) -> Self {
        let (test, excitation_frequency_hz, road_amplitude_m) = match excitation {
            Excitation::None
            | Excitation::Release(_)
            | Excitation::Step(_)
            | Excitation::Bump(_) => (TestKind::Free, None, None),
            Excitation::Harmonic(h) => (
                TestKind::Forced,
                Some(h.frequency_hz),
                Some(h.amplitude_m.abs()).filter(|a| *a > 0.0),
            ),
            Excitation::Cam(c) => (
                TestKind::Forced,
                Some(c.rpm / 60.0 * f64::from(c.lobes)),
                Some(c.lift_m.abs() / 2.0).filter(|a| *a > 0.0),
            ),
            Excitation::Chirp(_) | Excitation::Road(_) => (TestKind::Forced, None, None),
            Excitation::Profile(_) => (PROFILE_TEST, None, None),
        };
        Self {
            test,
            excitation_frequency_hz,
            road_amplitude_m,
            params: Some(*params),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_records_are_thinned_but_keep_twenty_samples_per_fastest_period() {
        // 1000 / (20·20.7) = 2.4: every second sample of a 1 kHz record.
        let short = analysed_record(10_001, 1000.0, 20.7);
        assert_eq!((short.stride, short.samples), (2, 10_001));
        // 2 000 000 samples at 1 kHz: with stride 2, the first 200 000 samples are read.
        let long = analysed_record(2_000_000, 1000.0, 20.7);
        assert_eq!(
            (long.stride, long.samples, long.of),
            (2, 200_000, 2_000_000)
        );
        let fast = analysed_record(1_000_001, 100_000.0, 20.7);
        assert_eq!((fast.stride, fast.samples), (241, 1_000_001));
        let video = analysed_record(601, 60.0, 20.7);
        assert_eq!((video.stride, video.samples), (1, 601));
    }

    #[test]
    fn a_constant_channel_is_stored_as_an_error_not_a_failure() {
        let t: Vec<f64> = (0..100).map(|k| f64::from(k) / 60.0).collect();
        let z = vec![0.37; 100];
        let a = analyse_run(&t, &z, None, &AnalysisContext::free());
        let json = serde_json::to_value(&a).unwrap();
        assert_eq!(json["z_s"]["error"]["code"], "constant_signal");
        assert!(json.get("z_u").is_none());
    }

    #[test]
    fn a_channel_with_gaps_is_analysed_on_its_longest_stretch_without_one() {
        use std::f64::consts::TAU;
        let t: Vec<f64> = (0..300).map(|k| f64::from(k) / 60.0).collect();
        let decay = |t: f64| 0.2 + 0.02 * (-2.0 * t).exp() * (TAU * 1.7 * t).cos();
        let mut z: Vec<f64> = t.iter().map(|&t| decay(t)).collect();
        for k in (0..20).chain(100..104) {
            z[k] = f64::NAN;
        }
        let a = analyse_run(&t, &z, Some(&z), &AnalysisContext::free());
        let ChannelAnalysis::Analysed(a) = a.z_u.unwrap() else {
            panic!("z_u not analysed");
        };
        let alone = analyse_displacement(&t[104..], &z[104..], &AnalysisContext::free()).unwrap();
        assert_eq!(a.free, alone.free);
        assert_eq!(a.n_samples, 196);
        let gaps = a.gaps.unwrap();
        assert_eq!(
            (gaps.gaps, gaps.missing_samples, gaps.stretch_samples),
            (2, 24, 196)
        );
        assert_eq!((gaps.stretch_start_s, gaps.stretch_end_s), (t[104], t[299]));
        assert!(a.warnings.iter().any(|w| w.code == "gaps"));
        let json = serde_json::to_value(&*a).unwrap();
        assert_eq!(json["gaps"]["missing_samples"], 24);
    }

    #[test]
    fn a_cam_is_forced_at_rpm_over_60_times_lobes_with_half_the_lift() {
        let cam: Excitation = serde_json::from_value::<Excitation>(
            serde_json::json!({"kind": "cam", "rpm": 90, "lift_m": 0.02, "lobes": 2}),
        )
        .unwrap();
        let ctx = AnalysisContext::for_excitation(&cam, &Params::TABLE1);
        assert_eq!(ctx.test, TestKind::Forced);
        assert_eq!(ctx.excitation_frequency_hz, Some(3.0));
        assert_eq!(ctx.road_amplitude_m, Some(0.01));
    }
}
