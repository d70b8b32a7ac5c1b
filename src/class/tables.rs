//! The class view as CSV, written by [`crate::export::CsvWriter`] in either of its
//! formats: numbers in their shortest exact form (empty when absent), text cells (team,
//! author, run names) defused for spreadsheets.
//!
//! - [`course_csv`]: the tidy course table, one row per run: id, name, team, author, kind,
//!   the condition (test, k_s [N/m], load [kg], rpm), the other parameters (m_s, m_u [kg],
//!   c_s [N·s/m], k_t [N/m]), the analysed quantities, the model's and the fit's values.
//!   Rows in the summary's order (team, test, k_s, load, rpm), then by run id.
//!   [`course_rows`] gives the same table as cells, for other encodings.
//! - [`summary_csv`]: one row per summary row, each estimate as `_mean`, `_sd`, `_ci_lo`,
//!   `_ci_hi` and `_n`, and the flags as `true`/`false`.

use super::Estimate;
use super::summary::{ClassRun, ClassSummary, Fitted, ModelValues};
use crate::analysis::TestKind;
use crate::export::{Cell, CsvFormat, records_csv};

/// The columns of [`course_csv`].
pub const COURSE_COLUMNS: [&str; 23] = [
    "id",
    "name",
    "team",
    "author",
    "kind",
    "test",
    "k_s_n_m",
    "load_kg",
    "rpm",
    "m_s_kg",
    "m_u_kg",
    "c_s_n_s_m",
    "k_t_n_m",
    "frequency_hz",
    "damping_ratio",
    "amplitude_m",
    "phase_deg",
    "rest_value_m",
    "model_frequency_hz",
    "model_damping_ratio",
    "fitted_k_s_n_m",
    "fitted_c_s_n_s_m",
    "fitted_f_c_s_n",
];

fn text(s: &str) -> Cell<'_> {
    Cell::Text(s.into())
}

fn test_name(test: TestKind) -> &'static str {
    match test {
        TestKind::Free => "free",
        TestKind::Forced => "forced",
    }
}

/// The tidy course table of `runs`: one row of [`COURSE_COLUMNS`] cells per run, in the
/// summary's order.
#[must_use]
pub fn course_rows(runs: &[ClassRun]) -> Vec<Vec<Cell<'_>>> {
    let mut ordered: Vec<&ClassRun> = runs.iter().collect();
    ordered.sort_by(|a, b| {
        super::summary::cmp_key((&a.team, &a.condition), (&b.team, &b.condition))
            .then(a.id.cmp(&b.id))
    });
    let rows = ordered.into_iter().map(|r| {
        let p = r.params;
        let m = r.measured;
        let model = |f: fn(&ModelValues) -> f64| r.model.as_ref().map(f);
        let fitted = |f: fn(&Fitted) -> Option<f64>| r.fitted.as_ref().and_then(f);
        vec![
            text(&r.id),
            text(&r.name),
            text(&r.team),
            text(r.author.as_deref().unwrap_or("")),
            text(r.origin.name()),
            text(test_name(r.condition.test)),
            Cell::Number(r.condition.k_s_n_m),
            Cell::Number(r.condition.load_kg),
            Cell::Number(r.condition.rpm),
            Cell::Number(p.map(|p| p.m_s)),
            Cell::Number(p.map(|p| p.m_u)),
            Cell::Number(p.map(|p| p.c_s)),
            Cell::Number(p.map(|p| p.k_t)),
            Cell::Number(m.frequency_hz),
            Cell::Number(m.damping_ratio),
            Cell::Number(m.amplitude_m),
            Cell::Number(m.phase_deg),
            Cell::Number(m.rest_value_m),
            Cell::Number(model(|v| v.frequency_hz)),
            Cell::Number(model(|v| v.damping_ratio)),
            Cell::Number(fitted(|f| f.k_s_n_m)),
            Cell::Number(fitted(|f| f.c_s_n_s_m)),
            Cell::Number(fitted(|f| f.f_c_s_n)),
        ]
    });
    rows.collect()
}

/// [`course_rows`] as CSV in `format`.
#[must_use]
pub fn course_csv(runs: &[ClassRun], format: CsvFormat) -> String {
    records_csv(&COURSE_COLUMNS, course_rows(runs), format)
}

/// The estimates of [`summary_csv`], each written as five columns.
const ESTIMATES: [&str; 6] = [
    "frequency_hz",
    "damping_ratio",
    "amplitude_m",
    "fitted_k_s_n_m",
    "fitted_c_s_n_s_m",
    "fitted_f_c_s_n",
];

/// The header of [`summary_csv`].
#[must_use]
pub fn summary_columns() -> Vec<String> {
    let mut columns: Vec<String> = ["team", "test", "k_s_n_m", "load_kg", "rpm", "runs"]
        .map(String::from)
        .to_vec();
    for name in ESTIMATES {
        for part in ["mean", "sd", "ci_lo", "ci_hi", "n"] {
            columns.push(format!("{name}_{part}"));
        }
    }
    columns.extend(
        [
            "model_frequency_hz",
            "model_damping_ratio",
            "frequency_difference_pct",
            "damping_difference_pct",
            "class_median_hz",
            "too_few_runs",
            "far_from_model",
            "far_from_class",
        ]
        .map(String::from),
    );
    columns
}

fn estimate_cells(e: Option<&Estimate>) -> [Cell<'static>; 5] {
    [
        Cell::Number(e.map(|e| e.mean)),
        Cell::Number(e.and_then(|e| e.sd)),
        Cell::Number(e.and_then(|e| e.ci95).map(|c| c.0)),
        Cell::Number(e.and_then(|e| e.ci95).map(|c| c.1)),
        Cell::Count(e.map(|e| e.n)),
    ]
}

fn flag(b: bool) -> Cell<'static> {
    Cell::Text(if b { "true" } else { "false" }.into())
}

/// The summary table in `format`.
#[must_use]
pub fn summary_csv(summary: &ClassSummary, format: CsvFormat) -> String {
    let columns = summary_columns();
    let header: Vec<&str> = columns.iter().map(String::as_str).collect();
    let rows = summary.rows.iter().map(|r| {
        let mut cells = vec![
            text(&r.team),
            text(test_name(r.condition.test)),
            Cell::Number(r.condition.k_s_n_m),
            Cell::Number(r.condition.load_kg),
            Cell::Number(r.condition.rpm),
            Cell::Count(Some(r.runs)),
        ];
        for e in [
            r.frequency_hz.as_ref(),
            r.damping_ratio.as_ref(),
            r.amplitude_m.as_ref(),
            r.fitted_k_s_n_m.as_ref(),
            r.fitted_c_s_n_s_m.as_ref(),
            r.fitted_f_c_s_n.as_ref(),
        ] {
            cells.extend(estimate_cells(e));
        }
        cells.extend([
            Cell::Number(r.model_frequency_hz),
            Cell::Number(r.model_damping_ratio),
            Cell::Number(r.frequency_difference_pct),
            Cell::Number(r.damping_difference_pct),
            Cell::Number(r.class_median_hz),
            flag(r.flags.too_few_runs),
            flag(r.flags.far_from_model),
            flag(r.flags.far_from_class),
        ]);
        cells
    });
    records_csv(&header, rows, format)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::class::summarise;
    use crate::class::summary::tests::free_run;

    const NASTY: &str = "=HYPERLINK(\"http://x\",\"click\")";

    #[test]
    fn a_team_named_like_a_formula_is_defused_in_both_tables() {
        let mut runs: Vec<ClassRun> = (0..3)
            .map(|k| free_run(NASTY, k, 200.0, 1.75, 0.2))
            .collect();
        runs[0].author = Some("@ana".into());
        let defused = "\"'=HYPERLINK(\"\"http://x\"\",\"\"click\"\")\"";
        let course = course_csv(&runs, CsvFormat::DecimalPoint);
        let mut lines = course.lines();
        assert_eq!(lines.next(), Some(COURSE_COLUMNS.join(",").as_str()));
        let first = lines.next().unwrap();
        assert!(first.contains(&format!(",{defused},'@ana,experiment,free,200.0,")));
        assert_eq!(course.lines().count(), 4);
        let summary = summary_csv(&summarise(&runs), CsvFormat::DecimalPoint);
        let row = summary.lines().nth(1).unwrap();
        assert!(
            row.starts_with(&format!("{defused},free,200.0,,,3,1.75,")),
            "{row}"
        );
        assert!(row.ends_with(",false,false,false"), "{row}");
        assert!(!summary.contains("\n=") && !course.contains("\n="));
    }

    #[test]
    fn the_summary_table_has_a_column_per_header() {
        let runs: Vec<ClassRun> = (0..2).map(|k| free_run("A", k, 400.0, 1.7, 0.1)).collect();
        let text = summary_csv(&summarise(&runs), CsvFormat::DecimalPoint);
        let widths: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
        assert_eq!(widths, [summary_columns().len(); 2]);
        assert!(text.lines().nth(1).unwrap().ends_with(",true,true,false"));
        let text = summary_csv(&summarise(&runs), CsvFormat::DecimalComma);
        let widths: Vec<usize> = text.lines().map(|l| l.split(';').count()).collect();
        assert_eq!(widths, [summary_columns().len(); 2]);
        assert!(text.lines().nth(1).unwrap().contains(";400,0;"), "{text}");
    }
}
