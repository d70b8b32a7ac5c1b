//! Sweep jobs: the grid runs on all cores from a worker's computing thread; the table is
//! stored as the job's result, and the traces of selected points as runs. A large sweep
//! runs as chunks instead ([`super::chunks`]), whose assembly ends here too.

use super::failure::{Failure, Study};
use super::runner::{Control, Output, ProducedRun};
use super::simulation::simulate_held;
use crate::export::columns_json;
use crate::model::modal::modal_table;
use crate::model::sweep::{SweepSpec, SweepTable, run_sweep};
use crate::store::RunId;
use crate::wire::sweep::SweepRequest;
use serde_json::json;

/// A sweep ready to compute: the request (whose `vary` names the result's columns) and
/// its validated grid.
pub(super) struct SweepInput {
    request: SweepRequest,
    pub(super) sweep: SweepSpec,
}

/// Validates the stored request with the server's sample limit.
pub(super) fn load(request: SweepRequest, max_samples: usize) -> Result<SweepInput, Failure> {
    let sweep = request
        .clone()
        .validate(max_samples)
        .map_err(|e| Failure::Inapplicable(Study::Sweep, e))?;
    Ok(SweepInput { request, sweep })
}

/// A sweep's table as it is stored: its column names in order and its columnar JSON
/// (`{"k_s": [...], "body_f_hz": [...]}`, one value per point).
pub(super) struct TableText {
    pub names: Vec<String>,
    pub json: String,
}

impl TableText {
    pub(super) fn of(table: &SweepTable) -> Self {
        let columns: Vec<(&str, &[f64])> = table
            .columns
            .iter()
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect();
        Self {
            names: table.columns.iter().map(|(n, _)| n.clone()).collect(),
            json: columns_json(&columns),
        }
    }
}

/// The stored result: `{"points", "vary", "columns", "factors", "traces", "table"}` where
/// `table` is columnar, one value per point.
fn result_json(
    points: usize,
    request: &SweepRequest,
    table: &TableText,
    traces: &[(usize, RunId)],
    factors: Option<&crate::model::similitude::Factors>,
) -> String {
    let head = json!({
        "points": points,
        "vary": request.vary.keys().collect::<Vec<_>>(),
        "columns": table.names,
        "factors": factors,
        "traces": traces.iter().map(|(p, r)| json!({"point": p, "run": r})).collect::<Vec<_>>(),
    })
    .to_string();
    // Splice the columnar table (written without an intermediate `Value`) into the object.
    format!("{},\"table\":{}}}", &head[..head.len() - 1], table.json)
}

/// The grid of a part of a sweep (or of all of it) on every core of this worker.
pub(super) fn threads() -> usize {
    std::thread::available_parallelism().map_or(2, usize::from)
}

pub(super) fn compute(input: &SweepInput, control: &Control<'_>) -> Result<Output, Failure> {
    let table = run_sweep(&input.sweep, threads(), control.meter, &|f| {
        control.report(0.95 * f)
    })?;
    finish(input, &TableText::of(&table), control, 0.95)
}

/// The result of a sweep whose table is computed: the traces of its selected points are
/// simulated (reporting `progress` meanwhile) and kept as runs.
pub(super) fn finish(
    input: &SweepInput,
    table: &TableText,
    control: &Control<'_>,
    progress: f64,
) -> Result<Output, Failure> {
    let (request, sweep) = (&input.request, &input.sweep);
    let mut runs = Vec::new();
    let mut traces = Vec::new();
    // The traces simulated so far stay charged while the next is simulated.
    let mut kept = Vec::new();
    for &point in &sweep.traces {
        let mut sim = sweep.point_simulation(point);
        sim.meta.name = format!("{} · sweep point {point}", sim.meta.name)
            .chars()
            .take(200)
            .collect();
        sim.meta
            .tags
            .insert("sweep_point".into(), point.to_string());
        // A trace of millions of samples stops when told, like the grid.
        let (series, held) = simulate_held(&sim, control.meter, &mut |_| control.report(progress))?;
        kept.push(held);
        let run_id = RunId::new();
        traces.push((point, run_id.clone()));
        runs.push(ProducedRun {
            run_id,
            analysis: json!({ "modal": modal_table(&sim.spec.params) }),
            simulation: sim,
            series,
        });
    }
    Ok(Output::Study {
        result_json: result_json(
            sweep.points,
            request,
            table,
            &traces,
            sweep.factors.as_ref(),
        ),
        runs,
    })
}
