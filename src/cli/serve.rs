//! `quartercar serve`: the server, configured by flags or `QUARTERCAR_*` variables.

use crate::api::auth::SessionConfig;
use crate::api::hosts::{AllowedHosts, BadHost};
use crate::app::{
    App, DEFAULT_DRAIN, DEFAULT_MAX_UPLOAD_BYTES, DEFAULT_MAX_UPLOAD_ROWS, ServeConfig,
    shutdown_signal,
};
use crate::jobs::{DEFAULT_CHUNK_WORK, DEFAULT_MAX_JOB_TIME};
use crate::model::budget::Budget;
use crate::model::spec::DEFAULT_MAX_SAMPLES;
use crate::server::{
    ConnectionLimits, DEFAULT_BODY_TIMEOUT, DEFAULT_HEADER_TIMEOUT, DEFAULT_IDLE_TIMEOUT,
    DEFAULT_MAX_CONNECTIONS, DEFAULT_MAX_HEADER_BYTES, MIN_HEADER_BYTES,
};
use std::io::Write;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on (port 0 picks a free port).
    #[arg(long, env = "QUARTERCAR_BIND", default_value = "127.0.0.1:8080")]
    pub bind: String,
    /// SQLite file path or sqlite:// URL (the file and its folder are created), or a
    /// postgres:// URL of a PostgreSQL database several processes share.
    #[arg(long, env = "QUARTERCAR_DATABASE", default_value = "./quartercar.db")]
    pub database: String,
    /// Simulation workers (default: number of cores; 0 queues jobs without running them).
    #[arg(long, env = "QUARTERCAR_WORKERS")]
    pub workers: Option<usize>,
    /// Most jobs waiting before submissions are refused with 429.
    #[arg(long, env = "QUARTERCAR_QUEUE_CAPACITY", default_value_t = 10_000)]
    pub queue_capacity: usize,
    /// Most samples per simulated run.
    #[arg(long, env = "QUARTERCAR_MAX_SAMPLES", default_value_t = DEFAULT_MAX_SAMPLES)]
    pub max_samples: usize,
    /// Largest JSON request body, in bytes.
    #[arg(long, env = "QUARTERCAR_MAX_BODY_BYTES", default_value_t = 32 << 20)]
    pub max_body_bytes: usize,
    /// Largest uploaded Tracker file, in bytes (larger uploads get 413).
    #[arg(long, env = "QUARTERCAR_MAX_UPLOAD_BYTES", default_value_t = DEFAULT_MAX_UPLOAD_BYTES)]
    pub max_upload_bytes: usize,
    /// Most data rows in an uploaded Tracker file (more get 413).
    #[arg(long, env = "QUARTERCAR_MAX_UPLOAD_ROWS", default_value_t = DEFAULT_MAX_UPLOAD_ROWS)]
    pub max_upload_rows: usize,
    /// The pages are reached over HTTPS (a TLS proxy in front): the session cookie is
    /// `Secure` and named `__Host-qc_session`.
    #[arg(long, env = "QUARTERCAR_HTTPS")]
    pub https: bool,
    /// Minutes without use after which a page session ends.
    #[arg(long, env = "QUARTERCAR_SESSION_IDLE_MINUTES", default_value_t = 120)]
    pub session_idle_minutes: u64,
    /// Hours after sign-in at which a page session ends, however used.
    #[arg(long, env = "QUARTERCAR_SESSION_HOURS", default_value_t = 12)]
    pub session_hours: u64,
    /// Host names the server answers to besides localhost and IP addresses (comma
    /// separated, e.g. `lab-server,lab-server.local`; `*` for any): other `Host` headers
    /// get 421, a defence against DNS rebinding.
    #[arg(long, env = "QUARTERCAR_ALLOWED_HOSTS", value_delimiter = ',')]
    pub allowed_hosts: Vec<String>,
    /// Most connections served at once; further clients wait to be accepted.
    #[arg(long, env = "QUARTERCAR_MAX_CONNECTIONS", default_value_t = DEFAULT_MAX_CONNECTIONS)]
    pub max_connections: usize,
    /// Seconds a client has to send a request's line and headers, from its first byte
    /// (then 408).
    #[arg(long, env = "QUARTERCAR_HEADER_TIMEOUT_SECONDS", default_value_t = DEFAULT_HEADER_TIMEOUT.as_secs())]
    pub header_timeout_seconds: u64,
    /// Longest pause, in seconds, between two pieces of a request body (then 408).
    #[arg(long, env = "QUARTERCAR_BODY_TIMEOUT_SECONDS", default_value_t = DEFAULT_BODY_TIMEOUT.as_secs())]
    pub body_timeout_seconds: u64,
    /// Seconds a kept-alive connection may wait for its next request before it is closed.
    #[arg(long, env = "QUARTERCAR_IDLE_TIMEOUT_SECONDS", default_value_t = DEFAULT_IDLE_TIMEOUT.as_secs())]
    pub idle_timeout_seconds: u64,
    /// Largest request line and headers, in bytes (a longer line gets 414, longer
    /// headers 431).
    #[arg(long, env = "QUARTERCAR_MAX_HEADER_BYTES", default_value_t = DEFAULT_MAX_HEADER_BYTES)]
    pub max_header_bytes: usize,
    /// Most integrator steps one job may take over all its simulations (then it fails
    /// with `budget_exceeded`).
    #[arg(long, env = "QUARTERCAR_JOB_MAX_STEPS", default_value_t = Budget::default().steps)]
    pub job_max_steps: u64,
    /// Most model evaluations of one fit job.
    #[arg(long, env = "QUARTERCAR_JOB_MAX_EVALUATIONS", default_value_t = Budget::default().evaluations)]
    pub job_max_evaluations: u64,
    /// Most memory the sample buffers of one job may hold at once, in MiB.
    #[arg(long, env = "QUARTERCAR_JOB_MAX_MEMORY_MIB", default_value_t = Budget::default().memory_bytes >> 20)]
    pub job_max_memory_mib: u64,
    /// Longest wall time of one job's computation, in seconds.
    #[arg(long, env = "QUARTERCAR_JOB_MAX_SECONDS", default_value_t = DEFAULT_MAX_JOB_TIME.as_secs())]
    pub job_max_seconds: u64,
    /// Seconds the server takes at most to stop after SIGTERM or Ctrl-C: requests and
    /// running jobs may finish until a grace before (a quarter, at most 5 s); then open
    /// connections are closed and running jobs stopped and queued again for the next
    /// start.
    #[arg(long, env = "QUARTERCAR_DRAIN_SECONDS", default_value_t = DEFAULT_DRAIN.as_secs())]
    pub drain_seconds: u64,
    /// Seconds a job claimed by a worker stays its own without a heartbeat (renewed
    /// while it computes); a job whose worker died is queued again after its lease.
    #[arg(long, env = "QUARTERCAR_LEASE_SECONDS", default_value_t = 30)]
    pub lease_seconds: u64,
    /// PostgreSQL: poll the queue every second instead of hearing its notifications
    /// (`LISTEN`); for connection poolers in transaction mode, which do not pass
    /// `LISTEN` on.
    #[arg(long, env = "QUARTERCAR_NO_LISTEN")]
    pub no_listen: bool,
    /// Most work of one job of a sweep, in point-samples (points × samples per run; points
    /// for modal metrics only): a larger sweep is queued as chunks that any worker of any
    /// process may take, and its result is assembled when the last chunk is stored.
    #[arg(long, env = "QUARTERCAR_SWEEP_CHUNK_WORK", default_value_t = DEFAULT_CHUNK_WORK)]
    pub sweep_chunk_work: u64,
}

impl ServeArgs {
    /// The server's configuration from the flags.
    ///
    /// # Errors
    /// An `--allowed-hosts` entry that is not a host name.
    pub fn config(&self) -> Result<ServeConfig, BadHost> {
        let mut c = ServeConfig::for_database(&self.database);
        c.bind.clone_from(&self.bind);
        if let Some(w) = self.workers {
            c.workers = w;
        }
        c.queue_capacity = self.queue_capacity;
        c.max_samples = self.max_samples;
        c.max_body_bytes = self.max_body_bytes;
        c.max_upload_bytes = self.max_upload_bytes;
        c.max_upload_rows = self.max_upload_rows;
        c.sessions = SessionConfig {
            idle: Duration::from_secs(self.session_idle_minutes.max(1) * 60),
            absolute: Duration::from_secs(self.session_hours.max(1) * 3600),
            secure: self.https,
        };
        c.allowed_hosts = AllowedHosts::new(&self.allowed_hosts)?;
        c.connections = ConnectionLimits {
            max_connections: self.max_connections.max(1),
            header_timeout: seconds(self.header_timeout_seconds),
            body_timeout: seconds(self.body_timeout_seconds),
            idle_timeout: seconds(self.idle_timeout_seconds),
            max_header_bytes: self.max_header_bytes.max(MIN_HEADER_BYTES),
        };
        c.drain = seconds(self.drain_seconds);
        c.job_budget = Budget {
            steps: self.job_max_steps,
            evaluations: self.job_max_evaluations,
            memory_bytes: self.job_max_memory_mib.saturating_mul(1 << 20),
        };
        c.max_job_time = seconds(self.job_max_seconds);
        c.lease = seconds(self.lease_seconds);
        c.store.listen = !self.no_listen;
        c.sweep_chunk_work = self.sweep_chunk_work.max(1);
        Ok(c)
    }
}

/// A duration of whole seconds, at least one.
fn seconds(s: u64) -> Duration {
    Duration::from_secs(s.max(1))
}

/// Builds the server, says where it listens, and serves until Ctrl-C or SIGTERM.
pub(super) async fn run(args: &ServeArgs) -> anyhow::Result<()> {
    // Listening from the start: a signal during the start stops the server once it runs.
    let stop = shutdown_signal();
    let app = App::build(&args.config()?).await?;
    println!("listening on http://{}", app.addr);
    std::io::stdout().flush()?;
    app.run(stop).await?;
    Ok(())
}
