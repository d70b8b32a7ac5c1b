//! One worker: claim a job, compute it on a blocking thread, store the result.
//!
//! Jobs are simulations (their samples go to their run), fits and sweeps (their JSON
//! result goes to the job row; a fit also stores the simulated run of its fitted model).

use super::Inner;
use crate::analysis::{AnalysisContext, analyse_run, analysed_record};
use crate::model::channels::SimulatedSeries;
use crate::model::engine;
use crate::model::modal::modal_table;
use crate::model::nonlinear::NonlinearError;
use crate::model::spec::{SimSpec, SimulationRequest};
use crate::store::jobs::{ClaimedJob, StudyRun};
use std::ops::ControlFlow;
use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;
use tokio::sync::watch;
use tracing::Instrument;

/// How often a running job's progress is written and its cancel flag read.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(250);
/// How often an idle worker looks for jobs queued by another process.
const IDLE_POLL: Duration = Duration::from_secs(1);

/// What a finished computation produced.
pub(super) enum Output {
    /// A simulation's samples and analysis, stored on its run.
    Simulation {
        series: Box<SimulatedSeries>,
        analysis_json: String,
    },
    /// A fit's or sweep's result, with the runs it produced.
    Study {
        result_json: String,
        runs: Vec<ProducedRun>,
    },
}

/// A run a study produced: its row and its simulated samples.
pub(super) struct ProducedRun {
    pub run_id: String,
    pub new: crate::store::runs::NewSimulation,
    pub series: SimulatedSeries,
    pub analysis_json: String,
}

/// Why a job did not succeed.
pub(super) enum Failure {
    Cancelled,
    Failed(String),
}

/// Progress reporting and cancellation as seen by a computation.
pub(super) struct Control<'a> {
    progress: &'a AtomicU64,
    cancel: &'a AtomicBool,
}

impl Control<'_> {
    /// Records `fraction` (0–1) and says whether to go on.
    pub(super) fn report(&self, fraction: f64) -> ControlFlow<()> {
        self.progress.store(fraction.to_bits(), Ordering::Relaxed);
        if self.cancel.load(Ordering::Relaxed) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Data a job needs from the store before it computes (a fit's track).
pub(super) type Inputs = std::collections::BTreeMap<String, Vec<f64>>;

/// The worker loop: runs until `stop` turns true.
pub(crate) async fn work(inner: Arc<Inner>, mut stop: watch::Receiver<bool>, n: usize) {
    tracing::debug!(worker = n, "worker started");
    while !*stop.borrow() {
        match inner.store.claim_next_job().await {
            Ok(Some(job)) => {
                let span = tracing::info_span!("job", job_id = %job.id, attempt = job.attempts);
                run_job(&inner, job).instrument(span).await;
            }
            Ok(None) => {
                tokio::select! {
                    () = inner.wake.notified() => {}
                    () = tokio::time::sleep(IDLE_POLL) => {}
                    _ = stop.changed() => {}
                }
            }
            Err(e) => {
                tracing::error!(error = %e, "cannot claim a job");
                tokio::time::sleep(IDLE_POLL).await;
            }
        }
    }
    tracing::debug!(worker = n, "worker stopped");
}

fn compute(
    kind: &str,
    spec: &str,
    inputs: &Inputs,
    control: &Control<'_>,
) -> Result<Output, Failure> {
    match kind {
        "fit" => super::fit_job::compute(spec, inputs, control),
        "sweep" => super::sweep_job::compute(spec, control),
        _ => {
            let request: SimulationRequest = serde_json::from_str(spec)
                .map_err(|e| Failure::Failed(format!("stored request unreadable: {e}")))?;
            let sim = request
                .validate(usize::MAX)
                .map_err(|e| Failure::Failed(format!("stored request invalid: {e}")))?;
            let series = simulate_checked(&sim, &mut |f| control.report(f))?;
            let analysis = run_analysis(&sim.spec, &series)
                .map_err(|e| Failure::Failed(format!("cannot record the analysis: {e}")))?;
            Ok(Output::Simulation {
                series: Box::new(series),
                analysis_json: analysis.to_string(),
            })
        }
    }
}

/// Simulates with the right engine and refuses non-finite samples.
pub(super) fn simulate_checked(
    sim: &crate::model::spec::Simulation,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SimulatedSeries, Failure> {
    let series = engine::simulate(&sim.spec, &sim.terms, control).map_err(|e| match e {
        NonlinearError::Cancelled => Failure::Cancelled,
        NonlinearError::Integrator(e) => Failure::Failed(e.to_string()),
    })?;
    for channel in SimulatedSeries::STORED {
        if series
            .stored(channel)
            .is_some_and(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err(Failure::Failed(format!(
                "the simulation produced non-finite {} values: the parameters are beyond double precision",
                channel.name()
            )));
        }
    }
    Ok(series)
}

/// The channels of a simulated series that are kept in storage.
fn stored_channels(series: &SimulatedSeries) -> Vec<(&'static str, &[f64])> {
    SimulatedSeries::STORED
        .iter()
        .filter_map(|c| series.stored(*c).map(|v| (c.name(), v)))
        .collect()
}

/// `{"modal": …, "z_s": …, "z_u": …, "record": …}`: the modes of the parameters and the
/// displacement analysis of both masses, read as [`AnalysisContext::for_excitation`] says,
/// on the part of the record [`analysed_record`] picks.
pub(super) fn run_analysis(
    spec: &SimSpec,
    series: &SimulatedSeries,
) -> serde_json::Result<serde_json::Value> {
    let modal = modal_table(&spec.params);
    let ctx = AnalysisContext::for_excitation(&spec.excitation, &spec.params);
    let fastest_hz = modal
        .wheel_hop
        .f_natural_hz
        .max(ctx.excitation_frequency_hz.unwrap_or(0.0));
    let record = analysed_record(series.len(), spec.sample_rate_hz, fastest_hz);
    let pick = |v: &[f64]| -> Vec<f64> {
        v[..record.samples]
            .iter()
            .step_by(record.stride)
            .copied()
            .collect()
    };
    let t: Vec<f64> = (0..record.samples)
        .step_by(record.stride)
        .map(|k| k as f64 / spec.sample_rate_hz)
        .collect();
    let (z_s, z_u) = (pick(&series.z_s), pick(&series.z_u));
    let mut doc = serde_json::to_value(analyse_run(&t, &z_s, Some(&z_u), &ctx))?;
    if let serde_json::Value::Object(map) = &mut doc {
        map.insert("modal".into(), serde_json::to_value(&modal)?);
        map.insert("record".into(), serde_json::to_value(record)?);
    }
    Ok(doc)
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

async fn run_job(inner: &Inner, job: ClaimedJob) {
    let started = std::time::Instant::now();
    let progress = Arc::new(AtomicU64::new(0f64.to_bits()));
    let cancel = Arc::new(AtomicBool::new(false));
    let inputs = match super::fit_job::load_inputs(&inner.store, &job).await {
        Ok(inputs) => inputs,
        Err(e) => {
            tracing::error!(error = %e, "cannot load the job's inputs; it will rerun");
            return;
        }
    };
    let mut task = {
        let (progress, cancel) = (progress.clone(), cancel.clone());
        let (kind, spec) = (job.kind.clone(), job.spec.clone());
        tokio::task::spawn_blocking(move || {
            std::panic::catch_unwind(AssertUnwindSafe(|| {
                let control = Control {
                    progress: &progress,
                    cancel: &cancel,
                };
                compute(&kind, &spec, &inputs, &control)
            }))
        })
    };
    let mut tick = tokio::time::interval(PROGRESS_INTERVAL);
    tick.tick().await;
    let joined = loop {
        tokio::select! {
            joined = &mut task => break joined,
            _ = tick.tick() => {
                let fraction = f64::from_bits(progress.load(Ordering::Relaxed));
                match inner.store.set_progress(job.seq, fraction).await {
                    Ok(true) => cancel.store(true, Ordering::Relaxed),
                    Ok(false) => {}
                    Err(e) => tracing::warn!(error = %e, "cannot record progress"),
                }
            }
        }
    };
    let outcome = match joined {
        Ok(Ok(result)) => result,
        Ok(Err(panic)) => Err(Failure::Failed(format!(
            "internal error while simulating: {}",
            panic_message(panic.as_ref())
        ))),
        Err(e) => Err(Failure::Failed(format!("internal error: {e}"))),
    };
    let stored = match outcome {
        Ok(Output::Simulation {
            series,
            analysis_json,
        }) => inner
            .store
            .complete_job(
                &job,
                &stored_channels(&series),
                &analysis_json,
                series.len() as i64,
            )
            .await
            .map(|_| "succeeded"),
        Ok(Output::Study { result_json, runs }) => {
            let runs: Vec<StudyRun<'_>> = runs
                .iter()
                .map(|r| StudyRun {
                    run_id: r.run_id.clone(),
                    new: r.new.clone(),
                    channels: stored_channels(&r.series),
                    analysis_json: r.analysis_json.clone(),
                })
                .collect();
            inner
                .store
                .complete_study(&job, &result_json, &runs)
                .await
                .map(|_| "succeeded")
        }
        Err(Failure::Cancelled) => inner
            .store
            .finish_job_unsuccessfully(&job, "cancelled", "cancelled by request")
            .await
            .map(|()| "cancelled"),
        Err(Failure::Failed(reason)) => {
            tracing::warn!(%reason, "job failed");
            inner
                .store
                .finish_job_unsuccessfully(&job, "failed", &reason)
                .await
                .map(|()| "failed")
        }
    };
    match stored {
        Ok(status) => tracing::info!(
            status,
            elapsed_ms = started.elapsed().as_millis() as u64,
            "job done"
        ),
        Err(e) => tracing::error!(error = %e, "cannot store the job's outcome; it will rerun"),
    }
    inner.finished(job.waiter_key());
}
