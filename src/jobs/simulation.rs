//! Simulation jobs: the run row holds the simulation; the engine computes its samples and
//! the analysis of both masses is stored with them.

use super::failure::Failure;
use super::runner::{Control, Output};
use crate::analysis::{ANALYSIS_BUFFERS, AnalysisContext, analyse_run, analysed_record};
use crate::model::budget::{Held, Meter};
use crate::model::channels::SimulatedSeries;
use crate::model::engine;
use crate::model::modal::modal_table;
use crate::model::spec::{SimSpec, Simulation};
use crate::store::{ClaimedJob, RunSource, Store, StoreError, StoredExcitation};
use serde_json::Value;
use std::ops::ControlFlow;

/// The simulation of the job's run.
///
/// # Errors
/// Storage faults (the job runs again later).
pub(super) async fn load(
    store: &Store,
    job: &ClaimedJob,
) -> Result<Result<Simulation, Failure>, StoreError> {
    let Some(run_id) = &job.run_id else {
        return Ok(Err(Failure::Internal(
            "the simulation job has no run".into(),
        )));
    };
    let run = match store.get_run(run_id).await {
        Ok(run) => run,
        // Deleted while queued: nothing to compute.
        Err(StoreError::NotFound) => return Ok(Err(Failure::Cancelled)),
        Err(e) => return Err(e),
    };
    Ok(match run.source {
        RunSource::Simulation(source) => {
            let Some(spec) = source.spec.try_map(StoredExcitation::into_whole) else {
                let reason = "the run was read without its road profile";
                return Err(StoreError::Corrupt(reason.into()));
            };
            Ok(Simulation {
                meta: run.meta,
                spec,
                initial_input: source.initial_input,
                terms: source.terms,
            })
        }
        RunSource::Experiment(_) => Err(Failure::Internal(
            "the job's run is an experiment, not a simulation".into(),
        )),
    })
}

pub(super) fn compute(sim: &Simulation, control: &Control<'_>) -> Result<Output, Failure> {
    let (series, _held) = simulate_held(sim, control.meter, &mut |f| control.report(f))?;
    let analysis = run_analysis(&sim.spec, &series, control.meter)?;
    Ok(Output::Simulation {
        series: Box::new(series),
        analysis,
    })
}

/// Simulates with the right engine and refuses non-finite samples.
pub(super) fn simulate_checked(
    sim: &Simulation,
    meter: &Meter,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SimulatedSeries, Failure> {
    let series = engine::simulate(&sim.spec, &sim.terms, meter, control)?;
    for channel in SimulatedSeries::STORED {
        if series
            .stored(channel)
            .is_some_and(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err(Failure::non_finite(channel.name()));
        }
    }
    Ok(series)
}

/// [`simulate_checked`], with the series charged to `meter` for as long as the returned
/// [`Held`] lives: the engine gives its buffers back when it returns, and the series
/// outlives it (while it is analysed, or while other traces are computed).
///
/// # Errors
/// As [`simulate_checked`]; [`Failure::OverBudget`] when the series no longer fits what
/// is left of the budget.
pub(super) fn simulate_held<'m>(
    sim: &Simulation,
    meter: &'m Meter,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<(SimulatedSeries, Held<'m>), Failure> {
    let series = simulate_checked(sim, meter, control)?;
    let held = meter
        .hold(SimulatedSeries::BUFFERS, series.len())
        .map_err(Failure::OverBudget)?;
    Ok((series, held))
}

/// `{"modal": …, "z_s": …, "z_u": …, "record": …}`: the modes of the parameters and the
/// displacement analysis of both masses, read as [`AnalysisContext::for_excitation`] says,
/// on the part of the record [`analysed_record`] picks; `meter` is charged
/// [`ANALYSIS_BUFFERS`] of that part's length meanwhile.
///
/// # Errors
/// [`Failure::OverBudget`] when that does not fit the job's memory budget.
pub(super) fn run_analysis(
    spec: &SimSpec,
    series: &SimulatedSeries,
    meter: &Meter,
) -> Result<Value, Failure> {
    let modal = modal_table(&spec.params);
    let ctx = AnalysisContext::for_excitation(&spec.excitation, &spec.params);
    let fastest_hz = modal
        .wheel_hop
        .f_natural_hz
        .max(ctx.excitation_frequency_hz.unwrap_or(0.0));
    let record = analysed_record(series.len(), spec.sample_rate_hz, fastest_hz);
    let _held = meter
        .hold(ANALYSIS_BUFFERS, record.len())
        .map_err(Failure::OverBudget)?;
    let t = record.times(spec.sample_rate_hz);
    let (z_s, z_u) = (record.pick(&series.z_s), record.pick(&series.z_u));
    let document = || -> serde_json::Result<Value> {
        let mut doc = serde_json::to_value(analyse_run(&t, &z_s, Some(&z_u), &ctx))?;
        if let Value::Object(map) = &mut doc {
            map.insert("modal".into(), serde_json::to_value(&modal)?);
            map.insert("record".into(), serde_json::to_value(record)?);
        }
        Ok(doc)
    };
    document().map_err(|e| Failure::Internal(format!("cannot record the analysis: {e}")))
}
