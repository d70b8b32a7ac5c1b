//! `quartercar simulate SPEC.json`: one simulation (the body of `POST /api/v1/simulations`)
//! run in-process; every channel written as CSV or columnar JSON.

use super::output::{OutputFormat, columns, read_json, write_output};
use crate::export::Column;
use crate::model::budget::{Budget, Meter};
use crate::model::channels::Channel;
use crate::model::engine;
use crate::model::spec::DEFAULT_MAX_SAMPLES;
use crate::wire::simulation::SimulationRequest;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

pub(super) fn run(spec: &Path, format: OutputFormat, out: Option<&PathBuf>) -> anyhow::Result<()> {
    let request: SimulationRequest = read_json(spec)?;
    let sim = request
        .validate(DEFAULT_MAX_SAMPLES)
        .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    let series = engine::simulate(
        &sim.spec,
        &sim.terms,
        &Meter::new(Budget::default()),
        &mut |_| ControlFlow::Continue(()),
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    let owned: Vec<(Channel, std::borrow::Cow<'_, [f64]>)> = Channel::of_run(&sim.terms)
        .iter()
        .map(|c| (*c, series.channel(*c)))
        .collect();
    let table: Vec<Column<'_>> = owned.iter().map(|(c, v)| (c.name(), v.as_ref())).collect();
    write_output(out, &columns(format, &table))
}
