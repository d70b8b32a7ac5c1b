//! The `quartercar` command line: `serve`, `worker`, `simulate`, `modal`, `sweep`, `fit`,
//! `bench`, `health`, `db`, `admin`, one file per command.
//!
//! Every command but `serve` and `health` runs the core in-process (no server) through the
//! same use cases and readers the API uses, with progress bars on standard error for
//! lab scripts that prefer a terminal.

mod admin;
mod bench;
mod db;
mod fit;
mod health;
mod modal;
mod output;
mod roster;
mod serve;
mod simulate;
mod sweep;
mod worker;

pub use modal::ModalFormat;
pub use output::OutputFormat;
pub use serve::ServeArgs;
pub use worker::WorkerArgs;

use crate::ingest::{LengthUnit, ParseOptions, TrackSelection};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "quartercar",
    version,
    about = "Quarter-car bench results server and simulator"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the server.
    Serve(ServeArgs),
    /// Run job workers without HTTP, on a PostgreSQL database servers share.
    Worker(WorkerArgs),
    /// Simulate a spec file (the body of POST /api/v1/simulations) without a server.
    Simulate {
        /// The spec, JSON.
        spec: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value_t = OutputFormat::Csv)]
        format: OutputFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print the modal table and frequency response of a parameter file.
    Modal {
        /// `{"m_s": …}` or the body of POST /api/v1/modal.
        params: PathBuf,
        /// `table`: the modes and the response's peak; `csv`: the whole frequency
        /// response (f_hz, magnitude and phase of z_s/z_r, z_u/z_r, travel/z_r); `json`:
        /// the answer of POST /api/v1/modal.
        #[arg(long, value_enum, default_value_t = ModalFormat::Table)]
        format: ModalFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Check a running server's /healthz (exit status 0 when healthy), for container
    /// health checks on images without curl.
    Health {
        /// The health URL.
        #[arg(long, default_value = "http://127.0.0.1:8080/healthz")]
        url: String,
    },
    /// Run a sweep spec file (the body of POST /api/v1/sweeps) without a server; prints
    /// the table, one row per grid point.
    Sweep {
        /// The spec, JSON.
        spec: PathBuf,
        /// Output format of the table.
        #[arg(long, value_enum, default_value_t = OutputFormat::Csv)]
        format: OutputFormat,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Fit the model to a track without a server: SPEC is the body of POST /api/v1/fits
    /// (its `experiment` is ignored), TRACK a Tracker export (any variant the upload
    /// reads), or a CSV whose header names `t`, `z_s` and optionally `z_u` (a run's
    /// samples CSV).
    Fit {
        /// The fit, JSON.
        spec: PathBuf,
        /// The track: a Tracker export, or a samples CSV.
        #[arg(long)]
        track: PathBuf,
        /// Tracker export: the frame rate, when its times are not to be trusted [1/s].
        #[arg(long)]
        fps: Option<f64>,
        /// Tracker export: the length unit of columns whose header names none.
        #[arg(long, value_enum, default_value_t = TrackUnit::M)]
        units: TrackUnit,
        /// Tracker export: the sprung mass's track (default: decided from the names).
        #[arg(long)]
        sprung: Option<String>,
        /// Tracker export: the unsprung mass's track.
        #[arg(long)]
        unsprung: Option<String>,
        /// Print the full result as JSON instead of the summary.
        #[arg(long)]
        json: bool,
        /// Also write the full result as JSON here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Back up or check the database file.
    Db(db::DbArgs),
    /// Courses, people, set-password links and API tokens of a class.
    Admin(admin::AdminArgs),
    /// Run the engine benchmarks.
    Bench {
        /// Print `{"cases": [...]}` as JSON.
        #[arg(long)]
        json: bool,
        /// Threads for the sweep case (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Time budget per case [s].
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
    },
}

/// Length unit of a Tracker export's unlabelled columns.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TrackUnit {
    M,
    Cm,
    Mm,
}

impl From<TrackUnit> for LengthUnit {
    fn from(unit: TrackUnit) -> Self {
        match unit {
            TrackUnit::M => Self::M,
            TrackUnit::Cm => Self::Cm,
            TrackUnit::Mm => Self::Mm,
        }
    }
}

/// Runs the parsed command.
///
/// The future is boxed here, so its code (the whole server's, awaited within it) is
/// compiled once, in this crate: a caller awaiting an unboxed one compiles it again.
///
/// # Errors
/// Whatever stopped the command, with context for the user.
pub fn run(cli: Cli) -> std::pin::Pin<Box<dyn Future<Output = anyhow::Result<()>>>> {
    Box::pin(run_command(cli))
}

async fn run_command(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Serve(args) => serve::run(&args).await,
        Command::Worker(args) => worker::run(&args).await,
        Command::Simulate { spec, format, out } => simulate::run(&spec, format, out.as_ref()),
        Command::Modal {
            params,
            format,
            out,
        } => modal::run(&params, format, out.as_ref()),
        Command::Health { url } => health::run(&url).await,
        Command::Sweep {
            spec,
            format,
            out,
            threads,
        } => sweep::run(&spec, format, out.as_ref(), threads),
        Command::Fit {
            spec,
            track,
            fps,
            units,
            sprung,
            unsprung,
            json,
            out,
        } => {
            let options = ParseOptions {
                fps,
                default_length_unit: units.into(),
                tracks: TrackSelection { sprung, unsprung },
                ..ParseOptions::default()
            };
            fit::run(&spec, &track, &options, json, out.as_ref())
        }
        Command::Bench {
            json,
            threads,
            seconds,
        } => bench::run(json, threads, seconds),
        Command::Db(args) => db::run(&args).await,
        Command::Admin(args) => admin::run(&args).await,
    }
}
