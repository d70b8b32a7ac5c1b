//! The class summary: one row per team and condition (test, spring, load, cam speed) with
//! the measured natural frequency [Hz] and damping ratio as [`Estimate`]s over the team's
//! runs, the model's values for the runs' own parameters, their difference in percent, the
//! fitted k_s [N/m], c_s [N·s/m] and friction f_c_s [N] where fits exist, and flags.
//!
//! Only measured runs (experiments) make rows; simulations are in the course table but
//! measure nothing. A forced test has no natural frequency of its own (its analysed
//! frequency is the cam's), so its rows carry the response amplitude [m] instead.
//!
//! **The model** of a run is the body mode of [`modal_table`] for the run's parameters
//! with the load [kg] added to the sprung mass (the parameters describe the unloaded
//! bench): its `f_natural_hz` = |λ|/2π, the frequency a free-decay analysis measures
//! (ω_n = √(σ² + ω_d²)), and its damping ratio. For Table 1 that is 1.7652 Hz
//! (k_s = 200 N/m) and 2.4715 Hz (k_s = 400 N/m), the paper's 1.76 / 2.47 Hz.
//!
//! **Flags** (thresholds are the constants below):
//! - `too_few_runs`: fewer than [`MIN_RUNS`] runs. With two runs the 95 % interval is
//!   ±12.7 standard errors (t with one degree of freedom); three is the fewest that gives
//!   an interval narrow enough to read (±4.3).
//! - `far_from_model`: the mean measured frequency differs from the model's by more than
//!   [`FAR_FROM_MODEL_PCT`] percent. This is the paper's finding: a bench whose two
//!   springs both measure about 1.7 Hz, where the model says 1.76 and 2.47 Hz, is −3 % off
//!   on the soft spring and −31 % on the stiff one.
//! - `far_from_class`: the team's mean frequency lies more than [`FAR_FROM_CLASS_SDS`]
//!   robust SDs (1.4826·MAD) from the median of the team means of **comparable** rows:
//!   the same test, a load within [`COMPARABLE_LOAD_KG`] (no load stated counts as 0 kg),
//!   and a spring within [`COMPARABLE_K_S`] relative of the row's own (nominally equal
//!   springs measured by different teams; a row without a stated k_s compares with rows
//!   without one). It needs at least [`MIN_TEAMS_TO_COMPARE`] comparable rows (the row's
//!   own included); the robust SD is at least [`ROBUST_SD_FLOOR`] of the median, so that
//!   teams measuring the same value to the last digit do not make a rounding stand out.

use super::stats::{Estimate, median, robust_sd};
use crate::analysis::TestKind;
use crate::model::modal::modal_table;
use crate::model::params::Params;
use serde::Serialize;
use std::cmp::Ordering;

/// Fewest runs of a row before `too_few_runs` is cleared.
pub const MIN_RUNS: usize = 3;
/// Difference from the model [%] beyond which `far_from_model` is set.
pub const FAR_FROM_MODEL_PCT: f64 = 10.0;
/// Robust SDs from the class median beyond which `far_from_class` is set.
pub const FAR_FROM_CLASS_SDS: f64 = 3.0;
/// Springs within this fraction of each other are comparable.
pub const COMPARABLE_K_S: f64 = 0.10;
/// Loads within this many kg of each other are comparable.
pub const COMPARABLE_LOAD_KG: f64 = 0.05;
/// Fewest comparable rows (teams) for `far_from_class`.
pub const MIN_TEAMS_TO_COMPARE: usize = 3;
/// Smallest robust SD, as a fraction of the class median.
pub const ROBUST_SD_FLOOR: f64 = 0.01;

/// Where a run's samples come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// A Tracker upload: measured.
    Experiment,
    /// A simulation of the model.
    Simulation,
}

impl Origin {
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Experiment => "experiment",
            Self::Simulation => "simulation",
        }
    }
}

/// The conditions of a run: which test, which spring, which load, which cam speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Condition {
    pub test: TestKind,
    /// The team's suspension stiffness [N/m], when stated.
    pub k_s_n_m: Option<f64>,
    /// Load on the sprung mass [kg], when stated.
    pub load_kg: Option<f64>,
    /// Cam speed of a forced test [rev/min].
    pub rpm: Option<f64>,
}

/// What the analysis of a run's `z_s` found.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Measured {
    /// Free tests: the natural frequency [Hz].
    pub frequency_hz: Option<f64>,
    /// Free tests: the damping ratio [-].
    pub damping_ratio: Option<f64>,
    /// Free: the damped-sine amplitude; forced: the response amplitude [m].
    pub amplitude_m: Option<f64>,
    /// Forced tests: the response phase [deg].
    pub phase_deg: Option<f64>,
    /// Where the record settled [m].
    pub rest_value_m: Option<f64>,
}

/// The model's body mode for a run's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelValues {
    /// |λ|/2π of the body mode [Hz].
    pub frequency_hz: f64,
    /// Damping ratio of the body mode [-].
    pub damping_ratio: f64,
}

impl ModelValues {
    /// The body mode of `params` with `load_kg` added to the sprung mass.
    #[must_use]
    pub fn of(params: &Params, load_kg: Option<f64>) -> Self {
        let loaded = Params {
            m_s: params.m_s + load_kg.unwrap_or(0.0),
            ..*params
        };
        let body = modal_table(&loaded).body;
        Self {
            frequency_hz: body.f_natural_hz,
            damping_ratio: body.damping_ratio,
        }
    }
}

/// What a fit of the run's track found (only the parameters it left free).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Fitted {
    pub k_s_n_m: Option<f64>,
    pub c_s_n_s_m: Option<f64>,
    pub f_c_s_n: Option<f64>,
}

/// One run as the class view reads it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassRun {
    pub id: String,
    pub name: String,
    /// The team's label (user text).
    pub team: String,
    /// Who stored it (user text), when known.
    pub author: Option<String>,
    pub origin: Origin,
    pub condition: Condition,
    /// The parameters the run states (a simulation's, or the bench's for an upload).
    pub params: Option<Params>,
    pub measured: Measured,
    /// The model's values for the run's parameters, when it states them.
    pub model: Option<ModelValues>,
    /// The fit of the run's track, when one exists.
    pub fitted: Option<Fitted>,
}

/// Why a row deserves a look.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Flags {
    pub too_few_runs: bool,
    pub far_from_model: bool,
    pub far_from_class: bool,
}

/// One team under one condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    pub team: String,
    pub condition: Condition,
    /// Runs of the team under the condition.
    pub runs: usize,
    /// Measured natural frequency [Hz] (free tests).
    pub frequency_hz: Option<Estimate>,
    /// Measured damping ratio (free tests).
    pub damping_ratio: Option<Estimate>,
    /// Measured amplitude [m].
    pub amplitude_m: Option<Estimate>,
    /// Mean of the runs' model frequencies [Hz].
    pub model_frequency_hz: Option<f64>,
    /// Mean of the runs' model damping ratios.
    pub model_damping_ratio: Option<f64>,
    /// 100·(measured − model)/model of the mean frequency [%].
    pub frequency_difference_pct: Option<f64>,
    /// 100·(measured − model)/model of the mean damping ratio [%].
    pub damping_difference_pct: Option<f64>,
    pub fitted_k_s_n_m: Option<Estimate>,
    pub fitted_c_s_n_s_m: Option<Estimate>,
    pub fitted_f_c_s_n: Option<Estimate>,
    /// Median of the comparable rows' mean frequencies [Hz], with enough of them.
    pub class_median_hz: Option<f64>,
    pub flags: Flags,
}

/// Every row, ordered by team, test (free first), k_s, load and rpm (absent first).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassSummary {
    pub rows: Vec<SummaryRow>,
}

fn test_rank(test: TestKind) -> u8 {
    match test {
        TestKind::Free => 0,
        TestKind::Forced => 1,
    }
}

fn cmp_option(a: Option<f64>, b: Option<f64>) -> Ordering {
    match (a, b) {
        (None, None) => Ordering::Equal,
        (None, Some(_)) => Ordering::Less,
        (Some(_), None) => Ordering::Greater,
        (Some(x), Some(y)) => x.total_cmp(&y),
    }
}

/// The order of rows: team, test, k_s, load, rpm.
pub(crate) fn cmp_key(a: (&str, &Condition), b: (&str, &Condition)) -> Ordering {
    a.0.cmp(b.0)
        .then(test_rank(a.1.test).cmp(&test_rank(b.1.test)))
        .then(cmp_option(a.1.k_s_n_m, b.1.k_s_n_m))
        .then(cmp_option(a.1.load_kg, b.1.load_kg))
        .then(cmp_option(a.1.rpm, b.1.rpm))
}

fn mean_of(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    Estimate::of_present(values).map(|e| e.mean)
}

fn percent(measured: Option<f64>, model: Option<f64>) -> Option<f64> {
    let (m, r) = (measured?, model?);
    (r != 0.0).then(|| 100.0 * (m - r) / r)
}

fn row_of(runs: &[&ClassRun]) -> SummaryRow {
    let first = runs[0];
    let measured =
        |f: fn(&Measured) -> Option<f64>| Estimate::of_present(runs.iter().map(|r| f(&r.measured)));
    let fitted = |f: fn(&Fitted) -> Option<f64>| {
        Estimate::of_present(runs.iter().map(|r| r.fitted.as_ref().and_then(f)))
    };
    let frequency_hz = measured(|m| m.frequency_hz);
    let damping_ratio = measured(|m| m.damping_ratio);
    let model_frequency_hz = mean_of(runs.iter().map(|r| r.model.map(|m| m.frequency_hz)));
    let model_damping_ratio = mean_of(runs.iter().map(|r| r.model.map(|m| m.damping_ratio)));
    let frequency_difference_pct = percent(frequency_hz.map(|e| e.mean), model_frequency_hz);
    SummaryRow {
        team: first.team.clone(),
        condition: first.condition,
        runs: runs.len(),
        frequency_hz,
        damping_ratio,
        amplitude_m: measured(|m| m.amplitude_m),
        model_frequency_hz,
        model_damping_ratio,
        frequency_difference_pct,
        damping_difference_pct: percent(damping_ratio.map(|e| e.mean), model_damping_ratio),
        fitted_k_s_n_m: fitted(|f| f.k_s_n_m),
        fitted_c_s_n_s_m: fitted(|f| f.c_s_n_s_m),
        fitted_f_c_s_n: fitted(|f| f.f_c_s_n),
        class_median_hz: None,
        flags: Flags {
            too_few_runs: runs.len() < MIN_RUNS,
            far_from_model: frequency_difference_pct.is_some_and(|d| d.abs() > FAR_FROM_MODEL_PCT),
            far_from_class: false,
        },
    }
}

/// Whether row `b` is comparable with row `a` (see the module documentation).
#[must_use]
pub fn comparable(a: &Condition, b: &Condition) -> bool {
    let springs = match (a.k_s_n_m, b.k_s_n_m) {
        (None, None) => true,
        (Some(x), Some(y)) => (x - y).abs() <= COMPARABLE_K_S * x.abs(),
        _ => false,
    };
    let load = (a.load_kg.unwrap_or(0.0) - b.load_kg.unwrap_or(0.0)).abs() <= COMPARABLE_LOAD_KG;
    a.test == b.test && springs && load
}

fn mark_far_from_class(rows: &mut [SummaryRow]) {
    let means: Vec<Option<f64>> = rows
        .iter()
        .map(|r| r.frequency_hz.map(|e| e.mean))
        .collect();
    for i in 0..rows.len() {
        let Some(own) = means[i] else { continue };
        let peers: Vec<f64> = rows
            .iter()
            .zip(&means)
            .filter(|(r, _)| comparable(&rows[i].condition, &r.condition))
            .filter_map(|(_, m)| *m)
            .collect();
        if peers.len() < MIN_TEAMS_TO_COMPARE {
            continue;
        }
        let (Some(centre), Some(spread)) = (median(&peers), robust_sd(&peers)) else {
            continue;
        };
        let spread = spread.max(ROBUST_SD_FLOOR * centre.abs());
        rows[i].class_median_hz = Some(centre);
        rows[i].flags.far_from_class = (own - centre).abs() > FAR_FROM_CLASS_SDS * spread;
    }
}

/// The summary of the measured runs among `runs` (see the module documentation).
#[must_use]
pub fn summarise(runs: &[ClassRun]) -> ClassSummary {
    let mut measured: Vec<&ClassRun> = runs
        .iter()
        .filter(|r| r.origin == Origin::Experiment)
        .collect();
    measured.sort_by(|a, b| {
        cmp_key((&a.team, &a.condition), (&b.team, &b.condition)).then(a.id.cmp(&b.id))
    });
    let mut rows = Vec::new();
    let mut start = 0;
    for end in 1..=measured.len() {
        let same = end < measured.len() && {
            let (a, b) = (measured[start], measured[end]);
            cmp_key((&a.team, &a.condition), (&b.team, &b.condition)) == Ordering::Equal
        };
        if !same {
            rows.push(row_of(&measured[start..end]));
            start = end;
        }
    }
    mark_far_from_class(&mut rows);
    ClassSummary { rows }
}

#[cfg(test)]
pub(crate) mod tests;
