//! Durable jobs: simulations, fits and sweeps queued in the database, a fixed number of
//! workers, each computing on a thread of its own at a lower priority, waiters for `?wait=`, cancellation and a graceful
//! stop.
//!
//! The database row is the truth: [`Jobs::submit`] commits the job before it returns, a
//! worker claims it with an atomic update, and a job a dead process left `running` is
//! queued again on the next start. The in-process wake-up and waiter map only make things
//! faster; nothing depends on them for correctness.
//!
//! One file per kind ([`simulation`], [`fit`], [`sweep`]) loads what its job needs and
//! computes it; a large sweep runs as chunks any worker takes, then is assembled
//! ([`chunks`]); [`runner`] claims jobs and stores their outcomes.
//!
//! Every job runs under a budget ([`crate::model::budget`]): the engines and the fit
//! charge its steps, evaluations and buffers where the work happens, and the progress
//! check the computation calls ends it at its wall time. A job over budget fails with a
//! `budget_exceeded` problem naming the budget ([`failure`]).

mod chunks;
pub mod failure;
pub mod fit;
mod runner;
pub mod simulation;
mod spec;
pub mod sweep;
mod thread;

pub use chunks::DEFAULT_CHUNK_WORK;
use spec::queued_spec;
pub use spec::{FitJob, JobSpec, Submission, move_earlier_profiles};

use crate::model::budget::Budget;
use crate::model::spec::DEFAULT_MAX_SAMPLES;
use crate::store::{
    JobId, KeyedJob, NewJob, Owner, QueueEvent, RunId, Store, StoreError, SubmissionKey,
};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::{Notify, oneshot, watch};
use tokio::task::JoinHandle;

/// Worker-pool settings.
#[derive(Debug, Clone, Copy)]
pub struct PoolConfig {
    /// Number of workers (0 accepts jobs without running them).
    pub workers: usize,
    /// Most queued jobs; the next submission answers `queue_full`.
    pub queue_capacity: usize,
    /// Attempts before a job that keeps dying is failed.
    pub max_attempts: i64,
    /// Most samples one simulated run may have (a sweep's points and a fit's run too).
    pub max_samples: usize,
    /// What one job may compute and allocate.
    pub budget: Budget,
    /// Longest wall time of one job's computation; then it fails.
    pub max_job_time: Duration,
    /// How long a claimed job stays its worker's without a heartbeat; the heartbeat
    /// renews it with every progress write. A job whose lease ran out is queued again
    /// by any process (see [`LEASE_CHECKS`]).
    pub lease: Duration,
    /// Most work of one job of a sweep, in point-samples (points × samples per run, or
    /// points for a sweep of modal metrics only): a larger sweep is queued as chunks that
    /// any worker may take ([`chunks`]).
    pub sweep_chunk_work: u64,
}

/// Default longest wall time of one job.
pub const DEFAULT_MAX_JOB_TIME: Duration = Duration::from_secs(600);

/// How many times per lease a process looks for jobs whose lease ran out.
pub const LEASE_CHECKS: u32 = 3;

impl Default for PoolConfig {
    fn default() -> Self {
        Self {
            workers: std::thread::available_parallelism().map_or(2, usize::from),
            queue_capacity: 10_000,
            max_attempts: 3,
            max_samples: DEFAULT_MAX_SAMPLES,
            budget: Budget::default(),
            max_job_time: DEFAULT_MAX_JOB_TIME,
            lease: Duration::from_secs(30),
            sweep_chunk_work: DEFAULT_CHUNK_WORK,
        }
    }
}

pub(crate) struct Inner {
    pub(crate) store: Store,
    /// This process among those sharing the database: the prefix of its workers' ids.
    pub(crate) process: String,
    pub(crate) wake: Notify,
    waiters: Mutex<HashMap<JobId, Vec<oneshot::Sender<()>>>>,
    pub(crate) config: PoolConfig,
    /// Set at the shutdown deadline: running computations stop at their next check and
    /// their jobs are queued again.
    pub(crate) interrupt: Arc<AtomicBool>,
    /// Turns true when the server starts stopping: no job is claimed any more, and
    /// `?wait=` answers at once.
    stopping: watch::Receiver<bool>,
}

impl Inner {
    /// Registers a waiter for `job`'s end.
    fn waiter(&self, job: &JobId) -> oneshot::Receiver<()> {
        let (tx, rx) = oneshot::channel();
        if let Ok(mut w) = self.waiters.lock() {
            w.entry(job.clone()).or_default().push(tx);
        }
        rx
    }

    /// Wakes everyone waiting for `job`.
    pub(crate) fn finished(&self, job: &JobId) {
        let senders = self
            .waiters
            .lock()
            .map(|mut w| w.remove(job))
            .unwrap_or_default();
        for tx in senders.into_iter().flatten() {
            let _ = tx.send(());
        }
    }
}

/// Queues again (or fails) the jobs whose lease ran out, [`LEASE_CHECKS`] times per lease,
/// until the stop; wakes a worker when it queued some.
async fn recover_expired(inner: Arc<Inner>, mut stop: watch::Receiver<bool>) {
    let mut tick = tokio::time::interval(inner.config.lease / LEASE_CHECKS);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    while !*stop.borrow() {
        tokio::select! {
            _ = tick.tick() => {}
            _ = stop.changed() => break,
        }
        match inner
            .store
            .requeue_unfinished_jobs(inner.config.max_attempts, false)
            .await
        {
            Ok((0, 0)) => {}
            Ok((requeued, failed)) => {
                tracing::info!(requeued, failed, "recovered jobs whose lease ran out");
                inner.wake.notify_one();
                // A job failed here ends without its worker: its waiters are told.
                if failed > 0 {
                    answer_finished_waiters(&inner).await;
                }
            }
            Err(e) => tracing::warn!(error = %e, "cannot look for jobs whose lease ran out"),
        }
    }
}

/// Passes the queue's events from other processes (and this one) on to the idle workers
/// and the `?wait=` waiters, until the stop.
async fn relay(
    inner: Arc<Inner>,
    mut events: tokio::sync::broadcast::Receiver<QueueEvent>,
    mut stop: watch::Receiver<bool>,
) {
    use tokio::sync::broadcast::error::RecvError;
    loop {
        let event = tokio::select! {
            event = events.recv() => event,
            _ = stop.changed() => break,
        };
        match event {
            Ok(QueueEvent::Queued) => inner.wake.notify_one(),
            Ok(QueueEvent::Finished(job)) => inner.finished(&job),
            // Events were missed: the workers look at the queue.
            Err(RecvError::Lagged(_)) => inner.wake.notify_waiters(),
            Err(RecvError::Closed) => break,
        }
    }
}

/// How often the `?wait=` waiters of a process on a shared database look up their jobs:
/// a notification missed (the listener reconnecting, or not listening at all) delays an
/// answer by at most this long.
const WAITERS_POLL: Duration = Duration::from_secs(1);

/// Answers this process's `?wait=` waiters whose jobs another process finished, as the
/// database says, every [`WAITERS_POLL`], until the stop.
async fn poll_waiters(inner: Arc<Inner>, mut stop: watch::Receiver<bool>) {
    let mut tick = tokio::time::interval(WAITERS_POLL);
    loop {
        tokio::select! {
            _ = tick.tick() => {}
            _ = stop.changed() => break,
        }
        answer_finished_waiters(&inner).await;
    }
}

/// Answers this process's `?wait=` waiters whose jobs the database says have ended.
async fn answer_finished_waiters(inner: &Inner) {
    let waiting: Vec<JobId> = inner
        .waiters
        .lock()
        .map(|w| w.keys().cloned().collect())
        .unwrap_or_default();
    // In slices, each far below the engines' limits on bound values.
    for some in waiting.chunks(500) {
        match inner.store.finished_jobs(some).await {
            Ok(done) => done.iter().for_each(|job| inner.finished(job)),
            Err(e) => tracing::warn!(error = %e, "cannot look up the jobs waited for"),
        }
    }
}

/// Handle to the job queue and its workers, cheap to clone.
#[derive(Clone)]
pub struct Jobs {
    inner: Arc<Inner>,
}

/// The running workers, to be stopped at shutdown: [`Workers::drain`] at the signal,
/// [`Workers::interrupt`] at the deadline, [`Workers::finished`] to wait for them.
pub struct Workers {
    stop: watch::Sender<bool>,
    interrupt: Arc<AtomicBool>,
    handles: Vec<JoinHandle<()>>,
    /// The runtime the workers' tasks run on; `None` once dropped.
    runtime: Option<tokio::runtime::Runtime>,
}

impl Drop for Workers {
    fn drop(&mut self) {
        // Dropping a runtime would block; the async thread this may run on must not.
        if let Some(runtime) = self.runtime.take() {
            runtime.shutdown_background();
        }
    }
}

impl Workers {
    /// No job starts any more (one claimed at this instant goes back to the queue); the
    /// running ones go on.
    pub fn drain(&self) {
        let _ = self.stop.send(true);
    }

    /// Running computations stop at their next check (a sweep between batches, a fit
    /// between iterations, a simulation between blocks of samples) and their jobs are
    /// queued again, to run after the next start.
    pub fn interrupt(&self) {
        self.drain();
        self.interrupt.store(true, Ordering::Relaxed);
    }

    /// Waits until every worker has stopped (after [`Self::drain`]). Cancel-safe: a
    /// worker already awaited is not awaited again.
    pub async fn finished(&mut self) {
        while let Some(handle) = self.handles.last_mut() {
            let _ = handle.await;
            self.handles.pop();
        }
    }
}

/// A submitted job and, when asked for, the signal of its completion.
pub struct Submitted {
    pub job_id: JobId,
    /// The run a simulation computes.
    pub run_id: Option<RunId>,
    done: Option<oneshot::Receiver<()>>,
    stopping: watch::Receiver<bool>,
}

impl Submitted {
    /// Waits up to `timeout` for the job to reach a final status; returns whether it
    /// did. Without a registered signal it returns `false` at once, and so it does when
    /// the server starts stopping (the answer then links the job instead).
    pub async fn wait(&mut self, timeout: Duration) -> bool {
        let Some(rx) = self.done.as_mut() else {
            return false;
        };
        let stopping = self.stopping.wait_for(|s| *s);
        tokio::select! {
            done = tokio::time::timeout(timeout, rx) => matches!(done, Ok(Ok(()))),
            _ = stopping => false,
        }
    }
}

impl Jobs {
    /// Starts `config.workers` workers on `store`.
    ///
    /// The workers' tasks (claiming, loading, storing outcomes) run on an async thread of
    /// their own, so their database round trips, made while they hold the SQLite
    /// writer, never wait behind the requests the server's async threads are answering;
    /// their computing is on threads of their own again ([`thread`]).
    ///
    /// # Errors
    /// When the operating system refuses that thread.
    pub fn start(store: Store, config: PoolConfig) -> std::io::Result<(Self, Workers)> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("jobs")
            .enable_all()
            .build()?;
        let (stop, stop_rx) = watch::channel(false);
        let interrupt = Arc::new(AtomicBool::new(false));
        let process = format!(
            "{}-{}",
            std::process::id(),
            &uuid::Uuid::new_v4().simple().to_string()[..8]
        );
        let inner = Arc::new(Inner {
            store,
            process,
            wake: Notify::new(),
            waiters: Mutex::new(HashMap::new()),
            config,
            interrupt: interrupt.clone(),
            stopping: stop_rx.clone(),
        });
        let mut handles: Vec<JoinHandle<()>> = (0..config.workers)
            .map(|n| runtime.spawn(runner::work(inner.clone(), stop_rx.clone(), n)))
            .collect();
        handles.push(runtime.spawn(recover_expired(inner.clone(), stop_rx.clone())));
        if let Some(events) = inner.store.queue_events() {
            handles.push(runtime.spawn(relay(inner.clone(), events, stop_rx.clone())));
            handles.push(runtime.spawn(poll_waiters(inner.clone(), stop_rx.clone())));
        }
        Ok((
            Self { inner },
            Workers {
                stop,
                interrupt,
                handles,
                runtime: Some(runtime),
            },
        ))
    }

    #[must_use]
    pub fn config(&self) -> &PoolConfig {
        &self.inner.config
    }

    /// Commits a job (with its run, for a simulation) and wakes a worker. With `wait`, a
    /// completion signal is registered before the job exists, so none can be missed.
    ///
    /// With a submission `key`, the job that key already queued is answered instead,
    /// whatever its status, when it was queued for the same request: a retry of a
    /// submission whose answer was lost queues nothing more.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] when the queue is at capacity; [`StoreError::KeyReused`]
    /// when the key queued a job for another request; database errors.
    pub async fn submit(
        &self,
        submission: Submission,
        owner: &Owner,
        wait: bool,
        key: Option<SubmissionKey>,
    ) -> Result<Submitted, StoreError> {
        if let Some(key) = &key
            && let Some(queued) = self.inner.store.job_by_key(&key.key).await?
        {
            return self.queued_before(queued, key, wait).await;
        }
        let kind = submission.kind();
        let (text, profile) = queued_spec(&submission).await?;
        let job_id = JobId::new();
        let done = wait.then(|| self.inner.waiter(&job_id));
        let job = NewJob {
            key: key.as_ref(),
            profile: profile.as_ref(),
            ..NewJob::new(&job_id, &text, self.inner.config.queue_capacity, owner)
        };
        let store = &self.inner.store;
        let queued = match &submission {
            Submission::Simulation(sim) => store.insert_simulation(&job, sim).await.map(Some),
            Submission::Sweep(request) => {
                let config = &self.inner.config;
                match chunks::plan(request, config.max_samples, config.sweep_chunk_work) {
                    Ok(Some(chunks)) => store.insert_chunked_sweep(&job, &chunks).await,
                    Ok(None) => store.insert_study(&job, kind).await,
                    Err(e) => Err(e),
                }
                .map(|()| None)
            }
            Submission::Fit(_) => store.insert_study(&job, kind).await.map(|()| None),
        };
        let run_id = match queued {
            Ok(run_id) => run_id,
            Err(e) => {
                self.inner.finished(&job_id);
                // A retry that raced the first submission of its key, which committed first.
                if let (StoreError::Conflict(_), Some(key)) = (&e, &key)
                    && let Some(queued) = self.inner.store.job_by_key(&key.key).await?
                {
                    return self.queued_before(queued, key, wait).await;
                }
                return Err(e);
            }
        };
        self.inner.wake.notify_one();
        Ok(Submitted {
            job_id,
            run_id,
            done,
            stopping: self.inner.stopping.clone(),
        })
    }

    /// The answer to a submission whose key queued `queued` before: that job, waited
    /// for like a new one (at once when it has finished, read again once the waiter is
    /// registered so that an end in between is not missed).
    async fn queued_before(
        &self,
        queued: KeyedJob,
        key: &SubmissionKey,
        wait: bool,
    ) -> Result<Submitted, StoreError> {
        if queued.request != key.request {
            return Err(StoreError::KeyReused);
        }
        let done = wait.then(|| self.inner.waiter(&queued.id));
        let ended = queued.status.is_final()
            || (wait
                && self
                    .inner
                    .store
                    .job_by_key(&key.key)
                    .await?
                    .is_some_and(|now| now.status.is_final()));
        if ended {
            self.inner.finished(&queued.id);
        }
        Ok(Submitted {
            job_id: queued.id,
            run_id: queued.run_id,
            done,
            stopping: self.inner.stopping.clone(),
        })
    }
}
