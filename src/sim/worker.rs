//! One worker: claim a job, simulate it on a blocking thread, store the result.

use super::Inner;
use crate::analysis::{AnalysisContext, analyse_run, analysed_record};
use crate::model::channels::SimulatedSeries;
use crate::model::linear::{Cancelled, simulate};
use crate::model::modal::modal_table;
use crate::model::spec::{SimSpec, SimulationRequest};
use crate::store::jobs::ClaimedJob;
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
struct Output {
    series: SimulatedSeries,
    analysis_json: String,
}

/// Why a job did not succeed.
enum Failure {
    Cancelled,
    Failed(String),
}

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

fn compute(request: &str, progress: &AtomicU64, cancel: &AtomicBool) -> Result<Output, Failure> {
    let request: SimulationRequest = serde_json::from_str(request)
        .map_err(|e| Failure::Failed(format!("stored request unreadable: {e}")))?;
    let sim = request
        .validate(usize::MAX)
        .map_err(|e| Failure::Failed(format!("stored request invalid: {e}")))?;
    let mut control = |fraction: f64| {
        progress.store(fraction.to_bits(), Ordering::Relaxed);
        if cancel.load(Ordering::Relaxed) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let series = simulate(&sim.spec, &mut control).map_err(|Cancelled| Failure::Cancelled)?;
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
    let analysis = run_analysis(&sim.spec, &series)
        .map_err(|e| Failure::Failed(format!("cannot record the analysis: {e}")))?;
    Ok(Output {
        series,
        analysis_json: analysis.to_string(),
    })
}

/// `{"modal": …, "z_s": …, "z_u": …, "record": …}`: the modes of the parameters and the
/// displacement analysis of both masses, read as [`AnalysisContext::for_excitation`] says,
/// on the part of the record [`analysed_record`] picks.
fn run_analysis(spec: &SimSpec, series: &SimulatedSeries) -> serde_json::Result<serde_json::Value> {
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
    let mut task = {
        let (progress, cancel, spec) = (progress.clone(), cancel.clone(), job.spec.clone());
        tokio::task::spawn_blocking(move || {
            std::panic::catch_unwind(AssertUnwindSafe(|| compute(&spec, &progress, &cancel)))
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
        Ok(out) => {
            let channels: Vec<(&str, &[f64])> = SimulatedSeries::STORED
                .iter()
                .filter_map(|c| out.series.stored(*c).map(|v| (c.name(), v)))
                .collect();
            inner
                .store
                .complete_job(&job, &channels, &out.analysis_json, out.series.len() as i64)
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
    inner.finished(&job.run_id);
}
