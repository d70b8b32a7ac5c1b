//! Building and running the server: the same code in production, tests and benchmarks.
//!
//! `App::build` opens and migrates the database, re-queues jobs a dead process left
//! running, starts the workers and binds the listener (port 0 picks a free port).
//! `App::run` serves until the shutdown future resolves, then stops within
//! [`ServeConfig::drain`]:
//!
//! 1. at once: no connection is accepted and no job starts any more; idle connections
//!    close, the others once their request is answered; `?wait=` answers at once;
//! 2. until `drain − grace` (grace: a quarter of `drain`, at most 5 s): requests and
//!    running jobs may finish;
//! 3. then connections still open are dropped (slow clients included) and running jobs
//!    are interrupted: they stop at their next check and go back to the queue, their
//!    attempt given back (see [`crate::store::Store::requeue_job`]);
//! 4. at `drain`, the server stops waiting: a job that has not stopped stays `running` and
//!    is queued again on the next start, as after a dead process.

use crate::api::auth::{Mode, SessionConfig};
use crate::api::hosts::AllowedHosts;
use crate::api::login_limit::LoginLimits;
use crate::api::{ApiConfig, AppState, AuthState, router};
use crate::ingest::Limits;
use crate::jobs::DEFAULT_MAX_JOB_TIME;
use crate::jobs::{Jobs, PoolConfig, Workers};
use crate::model::budget::Budget;
use crate::server::{ConnectionLimits, Stage};
use crate::service::{Service, ServiceLimits};
use crate::store::{OpenOptions, Store};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::TcpListener;
use tokio::sync::watch;
use tokio::time::Instant;

/// Default largest uploaded Tracker file: 10 MiB.
pub const DEFAULT_MAX_UPLOAD_BYTES: usize = 10 << 20;
/// Default most data rows of an uploaded Tracker file.
pub const DEFAULT_MAX_UPLOAD_ROWS: usize = 200_000;
/// Default longest stop after the shutdown signal.
pub const DEFAULT_DRAIN: Duration = Duration::from_secs(30);
/// Longest share of the drain kept for interrupted jobs to stop.
const MAX_GRACE: Duration = Duration::from_secs(5);
/// Longest wait for the database to close after the drain.
const CLOSE_WITHIN: Duration = Duration::from_secs(2);

/// Everything `serve` needs.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// Address to bind, e.g. `127.0.0.1:8080` (port 0 allowed).
    pub bind: String,
    /// SQLite file path or `sqlite://` URL, or a `postgres://` URL.
    pub database: String,
    pub workers: usize,
    pub queue_capacity: usize,
    pub max_samples: usize,
    pub max_body_bytes: usize,
    /// Largest uploaded Tracker file [bytes].
    pub max_upload_bytes: usize,
    /// Most data rows in an uploaded Tracker file.
    pub max_upload_rows: usize,
    /// Attempts before a job that keeps dying with the process is failed.
    pub max_attempts: i64,
    /// What one job may compute and allocate, and its longest wall time.
    pub job_budget: Budget,
    pub max_job_time: Duration,
    /// How long a claimed job stays its worker's without a heartbeat (see
    /// [`crate::jobs::PoolConfig::lease`]).
    pub lease: Duration,
    /// Most work of one job of a sweep, in point-samples; a larger sweep is queued as
    /// chunks (see [`crate::jobs::PoolConfig::sweep_chunk_work`]).
    pub sweep_chunk_work: u64,
    /// Longest the server takes to stop after the shutdown signal (see the module
    /// documentation).
    pub drain: Duration,
    /// Session lifetimes, and whether the pages are reached over HTTPS.
    pub sessions: SessionConfig,
    /// Host names requests may name besides localhost and IP addresses.
    pub allowed_hosts: AllowedHosts,
    /// Connection cap, timeouts and head limits.
    pub connections: ConnectionLimits,
    /// How the store is opened (PostgreSQL: whether it hears the queue's notifications).
    pub store: OpenOptions,
}

impl ServeConfig {
    /// Defaults for a database path, bound to a free loopback port.
    #[must_use]
    pub fn for_database(database: &str) -> Self {
        Self {
            bind: "127.0.0.1:0".into(),
            database: database.into(),
            workers: std::thread::available_parallelism().map_or(2, usize::from),
            queue_capacity: 10_000,
            max_samples: crate::model::spec::DEFAULT_MAX_SAMPLES,
            max_body_bytes: 32 << 20,
            max_upload_bytes: DEFAULT_MAX_UPLOAD_BYTES,
            max_upload_rows: DEFAULT_MAX_UPLOAD_ROWS,
            max_attempts: 3,
            job_budget: Budget::default(),
            max_job_time: DEFAULT_MAX_JOB_TIME,
            lease: Duration::from_secs(30),
            sweep_chunk_work: crate::jobs::DEFAULT_CHUNK_WORK,
            drain: DEFAULT_DRAIN,
            sessions: SessionConfig::default(),
            allowed_hosts: AllowedHosts::default(),
            store: OpenOptions::default(),
            connections: ConnectionLimits::default(),
        }
    }
}

/// A built server, bound and ready to run.
pub struct App {
    pub addr: SocketAddr,
    listener: TcpListener,
    state: AppState,
    store: Store,
    workers: Workers,
    drain: Duration,
    connections: ConnectionLimits,
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error("database: {0}")]
    Store(#[from] crate::store::StoreError),
    #[error("cannot bind {bind}: {source}")]
    Bind {
        bind: String,
        source: std::io::Error,
    },
    /// A database without accounts served beyond loopback: anyone reaching the port
    /// would own everything.
    #[error(
        "refusing to serve a database without accounts on {bind}: anyone who reaches it \
         could read and delete every run. Create the course and its first instructor with \
         `quartercar admin init --course CODE --title TITLE --instructor USERNAME`, or bind \
         a loopback address (127.0.0.1) for personal use"
    )]
    OpenWithoutAccounts { bind: String },
    /// The job workers' thread could not be started.
    #[error("starting the job workers: {0}")]
    Workers(#[source] std::io::Error),
    /// The duplicate keys of uploads stored by an earlier version could not be made.
    #[error("keying earlier uploads: {0}")]
    Keys(#[from] crate::service::ServiceError),
}

impl App {
    /// Opens the store, recovers jobs, gives earlier uploads their duplicate keys, starts
    /// the workers and binds.
    ///
    /// # Errors
    /// When the database cannot be opened or migrated, an earlier upload cannot be keyed,
    /// or the address cannot be bound.
    pub async fn build(config: &ServeConfig) -> Result<Self, StartError> {
        let store = Store::open_with(&config.database, &config.store).await?;
        let (requeued, failed) = store
            .requeue_unfinished_jobs(config.max_attempts, true)
            .await?;
        if requeued + failed > 0 {
            tracing::info!(
                requeued,
                failed,
                "recovered jobs left running by a previous process"
            );
        }
        let class = store.has_accounts().await?;
        if !class && !is_loopback(&config.bind).await {
            store.close().await;
            return Err(StartError::OpenWithoutAccounts {
                bind: config.bind.clone(),
            });
        }
        let listener =
            TcpListener::bind(&config.bind)
                .await
                .map_err(|source| StartError::Bind {
                    bind: config.bind.clone(),
                    source,
                })?;
        let addr = listener.local_addr().map_err(|source| StartError::Bind {
            bind: config.bind.clone(),
            source,
        })?;
        let (jobs, workers) = Jobs::start(
            store.clone(),
            PoolConfig {
                workers: config.workers,
                queue_capacity: config.queue_capacity,
                max_attempts: config.max_attempts,
                max_samples: config.max_samples,
                budget: config.job_budget,
                max_job_time: config.max_job_time,
                lease: config.lease,
                sweep_chunk_work: config.sweep_chunk_work,
            },
        )
        .map_err(StartError::Workers)?;
        let limits = ServiceLimits {
            max_samples: config.max_samples,
            upload: Limits {
                max_bytes: config.max_upload_bytes,
                max_rows: config.max_upload_rows,
                ..Limits::default()
            },
        };
        let state = AppState {
            service: Service::new(store.clone(), jobs, limits),
            config: Arc::new(ApiConfig {
                max_body_bytes: config.max_body_bytes,
                max_upload_bytes: config.max_upload_bytes,
                body_timeout: config.connections.body_timeout,
                hosts: Arc::new(config.allowed_hosts.clone()),
            }),
            auth: Arc::new(AuthState {
                mode: Mode::new(class),
                sessions: config.sessions.clone(),
                logins: LoginLimits::default(),
            }),
        };
        let keyed = state.service.key_earlier_uploads().await?;
        if keyed > 0 {
            tracing::info!(keyed, "gave earlier uploads their duplicate keys");
        }
        let moved = store.move_earlier_profiles().await?;
        if moved > 0 {
            tracing::info!(moved, "kept the road profiles of earlier runs apart");
        }
        let moved = crate::jobs::move_earlier_profiles(&store).await?;
        if moved > 0 {
            tracing::info!(
                moved,
                "kept the road profiles of earlier fits and sweeps apart"
            );
        }
        if !addr.ip().is_loopback() && !config.allowed_hosts.has_names() {
            tracing::info!(
                "serving {addr}: requests naming it by IP address or localhost are answered; \
                 to reach it by a host name, list the name in --allowed-hosts"
            );
        }
        Ok(Self {
            addr,
            listener,
            state,
            store,
            workers,
            drain: config.drain,
            connections: config.connections,
        })
    }

    /// Serves until `shutdown` resolves, then stops within the drain time (see the module
    /// documentation).
    ///
    /// # Errors
    /// None at present; the signature keeps room for failures while serving.
    pub async fn run(
        self,
        shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        let Self {
            listener,
            state,
            store,
            mut workers,
            drain,
            connections,
            ..
        } = self;
        let purge = tokio::spawn(purge_sessions(store.clone(), state.auth.sessions.idle));
        let (stage, stage_rx) = watch::channel(Stage::Serving);
        let (closed, mut closed_rx) = watch::channel(false);
        let app = router(state);
        tokio::spawn(async move {
            crate::server::serve(listener, app, connections, stage_rx).await;
            let _ = closed.send(true);
        });
        shutdown.await;
        let started = Instant::now();
        let deadline = started + drain;
        let interrupt_at = deadline - grace(drain);
        let _ = stage.send(Stage::Draining);
        workers.drain();
        purge.abort();
        let mut connections_closed = async || {
            let _ = closed_rx.wait_for(|c| *c).await;
        };
        let everything = async { tokio::join!(connections_closed(), workers.finished()) };
        if tokio::time::timeout_at(interrupt_at, everything)
            .await
            .is_err()
        {
            tracing::warn!(
                "still busy {:?} after the signal: closing connections, interrupting jobs",
                started.elapsed()
            );
            let _ = stage.send(Stage::Closing);
            workers.interrupt();
            let rest = async { tokio::join!(connections_closed(), workers.finished()) };
            if tokio::time::timeout_at(deadline, rest).await.is_err() {
                tracing::warn!("jobs still running at the deadline; they will run again");
            }
        }
        if tokio::time::timeout(CLOSE_WITHIN, store.close())
            .await
            .is_err()
        {
            tracing::warn!("the database did not close in time");
        }
        tracing::info!(elapsed_ms = started.elapsed().as_millis() as u64, "stopped");
        Ok(())
    }
}

/// The share of `drain` kept for interrupted jobs to stop: a quarter, at most
/// [`MAX_GRACE`].
fn grace(drain: Duration) -> Duration {
    (drain / 4).min(MAX_GRACE)
}

/// How often ended sessions are deleted.
const SESSION_PURGE_EVERY: Duration = Duration::from_secs(15 * 60);

/// Deletes ended sessions (past their absolute expiry, or unused for `idle`) at start and
/// every [`SESSION_PURGE_EVERY`], until the task is aborted. They are refused either way;
/// this keeps the table to the live ones.
async fn purge_sessions(store: Store, idle: Duration) {
    let mut every = tokio::time::interval(SESSION_PURGE_EVERY);
    loop {
        every.tick().await;
        match store.purge_sessions(idle).await {
            Ok(0) => {}
            Ok(deleted) => tracing::debug!(deleted, "deleted ended sessions"),
            Err(e) => tracing::warn!(error = %e, "cannot delete ended sessions"),
        }
    }
}

/// Whether every address `bind` names is a loopback one (an unresolvable name is not).
async fn is_loopback(bind: &str) -> bool {
    match tokio::net::lookup_host(bind).await {
        Ok(addrs) => {
            let addrs: Vec<SocketAddr> = addrs.collect();
            !addrs.is_empty() && addrs.iter().all(|a| a.ip().is_loopback())
        }
        Err(_) => false,
    }
}

/// Listens for Ctrl-C and SIGTERM from the call on, and resolves on the first of them.
///
/// The handlers are installed when this is called, not when the future is first polled:
/// a SIGTERM that arrives while the server is starting (it may already answer requests)
/// is then a clean stop, not the default action that kills the process.
pub fn shutdown_signal() -> impl Future<Output = ()> + Send + 'static {
    #[cfg(unix)]
    let mut signals = {
        use tokio::signal::unix::{SignalKind, signal};
        [SignalKind::terminate(), SignalKind::interrupt()].map(|kind| {
            signal(kind)
                .map_err(|e| tracing::warn!(error = %e, "cannot listen for a stop signal"))
                .ok()
        })
    };
    async move {
        #[cfg(unix)]
        {
            let [term, interrupt] = &mut signals;
            let received = async |s: &mut Option<tokio::signal::unix::Signal>| match s {
                Some(s) => {
                    s.recv().await;
                }
                None => std::future::pending::<()>().await,
            };
            tokio::select! {
                () = received(term) => {}
                () = received(interrupt) => {}
            }
        }
        #[cfg(not(unix))]
        {
            let _ = tokio::signal::ctrl_c().await;
        }
        tracing::info!("shutting down: draining requests and jobs");
    }
}
