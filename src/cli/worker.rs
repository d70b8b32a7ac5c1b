//! `quartercar worker`: job workers without HTTP, for a database several processes share.
//! Any number of worker processes and `serve --workers 0` processes may run on one
//! PostgreSQL database; each claims jobs under a lease its heartbeat renews, so a job
//! whose worker dies is taken over by another after its lease.
//!
//! At SIGTERM or Ctrl-C no job starts any more; running ones may finish until the drain
//! minus a grace (a quarter, at most 5 s), then they are interrupted and queued again.

use crate::app::{DEFAULT_DRAIN, shutdown_signal};
use crate::jobs::{Jobs, PoolConfig};
use crate::model::spec::DEFAULT_MAX_SAMPLES;
use crate::store::{OpenOptions, Store, is_postgres};
use anyhow::bail;
use std::time::{Duration, Instant};

#[derive(Debug, clap::Args)]
pub struct WorkerArgs {
    /// postgres:// URL of the shared database.
    #[arg(long, env = "QUARTERCAR_DATABASE")]
    pub database: String,
    /// Jobs computed at once (default: number of cores).
    #[arg(long, env = "QUARTERCAR_CONCURRENCY")]
    pub concurrency: Option<usize>,
    /// Most samples per simulated run (as the servers' --max-samples).
    #[arg(long, env = "QUARTERCAR_MAX_SAMPLES", default_value_t = DEFAULT_MAX_SAMPLES)]
    pub max_samples: usize,
    /// Attempts before a job whose workers keep dying is failed.
    #[arg(long, env = "QUARTERCAR_MAX_ATTEMPTS", default_value_t = 3)]
    pub max_attempts: i64,
    /// Seconds a claimed job stays this worker's without a heartbeat.
    #[arg(long, env = "QUARTERCAR_LEASE_SECONDS", default_value_t = 30)]
    pub lease_seconds: u64,
    /// Seconds the worker takes at most to stop after SIGTERM or Ctrl-C.
    #[arg(long, env = "QUARTERCAR_DRAIN_SECONDS", default_value_t = DEFAULT_DRAIN.as_secs())]
    pub drain_seconds: u64,
    /// PostgreSQL: poll the queue every second instead of hearing its notifications
    /// (`LISTEN`); for connection poolers in transaction mode, which do not pass
    /// `LISTEN` on.
    #[arg(long, env = "QUARTERCAR_NO_LISTEN")]
    pub no_listen: bool,
}

/// Runs workers until Ctrl-C or SIGTERM.
pub(super) async fn run(args: &WorkerArgs) -> anyhow::Result<()> {
    if !is_postgres(&args.database) {
        bail!(
            "quartercar worker needs a database several processes share (a postgres:// URL); \
             a SQLite file is served by one `quartercar serve` with its own workers"
        );
    }
    let options = OpenOptions {
        listen: !args.no_listen,
    };
    let stop = shutdown_signal();
    let store = Store::open_with(&args.database, &options).await?;
    let config = PoolConfig {
        workers: args
            .concurrency
            .unwrap_or_else(|| PoolConfig::default().workers)
            .max(1),
        max_samples: args.max_samples,
        max_attempts: args.max_attempts,
        lease: Duration::from_secs(args.lease_seconds.max(1)),
        ..PoolConfig::default()
    };
    let (_jobs, mut workers) = Jobs::start(store.clone(), config)?;
    println!("working with {} workers", config.workers);
    stop.await;
    let drain = Duration::from_secs(args.drain_seconds.max(1));
    let started = Instant::now();
    workers.drain();
    let interrupt_at = started + drain - (drain / 4).min(Duration::from_secs(5));
    if tokio::time::timeout_at(interrupt_at.into(), workers.finished())
        .await
        .is_err()
    {
        workers.interrupt();
        if tokio::time::timeout_at((started + drain).into(), workers.finished())
            .await
            .is_err()
        {
            tracing::warn!("jobs still running at the deadline; they will run again");
        }
    }
    store.close().await;
    Ok(())
}
