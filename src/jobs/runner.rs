//! One worker: claim a job, load what it needs, compute it on the worker's own thread
//! ([`super::thread`]), store the outcome (and claim the next job with it).
//!
//! Simulations store their samples and analysis on their run; fits and sweeps store their
//! result on the job row together with the runs they produced (a fit's fitted run, a
//! sweep's traces), in one transaction.

use super::failure::Failure;
use super::spec::JobSpec;
use super::thread::{ComputeThread, Gone};
use super::{Inner, chunks, fit, simulation, sweep};
use crate::model::budget::{Exceeded, Meter, Resource};
use crate::model::channels::SimulatedSeries;
use crate::model::spec::Simulation;
use crate::store::{ClaimedJob, JobStatus, NextClaim, RunId, StoreError, StudyRun};
use serde_json::Value;
use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::watch;
use tracing::Instrument;

/// How often a running job's progress is written and its cancel flag read.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(250);
/// How often an idle worker looks for jobs queued by another process.
const IDLE_POLL: Duration = Duration::from_secs(1);
/// Pause of a worker after a job's outcome could not be stored, before it claims again.
const STORE_RETRY: Duration = Duration::from_secs(2);

/// What a finished computation produced.
pub(super) enum Output {
    /// A simulation's samples and analysis, stored on its run.
    Simulation {
        series: Box<SimulatedSeries>,
        analysis: Value,
    },
    /// A fit's or sweep's result (JSON text), with the runs it produced.
    Study {
        result_json: String,
        runs: Vec<ProducedRun>,
    },
    /// A chunk's part of its sweep's table (columnar JSON).
    Part { part_json: String },
}

/// A run a study produced: the simulation it is and its samples.
pub(super) struct ProducedRun {
    pub run_id: RunId,
    pub simulation: Simulation,
    pub series: SimulatedSeries,
    pub analysis: Value,
}

/// Progress reporting, cancellation and the job's budget as seen by a computation.
pub(super) struct Control<'a> {
    progress: &'a AtomicU64,
    /// Cancelled by request.
    cancel: &'a AtomicBool,
    /// Interrupted by the server's shutdown.
    interrupt: &'a AtomicBool,
    /// The job's steps, evaluations and buffers, charged by the engines and the fit.
    pub(super) meter: &'a Meter,
    /// When the job's wall time runs out.
    deadline: Instant,
    /// Set when a report found the deadline passed.
    out_of_time: &'a AtomicBool,
}

impl Control<'_> {
    /// Records `fraction` (0–1) and says whether to go on: not when cancelled,
    /// interrupted, or past the job's wall time.
    pub(super) fn report(&self, fraction: f64) -> ControlFlow<()> {
        self.progress.store(fraction.to_bits(), Ordering::Relaxed);
        if Instant::now() >= self.deadline {
            self.out_of_time.store(true, Ordering::Relaxed);
        }
        if self.cancel.load(Ordering::Relaxed)
            || self.interrupt.load(Ordering::Relaxed)
            || self.out_of_time.load(Ordering::Relaxed)
        {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// A job with what it needs loaded, ready to compute off the async threads.
pub(super) enum Loaded {
    Simulation(Box<Simulation>),
    Fit(Box<fit::FitInput>),
    Sweep(Box<sweep::SweepInput>),
    SweepChunk(Box<chunks::ChunkInput>),
    SweepAssembly(Box<chunks::AssemblyInput>),
}

impl Loaded {
    fn compute(self, control: &Control<'_>) -> Result<Output, Failure> {
        match self {
            Self::Simulation(sim) => simulation::compute(&sim, control),
            Self::Fit(input) => fit::compute(&input, control),
            Self::Sweep(input) => sweep::compute(&input, control),
            Self::SweepChunk(input) => chunks::compute_chunk(&input, control),
            Self::SweepAssembly(input) => chunks::assemble(&input, control),
        }
    }
}

/// The worker loop: runs until `stop` turns true. A job claimed as it turned goes back to
/// the queue unstarted.
pub(crate) async fn work(inner: Arc<Inner>, mut stop: watch::Receiver<bool>, n: usize) {
    let worker_id = format!("{}/{n}", inner.process);
    let thread = match ComputeThread::spawn(format!("job-{n}")) {
        Ok(thread) => thread,
        Err(e) => {
            tracing::error!(error = %e, worker = %worker_id, "cannot start the worker's thread");
            return;
        }
    };
    tracing::debug!(worker = %worker_id, "worker started");
    let claimant = NextClaim {
        worker_id: &worker_id,
        lease: inner.config.lease,
    };
    // The job claimed as the last one's outcome was stored, if any.
    let mut next: Option<ClaimedJob> = None;
    while !*stop.borrow() {
        let claimed = match next.take() {
            Some(job) => Ok(Some(job)),
            None => {
                inner
                    .store
                    .claim_next_job(&worker_id, inner.config.lease)
                    .await
            }
        };
        match claimed {
            Ok(Some(job)) if *stop.borrow() => {
                requeue(&inner, &job).await;
                break;
            }
            Ok(Some(job)) => {
                let span = tracing::info_span!("job", job_id = %job.id, attempt = job.attempts);
                let then = (!*stop.borrow()).then_some(claimant);
                next = run_job(&inner, &thread, job, then).instrument(span).await;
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
    if let Some(job) = next {
        requeue(&inner, &job).await;
    }
    tracing::debug!(worker = %worker_id, "worker stopped");
}

/// Runs `work` on a blocking thread, off the jobs' async runtime: a study's road profile
/// put back in its request and validated again can be tens of milliseconds of work,
/// during which the runtime's other workers would wait.
pub(super) async fn off_runtime<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, Failure> + Send + 'static,
) -> Result<T, Failure> {
    tokio::task::spawn_blocking(work)
        .await
        .unwrap_or_else(|e| Err(Failure::Internal(format!("loading the job failed: {e}"))))
}

/// Reads the job's spec and what it needs from the store. `Ok(Err(_))` is a failure of
/// the job itself (an unreadable spec, a deleted experiment); `Err(_)` a storage fault, for
/// which the job is left to run again. A fit's or sweep's request (with its road profile
/// put back) is validated off the async runtime ([`off_runtime`]).
async fn load(inner: &Inner, job: &ClaimedJob) -> Result<Result<Loaded, Failure>, StoreError> {
    let profile = inner.store.job_profile(job).await?;
    let spec = match JobSpec::decode(&job.spec) {
        Ok(spec) => spec,
        Err(reason) => return Ok(Err(Failure::Internal(reason))),
    };
    // A chunk's and an assembly's profile is their sweep's, restored in that spec.
    let part_of_sweep = matches!(spec, JobSpec::SweepChunk { .. } | JobSpec::SweepAssembly);
    let (spec, profile) = match profile {
        Some(profile) if !part_of_sweep => {
            let restored = off_runtime(move || {
                let mut spec = spec;
                spec.restore_profile(profile).map_err(Failure::Internal)?;
                Ok(spec)
            });
            match restored.await {
                Ok(spec) => (spec, None),
                Err(failure) => return Ok(Err(failure)),
            }
        }
        profile => (spec, profile),
    };
    let limit = inner.config.max_samples;
    Ok(match spec {
        JobSpec::Simulation => simulation::load(&inner.store, job)
            .await?
            .map(|s| Loaded::Simulation(Box::new(s))),
        JobSpec::Fit(f) => fit::load(&inner.store, *f)
            .await?
            .map(|i| Loaded::Fit(Box::new(i))),
        JobSpec::Sweep(s) => off_runtime(move || sweep::load(*s, limit))
            .await
            .map(|i| Loaded::Sweep(Box::new(i))),
        JobSpec::SweepChunk { from, to } => {
            let job = job.clone();
            off_runtime(move || chunks::load_chunk(&job, profile, from..to, limit))
                .await
                .map(|i| Loaded::SweepChunk(Box::new(i)))
        }
        JobSpec::SweepAssembly => {
            let parts = inner.store.sweep_parts(job).await?;
            let job = job.clone();
            off_runtime(move || chunks::load_assembly(&job, profile, parts, limit))
                .await
                .map(|i| Loaded::SweepAssembly(Box::new(i)))
        }
    })
}

/// The channels of a simulated series that are kept in storage.
fn stored_channels(series: &SimulatedSeries) -> Vec<(&'static str, &[f64])> {
    SimulatedSeries::STORED
        .iter()
        .filter_map(|c| series.stored(*c).map(|v| (c.name(), v)))
        .collect()
}

/// Puts a job this process claimed but will not finish back in the queue, giving back
/// its attempt (see [`crate::store::Store::requeue_job`]).
async fn requeue(inner: &Inner, job: &ClaimedJob) {
    match inner.store.requeue_job(job).await {
        Ok(true) => tracing::info!(job_id = %job.id, "job queued again for the next start"),
        Ok(false) => {}
        Err(e) => tracing::error!(error = %e, "cannot queue the job again; it reruns anyway"),
    }
    inner.finished(&job.id);
}

async fn compute(
    inner: &Inner,
    thread: &ComputeThread,
    job: &ClaimedJob,
    loaded: Loaded,
) -> Result<Output, Failure> {
    let progress = Arc::new(AtomicU64::new(0f64.to_bits()));
    let cancel = Arc::new(AtomicBool::new(false));
    let out_of_time = Arc::new(AtomicBool::new(false));
    let (budget, max_time) = (inner.config.budget, inner.config.max_job_time);
    let task = {
        let (progress, cancel) = (progress.clone(), cancel.clone());
        let (interrupt, out_of_time) = (inner.interrupt.clone(), out_of_time.clone());
        thread.run(move || {
            let meter = Meter::new(budget);
            loaded.compute(&Control {
                progress: &progress,
                cancel: &cancel,
                interrupt: &interrupt,
                meter: &meter,
                deadline: Instant::now() + max_time,
                out_of_time: &out_of_time,
            })
        })
    };
    tokio::pin!(task);
    let mut tick = tokio::time::interval(PROGRESS_INTERVAL);
    tick.tick().await;
    let joined = loop {
        tokio::select! {
            joined = &mut task => break joined,
            _ = tick.tick() => {
                let fraction = f64::from_bits(progress.load(Ordering::Relaxed));
                match inner.store.set_progress(job, fraction, inner.config.lease).await {
                    Ok(true) => cancel.store(true, Ordering::Relaxed),
                    Ok(false) => {}
                    Err(e) => tracing::warn!(error = %e, "cannot record progress"),
                }
            }
        }
    };
    match joined {
        // Stopped by the shutdown rather than by a cancel request.
        Ok(Err(Failure::Cancelled))
            if inner.interrupt.load(Ordering::Relaxed) && !cancel.load(Ordering::Relaxed) =>
        {
            Err(Failure::Interrupted)
        }
        // Stopped by its wall time.
        Ok(Err(Failure::Cancelled))
            if out_of_time.load(Ordering::Relaxed) && !cancel.load(Ordering::Relaxed) =>
        {
            let limit = max_time.as_secs();
            Err(Failure::OverBudget(Exceeded {
                resource: Resource::WallTime,
                limit,
                needed: limit.saturating_add(1),
            }))
        }
        Ok(result) => result,
        Err(Gone::Panicked(message)) => Err(Failure::Internal(format!(
            "the computation panicked: {message}"
        ))),
        Err(Gone::Stopped) => Err(Failure::Internal("the computing thread stopped".into())),
    }
}

/// Stores what the job came to; a simulation's success also claims `next`'s next job, in
/// the same transaction, and returns it.
async fn store_outcome(
    inner: &Inner,
    job: &ClaimedJob,
    outcome: Result<Output, Failure>,
    next: Option<NextClaim<'_>>,
) -> Result<(JobStatus, Option<ClaimedJob>), StoreError> {
    let store = &inner.store;
    let status = match outcome {
        Ok(Output::Simulation { series, analysis }) => {
            let channels = stored_channels(&series);
            let claimed = store
                .complete_simulation(job, &channels, &analysis, series.len(), next)
                .await?;
            return Ok((JobStatus::Succeeded, claimed));
        }
        Ok(Output::Study { result_json, runs }) => {
            let runs: Vec<StudyRun<'_>> = runs
                .iter()
                .map(|r| StudyRun {
                    run_id: r.run_id.clone(),
                    simulation: r.simulation.clone(),
                    channels: stored_channels(&r.series),
                    analysis: r.analysis.clone(),
                })
                .collect();
            store.complete_study(job, &result_json, &runs).await?;
            JobStatus::Succeeded
        }
        Ok(Output::Part { part_json }) => {
            store
                .complete_chunk(job, &part_json, &JobSpec::SweepAssembly.encode()?)
                .await?;
            JobStatus::Succeeded
        }
        Err(failure) => match failure.record() {
            None => {
                store.requeue_job(job).await?;
                JobStatus::Queued
            }
            Some((status, reason)) => {
                if status == JobStatus::Failed {
                    tracing::warn!(%reason, "job failed");
                }
                store
                    .finish_job_unsuccessfully(job, status, &reason)
                    .await?;
                status
            }
        },
    };
    Ok((status, None))
}

/// After a storage fault kept a job's outcome out: a cancelled job is recorded as
/// cancelled, any other goes back to the queue. Retried every [`STORE_RETRY`] while the
/// database refuses, the job's lease lasts and the workers are not interrupted (after
/// that the lease checker takes the job back). Returns whether the job ended.
async fn put_back(inner: &Inner, job: &ClaimedJob, cancelled: bool) -> bool {
    let until = tokio::time::Instant::now() + inner.config.lease;
    loop {
        let stored = if cancelled && let Some((status, reason)) = Failure::Cancelled.record() {
            inner
                .store
                .finish_job_unsuccessfully(job, status, &reason)
                .await
        } else {
            inner.store.requeue_job(job).await.map(|_| ())
        };
        match stored {
            Ok(()) => return cancelled,
            Err(e)
                if tokio::time::Instant::now() + STORE_RETRY < until
                    && !inner.interrupt.load(Ordering::Relaxed) =>
            {
                tracing::debug!(error = %e, "cannot put the job back yet; retrying");
                tokio::time::sleep(STORE_RETRY).await;
            }
            Err(e) => {
                tracing::error!(error = %e, "cannot put the job back; its lease will run out");
                return false;
            }
        }
    }
}

/// Runs the job and stores its outcome; returns the job claimed for `next` with it.
async fn run_job(
    inner: &Inner,
    thread: &ComputeThread,
    job: ClaimedJob,
    next: Option<NextClaim<'_>>,
) -> Option<ClaimedJob> {
    let started = std::time::Instant::now();
    let outcome = match load(inner, &job).await {
        Ok(Ok(loaded)) => compute(inner, thread, &job, loaded).await,
        Ok(Err(failure)) => Err(failure),
        Err(e) => {
            tracing::error!(error = %e, "cannot load the job's inputs; it will rerun");
            return None;
        }
    };
    let cancelled = matches!(outcome, Err(Failure::Cancelled));
    let mut claimed = None;
    match store_outcome(inner, &job, outcome, next).await {
        Ok((status, then)) => {
            claimed = then;
            tracing::info!(
                status = status.name(),
                elapsed_ms = started.elapsed().as_millis() as u64,
                "job done"
            );
        }
        // Nothing was stored for a full disk, a busy database or one out of reach: the
        // job goes back to the queue (a cancelled one ends cancelled) as soon as the
        // database takes it, or once its lease runs out; until it ends its waiters keep
        // waiting, so no `?wait` answers for it.
        Err(e @ (StoreError::Full | StoreError::Busy | StoreError::Unavailable)) => {
            tracing::error!(error = %e, "cannot store the job's outcome; it is put back");
            if !put_back(inner, &job, cancelled).await {
                tokio::time::sleep(STORE_RETRY).await;
                return None;
            }
        }
        // Any other fault would recur: the job fails, saying why.
        Err(e) => {
            tracing::error!(error = %e, "cannot store the job's outcome");
            let reason = format!("the result could not be stored: {e}");
            if let Err(e) = store_outcome(inner, &job, Err(Failure::Internal(reason)), None).await {
                tracing::error!(error = %e, "cannot record the failure; it reruns after a restart");
            }
        }
    }
    inner.finished(&job.id);
    // A sweep ends with its assembly, or with a chunk that failed: its waiters are told.
    if let Some(parent) = &job.parent
        && inner
            .store
            .get_job(&parent.id)
            .await
            .is_ok_and(|j| j.status.is_final())
    {
        inner.finished(&parent.id);
    }
    claimed
}
