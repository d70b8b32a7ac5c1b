//! The worker pool: durable jobs in SQLite, a fixed number of workers, CPU work on
//! blocking threads, waiters for `?wait=`, cancellation and graceful stop.
//!
//! The database row is the truth: `submit` commits the job before it returns, a worker
//! claims it with an atomic update, and a job a dead process left `running` is queued
//! again on the next start. The in-process `Notify` and waiter map only make things
//! faster; nothing depends on them for correctness.

pub mod fit_job;
pub mod sweep_job;
pub mod worker;

use crate::model::spec::Simulation;
use crate::store::runs::{NewSimulation, Queued};
use crate::store::{Store, StoreError};
use std::collections::HashMap;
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
}

pub(crate) struct Inner {
    pub(crate) store: Store,
    pub(crate) wake: Notify,
    waiters: Mutex<HashMap<String, Vec<oneshot::Sender<()>>>>,
    pub(crate) config: PoolConfig,
}

impl Inner {
    /// Wakes everyone waiting for `run_id`.
    pub(crate) fn finished(&self, run_id: &str) {
        let senders = self
            .waiters
            .lock()
            .map(|mut w| w.remove(run_id))
            .unwrap_or_default();
        for tx in senders.into_iter().flatten() {
            let _ = tx.send(());
        }
    }
}

/// Handle to the pool, cheap to clone.
#[derive(Clone)]
pub struct SimPool {
    inner: Arc<Inner>,
}

/// The running workers, to be stopped at shutdown.
pub struct Workers {
    stop: watch::Sender<bool>,
    handles: Vec<JoinHandle<()>>,
}

impl Workers {
    /// Stops claiming new jobs and waits up to `deadline` for running ones to finish.
    /// Jobs still running after it stay `running` in the database and are queued again
    /// on the next start.
    pub async fn stop(self, deadline: Duration) {
        let _ = self.stop.send(true);
        let all = futures_join_all(self.handles);
        if tokio::time::timeout(deadline, all).await.is_err() {
            tracing::warn!("workers still busy after the shutdown deadline; their jobs will rerun");
        }
    }
}

async fn futures_join_all(handles: Vec<JoinHandle<()>>) {
    for h in handles {
        let _ = h.await;
    }
}

impl SimPool {
    /// Starts `config.workers` workers on `store`.
    #[must_use]
    pub fn start(store: Store, config: PoolConfig) -> (Self, Workers) {
        let inner = Arc::new(Inner {
            store,
            wake: Notify::new(),
            waiters: Mutex::new(HashMap::new()),
            config,
        });
        let (stop, stop_rx) = watch::channel(false);
        let handles = (0..config.workers)
            .map(|n| tokio::spawn(worker::work(inner.clone(), stop_rx.clone(), n)))
            .collect();
        (Self { inner }, Workers { stop, handles })
    }

    #[must_use]
    pub fn store(&self) -> &Store {
        &self.inner.store
    }

    /// Commits a validated simulation as a queued job and wakes a worker. With `wait`, a
    /// completion signal is registered before the job exists, so none can be missed.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] when the queue is at capacity; database errors.
    pub async fn submit(&self, sim: &Simulation, wait: bool) -> Result<Submitted, StoreError> {
        let new = new_simulation(sim)?;
        let run_id = crate::store::new_id();
        let done = self.register_waiter(&run_id, wait);
        let queued = self
            .inner
            .store
            .insert_simulation(&run_id, &new, self.inner.config.queue_capacity)
            .await;
        if queued.is_err() {
            self.inner.finished(&run_id);
        }
        let queued = queued?;
        self.inner.wake.notify_one();
        Ok(Submitted { queued, done })
    }

    /// Commits a fit or sweep (`kind`) as a queued job and wakes a worker. Returns the
    /// job id and, with `wait`, its completion signal.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] when the queue is at capacity; database errors.
    pub async fn submit_study(
        &self,
        kind: &str,
        spec_json: &str,
        wait: bool,
    ) -> Result<(String, Waiter), StoreError> {
        // The job id is only known after the insert, so a waiter registers right after it;
        // a job finishing in between is caught by re-reading its status (see `Waiter`).
        let id = self
            .inner
            .store
            .insert_study(kind, spec_json, self.inner.config.queue_capacity)
            .await?;
        let done = self.register_waiter(&id, wait);
        self.inner.wake.notify_one();
        Ok((id, Waiter { done }))
    }

    fn register_waiter(&self, key: &str, wait: bool) -> Option<oneshot::Receiver<()>> {
        wait.then(|| {
            let (tx, rx) = oneshot::channel();
            if let Ok(mut w) = self.inner.waiters.lock() {
                w.entry(key.to_string()).or_default().push(tx);
            }
            rx
        })
    }
}

/// The completion signal of a study, when one was asked for.
pub struct Waiter {
    done: Option<oneshot::Receiver<()>>,
}

impl Waiter {
    /// Waits up to `timeout` for the signal, polling `finished` every 100 ms as well
    /// (the job may have finished before the signal was registered).
    pub async fn wait<F, Fut>(&mut self, timeout: Duration, finished: F) -> bool
    where
        F: Fn() -> Fut,
        Fut: std::future::Future<Output = bool>,
    {
        let Some(rx) = self.done.as_mut() else {
            return false;
        };
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            if finished().await {
                return true;
            }
            let now = tokio::time::Instant::now();
            if now >= deadline {
                return false;
            }
            let slice = (deadline - now).min(Duration::from_millis(100));
            if tokio::time::timeout(slice, &mut *rx).await.is_ok() {
                // Signalled (or the signal dropped): the row says which.
                return finished().await;
            }
        }
    }
}

/// A queued simulation and, when asked for, the signal of its completion.
pub struct Submitted {
    pub queued: Queued,
    done: Option<oneshot::Receiver<()>>,
}

impl Submitted {
    /// Waits up to `timeout` for the run to finish (any final status); returns whether it
    /// did. Without a registered signal it returns `false` at once.
    pub async fn wait(&mut self, timeout: Duration) -> bool {
        match self.done.as_mut() {
            Some(rx) => matches!(tokio::time::timeout(timeout, rx).await, Ok(Ok(()))),
            None => false,
        }
    }
}

fn to_json<T: serde::Serialize>(value: &T) -> Result<String, StoreError> {
    serde_json::to_string(value).map_err(|e| StoreError::Corrupt(e.to_string()))
}

pub(crate) fn new_simulation(sim: &Simulation) -> Result<NewSimulation, StoreError> {
    let spec = &sim.spec;
    let params = crate::model::params::ParamsInput::from_parts(spec.params, sim.terms);
    let request = crate::model::spec::SimulationRequest {
        name: Some(sim.meta.name.clone()),
        params,
        excitation: serde_json::to_value(&spec.excitation)
            .map_err(|e| StoreError::Corrupt(e.to_string()))?,
        initial: sim.initial_input,
        duration_s: spec.duration_s,
        sample_rate_hz: spec.sample_rate_hz,
        tags: sim.meta.tags.clone(),
        notes: sim.meta.notes.clone(),
    };
    Ok(NewSimulation {
        name: sim.meta.name.clone(),
        tags: sim.meta.tags.clone(),
        notes: sim.meta.notes.clone(),
        params_json: to_json(&params)?,
        excitation_json: to_json(&spec.excitation)?,
        initial_json: sim.initial_input.as_ref().map(to_json).transpose()?,
        duration_s: spec.duration_s,
        sample_rate_hz: spec.sample_rate_hz,
        n_samples: spec.n_samples as i64,
        offset_m: spec.excitation.offset_m(),
        spec_json: to_json(&request)?,
    })
}
