//! Aggregates of repeated runs: every analysed quantity as an [`Estimate`] (mean, SD, 95 %
//! interval), and the mean aligned trace with its ±SD band.
//!
//! **Quantities** are the natural frequency [Hz], damping ratio [-], amplitude [m], phase
//! [deg] and rest value [m] of `z_s`. A quantity is aggregated when at least half of the
//! runs have it ([`MIN_PRESENT_FRACTION`]); a run without it is left out of its estimate
//! (the estimate's `n` says how many have it, `missing` how many do not), never counted as
//! zero. One that fewer runs have is not reported: a mean of a minority is not the runs'.
//!
//! **The mean trace** of free-vibration tracks: each track is aligned on its release
//! instant and its rest position (the comparison's alignment, [`crate::compare`]),
//! resampled linearly onto the first track's sample interval over the span every track
//! covers, and shown as time since release [s] against displacement from rest [m]. At
//! each instant the mean and the sample SD across tracks (none for a single track). Tracks
//! without a release instant (forced tests, a release not found) are left out.

use super::stats::Estimate;
use super::summary::{ClassRun, Measured};
use crate::compare::{AlignMode, CompareError, Trace, compare};
use serde::Serialize;

/// Smallest fraction of the runs that must have a quantity for it to be aggregated.
pub const MIN_PRESENT_FRACTION: f64 = 0.5;

/// How a quantity is read from a run's analysis.
pub type Reader = fn(&Measured) -> Option<f64>;

/// The quantities aggregated, with their units, in the order they are reported.
pub const QUANTITIES: [(&str, &str, Reader); 5] = [
    ("frequency_hz", "Hz", |m| m.frequency_hz),
    ("damping_ratio", "1", |m| m.damping_ratio),
    ("amplitude_m", "m", |m| m.amplitude_m),
    ("phase_deg", "deg", |m| m.phase_deg),
    ("rest_value_m", "m", |m| m.rest_value_m),
];

/// One quantity over the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantityAggregate {
    pub name: &'static str,
    pub unit: &'static str,
    pub estimate: Estimate,
    /// Runs without the quantity.
    pub missing: usize,
}

/// The analysed quantities of repeated runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunsAggregate {
    pub runs: usize,
    pub quantities: Vec<QuantityAggregate>,
}

/// The quantities of `runs` present in at least half of them.
#[must_use]
pub fn aggregate_quantities(runs: &[&ClassRun]) -> RunsAggregate {
    let quantities = QUANTITIES
        .iter()
        .filter_map(|(name, unit, get)| {
            let estimate = Estimate::of_present(runs.iter().map(|r| get(&r.measured)))?;
            let enough = estimate.n as f64 >= MIN_PRESENT_FRACTION * runs.len() as f64;
            enough.then(|| QuantityAggregate {
                name,
                unit,
                estimate,
                missing: runs.len() - estimate.n,
            })
        })
        .collect();
    RunsAggregate {
        runs: runs.len(),
        quantities,
    }
}

/// The mean of aligned tracks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeanTrace {
    /// Tracks averaged.
    pub tracks: usize,
    /// Time since release [s].
    pub t_s: Vec<f64>,
    /// Mean displacement from rest [m].
    pub mean_m: Vec<f64>,
    /// Sample SD across tracks [m]; `None` for one track.
    pub sd_m: Option<Vec<f64>>,
}

/// The mean aligned trace of the free-vibration `traces` (see the module documentation);
/// `None` when none has a release instant.
///
/// # Errors
/// When a track is too short or the tracks share no time span once aligned.
pub fn mean_trace(traces: &[Trace]) -> Result<Option<MeanTrace>, CompareError> {
    let released: Vec<Trace> = traces
        .iter()
        .filter(|t| t.release_s.is_some())
        .cloned()
        .collect();
    let Some(reference) = released.first() else {
        return Ok(None);
    };
    let (release, rest) = (reference.release_s.unwrap_or(0.0), reference.rest);
    let c = compare(&released, 0, AlignMode::Auto)?;
    let n = released.len();
    let t_s = c.grid.times().iter().map(|t| t - release).collect();
    let mut mean_m = vec![0.0; c.grid.n];
    for values in &c.values {
        for (m, v) in mean_m.iter_mut().zip(values) {
            *m += (v - rest) / n as f64;
        }
    }
    let sd_m = (n >= 2).then(|| {
        (0..c.grid.n)
            .map(|k| {
                let ss: f64 = c
                    .values
                    .iter()
                    .map(|v| (v[k] - rest - mean_m[k]).powi(2))
                    .sum();
                (ss / (n - 1) as f64).sqrt()
            })
            .collect()
    });
    Ok(Some(MeanTrace {
        tracks: n,
        t_s,
        mean_m,
        sd_m,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::class::summary::tests::free_run;

    fn ramp(id: &str, t: Vec<f64>, release: f64, rest: f64, slope: f64) -> Trace {
        let y = t.iter().map(|t| rest + slope * (t - release)).collect();
        Trace {
            id: id.into(),
            t,
            y,
            rest,
            release_s: Some(release),
        }
    }

    #[test]
    fn the_mean_trace_of_two_ramps_by_hand() {
        // A: t = 0…4 every 0.5 s, released at 1 s, 0.1 m/s about 0.37 m.
        // B: t = 0.25…5.25 every 0.25 s, released at 2 s, 0.3 m/s about 0.2 m.
        // Since release (τ), A spans −1…3 s and B −1.75…3.25 s: the grid is τ = −1…3 at
        // A's 0.5 s. Linear interpolation is exact on ramps, so the mean is
        // (0.1τ + 0.3τ)/2 = 0.2τ and the SD |0.1τ − 0.3τ|/√2.
        let a = ramp(
            "a",
            (0..=8).map(|k| 0.5 * f64::from(k)).collect(),
            1.0,
            0.37,
            0.1,
        );
        let b = ramp(
            "b",
            (0..=20).map(|k| 0.25 + 0.25 * f64::from(k)).collect(),
            2.0,
            0.2,
            0.3,
        );
        let mut forced = ramp("c", vec![0.0, 1.0, 2.0], 0.0, 0.0, 1.0);
        forced.release_s = None;
        let m = mean_trace(&[a, b, forced]).unwrap().unwrap();
        assert_eq!((m.tracks, m.t_s.len()), (2, 9));
        let sd = m.sd_m.unwrap();
        for (k, ((t, mean), sd)) in m.t_s.iter().zip(&m.mean_m).zip(&sd).enumerate() {
            let tau = -1.0 + 0.5 * k as f64;
            assert!((t - tau).abs() < 1e-12);
            assert!((mean - 0.2 * tau).abs() < 1e-12, "{k}");
            assert!((sd - (0.2 * tau).abs() / 2f64.sqrt()).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn one_track_has_no_band_and_no_release_no_trace() {
        let a = ramp("a", vec![0.0, 1.0, 2.0], 0.5, 0.0, 1.0);
        assert_eq!(
            mean_trace(std::slice::from_ref(&a)).unwrap().unwrap().sd_m,
            None
        );
        let mut b = a;
        b.release_s = None;
        assert_eq!(mean_trace(&[b]).unwrap(), None);
    }

    #[test]
    fn quantities_in_fewer_than_half_of_the_runs_are_left_out() {
        let mut runs: Vec<ClassRun> = (0..4)
            .map(|k| free_run("A", k, 200.0, 1.7 + 0.01 * k as f64, 0.2))
            .collect();
        runs[0].measured.amplitude_m = Some(0.1);
        runs[1].measured.amplitude_m = Some(0.12);
        runs[2].measured.phase_deg = Some(10.0);
        runs[3].measured.damping_ratio = None;
        let refs: Vec<&ClassRun> = runs.iter().collect();
        let a = aggregate_quantities(&refs);
        let names: Vec<&str> = a.quantities.iter().map(|q| q.name).collect();
        assert_eq!(names, ["frequency_hz", "damping_ratio", "amplitude_m"]);
        let zeta = &a.quantities[1];
        assert_eq!((zeta.estimate.n, zeta.missing), (3, 1));
        let amplitude = &a.quantities[2];
        assert!((amplitude.estimate.mean - 0.11).abs() < 1e-12);
        assert_eq!(amplitude.missing, 2);
    }
}
