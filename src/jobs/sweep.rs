//! Sweep jobs: the grid runs on all cores of a worker's blocking thread; the table is
//! stored as the job's result, and the traces of selected points as runs.

use super::runner::{Control, Failure, Output, ProducedRun};
use super::simulation::simulate_checked;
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
    sweep: SweepSpec,
}

/// Validates the stored request with the server's sample limit.
pub(super) fn load(request: SweepRequest, max_samples: usize) -> Result<SweepInput, Failure> {
    let sweep = request
        .clone()
        .validate(max_samples)
        .map_err(|e| Failure::Failed(format!("the sweep does not apply: {e}")))?;
    Ok(SweepInput { request, sweep })
}

/// The stored result: `{"points", "vary", "metrics", "factors", "traces", "table"}` where
/// `table` is columnar (`{"k_s": [...], "body_f_hz": [...]}`), one value per point.
fn result_json(
    points: usize,
    request: &SweepRequest,
    table: &SweepTable,
    traces: &[(usize, RunId)],
    factors: Option<&crate::model::similitude::Factors>,
) -> String {
    let columns: Vec<(&str, &[f64])> = table
        .columns
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let head = json!({
        "points": points,
        "vary": request.vary.keys().collect::<Vec<_>>(),
        "columns": table.columns.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        "factors": factors,
        "traces": traces.iter().map(|(p, r)| json!({"point": p, "run": r})).collect::<Vec<_>>(),
    })
    .to_string();
    // Splice the columnar table (written without an intermediate `Value`) into the object.
    format!(
        "{},\"table\":{}}}",
        &head[..head.len() - 1],
        columns_json(&columns)
    )
}

pub(super) fn compute(input: &SweepInput, control: &Control<'_>) -> Result<Output, Failure> {
    let (request, sweep) = (&input.request, &input.sweep);
    let threads = std::thread::available_parallelism().map_or(2, usize::from);
    let table = run_sweep(sweep, threads, control.meter, &|f| control.report(0.95 * f))?;
    let mut runs = Vec::new();
    let mut traces = Vec::new();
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
        let series = simulate_checked(&sim, control.meter, &mut |_| control.report(0.95))?;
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
            &table,
            &traces,
            sweep.factors.as_ref(),
        ),
        runs,
    })
}
