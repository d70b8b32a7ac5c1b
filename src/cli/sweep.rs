//! `quartercar sweep SPEC.json`: a parameter sweep (the body of `POST /api/v1/sweeps`)
//! run in-process on every core; the table written one row per grid point.

use super::output::{OutputFormat, columns, progress_bar, read_json, write_output};
use crate::export::Column;
use crate::model::budget::{Budget, Halted, Meter};
use crate::model::spec::DEFAULT_MAX_SAMPLES;
use crate::model::sweep::run_sweep;
use crate::wire::sweep::SweepRequest;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

pub(super) fn run(
    spec: &Path,
    format: OutputFormat,
    out: Option<&PathBuf>,
    threads: Option<usize>,
) -> anyhow::Result<()> {
    let request: SweepRequest = read_json(spec)?;
    let sweep = request
        .validate(DEFAULT_MAX_SAMPLES)
        .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    if !sweep.traces.is_empty() {
        eprintln!("quartercar: store_traces needs the server; ignored here");
    }
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let bar = progress_bar(1000, &format!("sweep of {} points", sweep.points));
    let meter = Meter::new(Budget::default());
    let table = run_sweep(&sweep, threads, &meter, &|f| {
        bar.set_position((f * 1000.0) as u64);
        ControlFlow::Continue(())
    })
    .map_err(|e| match e {
        Halted::Cancelled => anyhow::anyhow!("the sweep was stopped"),
        Halted::OverBudget(e) => anyhow::anyhow!("{e}"),
    })?;
    bar.finish();
    let table: Vec<Column<'_>> = table
        .columns
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    write_output(out, &columns(format, &table))
}
