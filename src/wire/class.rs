//! The class view's response bodies: the summary rows with their estimates, flags and the
//! thresholds that set them. Units as in [`crate::class`]: Hz, N/m, N·s/m, N, kg, m.

use crate::class::summary::{FAR_FROM_CLASS_SDS, FAR_FROM_MODEL_PCT, Flags, MIN_RUNS, SummaryRow};
use crate::class::{COURSE_COLUMNS, ClassRun, ClassSummary, Estimate, course_rows};
use crate::export::Cell;
use serde::Serialize;

/// Mean, sample SD and 95 % interval of a quantity over runs.
#[derive(Debug, Clone, Copy, Serialize, utoipa::ToSchema)]
pub struct EstimateView {
    pub n: usize,
    pub mean: f64,
    /// Absent for one value.
    pub sd: Option<f64>,
    /// `[lo, hi]` of the Student-t 95 % interval of the mean; absent for one value.
    pub ci95: Option<[f64; 2]>,
}

impl From<Estimate> for EstimateView {
    fn from(e: Estimate) -> Self {
        Self {
            n: e.n,
            mean: e.mean,
            sd: e.sd,
            ci95: e.ci95.map(|(lo, hi)| [lo, hi]),
        }
    }
}

/// Why a row deserves a look.
#[derive(Debug, Clone, Copy, Serialize, utoipa::ToSchema)]
pub struct FlagsView {
    /// Fewer runs than `thresholds.min_runs`.
    pub too_few_runs: bool,
    /// Mean frequency more than `thresholds.far_from_model_pct` percent off the model.
    pub far_from_model: bool,
    /// Mean frequency more than `thresholds.far_from_class_robust_sds` robust SDs from
    /// the median of comparable teams.
    pub far_from_class: bool,
}

impl From<Flags> for FlagsView {
    fn from(f: Flags) -> Self {
        Self {
            too_few_runs: f.too_few_runs,
            far_from_model: f.far_from_model,
            far_from_class: f.far_from_class,
        }
    }
}

/// One team under one condition.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct SummaryRowView {
    pub team: String,
    /// `free` or `forced`.
    pub test: &'static str,
    pub k_s_n_m: Option<f64>,
    pub load_kg: Option<f64>,
    pub rpm: Option<f64>,
    pub runs: usize,
    pub frequency_hz: Option<EstimateView>,
    pub damping_ratio: Option<EstimateView>,
    pub amplitude_m: Option<EstimateView>,
    pub model_frequency_hz: Option<f64>,
    pub model_damping_ratio: Option<f64>,
    pub frequency_difference_pct: Option<f64>,
    pub damping_difference_pct: Option<f64>,
    pub fitted_k_s_n_m: Option<EstimateView>,
    pub fitted_c_s_n_s_m: Option<EstimateView>,
    pub fitted_f_c_s_n: Option<EstimateView>,
    pub class_median_hz: Option<f64>,
    pub flags: FlagsView,
}

impl From<&SummaryRow> for SummaryRowView {
    fn from(r: &SummaryRow) -> Self {
        let view = |e: Option<Estimate>| e.map(EstimateView::from);
        Self {
            team: r.team.clone(),
            test: match r.condition.test {
                crate::analysis::TestKind::Free => "free",
                crate::analysis::TestKind::Forced => "forced",
            },
            k_s_n_m: r.condition.k_s_n_m,
            load_kg: r.condition.load_kg,
            rpm: r.condition.rpm,
            runs: r.runs,
            frequency_hz: view(r.frequency_hz),
            damping_ratio: view(r.damping_ratio),
            amplitude_m: view(r.amplitude_m),
            model_frequency_hz: r.model_frequency_hz,
            model_damping_ratio: r.model_damping_ratio,
            frequency_difference_pct: r.frequency_difference_pct,
            damping_difference_pct: r.damping_difference_pct,
            fitted_k_s_n_m: view(r.fitted_k_s_n_m),
            fitted_c_s_n_s_m: view(r.fitted_c_s_n_s_m),
            fitted_f_c_s_n: view(r.fitted_f_c_s_n),
            class_median_hz: r.class_median_hz,
            flags: r.flags.into(),
        }
    }
}

/// The thresholds behind the flags.
#[derive(Debug, Clone, Copy, Serialize, utoipa::ToSchema)]
pub struct ThresholdsView {
    pub min_runs: usize,
    pub far_from_model_pct: f64,
    pub far_from_class_robust_sds: f64,
}

/// The class summary: rows ordered by team, test, k_s, load and rpm.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ClassSummaryView {
    pub rows: Vec<SummaryRowView>,
    pub thresholds: ThresholdsView,
}

impl From<&ClassSummary> for ClassSummaryView {
    fn from(s: &ClassSummary) -> Self {
        Self {
            rows: s.rows.iter().map(SummaryRowView::from).collect(),
            thresholds: ThresholdsView {
                min_runs: MIN_RUNS,
                far_from_model_pct: FAR_FROM_MODEL_PCT,
                far_from_class_robust_sds: FAR_FROM_CLASS_SDS,
            },
        }
    }
}

/// The tidy course table as JSON records: one object per run with the keys of
/// [`COURSE_COLUMNS`], text as strings (not defused: JSON is not read by spreadsheets),
/// numbers as numbers, absent values as `null`.
#[must_use]
pub fn course_records(runs: &[ClassRun]) -> Vec<serde_json::Map<String, serde_json::Value>> {
    use serde_json::Value;
    course_rows(runs)
        .into_iter()
        .map(|row| {
            COURSE_COLUMNS
                .iter()
                .zip(row)
                .map(|(column, cell)| {
                    let value = match cell {
                        Cell::Text(text) => Value::String(text.into_owned()),
                        Cell::Number(n) => n
                            .and_then(serde_json::Number::from_f64)
                            .map_or(Value::Null, Value::Number),
                        Cell::Count(n) => n.map_or(Value::Null, Value::from),
                    };
                    ((*column).to_string(), value)
                })
                .collect()
        })
        .collect()
}
