//! The `quartercar` command line: `serve`, `simulate`, `modal`, `bench`.

use crate::api::modal::ModalRequest;
use crate::app::{
    App, DEFAULT_MAX_UPLOAD_BYTES, DEFAULT_MAX_UPLOAD_ROWS, ServeConfig, shutdown_signal,
};
use crate::export::{Column, columns_csv, columns_json};
use crate::model::channels::Channel;
use crate::model::linear::simulate_all;
use crate::model::params::ParamsInput;
use crate::model::spec::{DEFAULT_MAX_SAMPLES, SimulationRequest};
use crate::wire::{JsonError, parse_json};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::PathBuf;
use std::time::Duration;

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
    },
    /// Check a running server's /healthz (exit status 0 when healthy), for container
    /// health checks on images without curl.
    Health {
        /// The health URL.
        #[arg(long, default_value = "http://127.0.0.1:8080/healthz")]
        url: String,
    },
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

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum OutputFormat {
    Csv,
    Json,
}

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on (port 0 picks a free port).
    #[arg(long, env = "QUARTERCAR_BIND", default_value = "127.0.0.1:8080")]
    pub bind: String,
    /// SQLite file path or sqlite:// URL; the file and its folder are created.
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
}

impl ServeArgs {
    #[must_use]
    pub fn config(&self) -> ServeConfig {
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
        c
    }
}

fn read_json<T: serde::de::DeserializeOwned>(path: &PathBuf) -> anyhow::Result<T> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    parse_json(&bytes).map_err(|e| match e {
        JsonError::Syntax { .. } => anyhow::anyhow!("{}: {e}", path.display()),
        JsonError::Data { .. } => anyhow::anyhow!("{}: invalid field {e}", path.display()),
    })
}

fn write_output(out: Option<&PathBuf>, text: &str) -> anyhow::Result<()> {
    match out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display())),
        None => {
            std::io::stdout().write_all(text.as_bytes())?;
            Ok(())
        }
    }
}

fn simulate_file(
    spec: &PathBuf,
    format: OutputFormat,
    out: Option<&PathBuf>,
) -> anyhow::Result<()> {
    let request: SimulationRequest = read_json(spec)?;
    let sim = request
        .validate(DEFAULT_MAX_SAMPLES)
        .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    let series = simulate_all(&sim.spec);
    let owned: Vec<(Channel, std::borrow::Cow<'_, [f64]>)> = Channel::ALL
        .iter()
        .map(|c| (*c, series.channel(*c)))
        .collect();
    let columns: Vec<Column<'_>> = owned.iter().map(|(c, v)| (c.name(), v.as_ref())).collect();
    let text = match format {
        OutputFormat::Json => columns_json(&columns),
        OutputFormat::Csv => columns_csv(&columns),
    };
    write_output(out, &text)
}

fn modal_file(path: &PathBuf) -> anyhow::Result<()> {
    let request: ModalRequest = match read_json(path) {
        Ok(r) => r,
        Err(first) => match read_json::<ParamsInput>(path) {
            Ok(params) => ModalRequest {
                params,
                f_min_hz: None,
                f_max_hz: None,
                points: None,
            },
            Err(_) => return Err(first),
        },
    };
    let response = request
        .evaluate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let m = &response.modal;
    println!("mode       f_undamped_hz  f_natural_hz  f_damped_hz  damping_ratio");
    for (name, mode) in [("body", m.body), ("wheel_hop", m.wheel_hop)] {
        println!(
            "{name:<10} {:>13.4} {:>13.4} {:>12.4} {:>14.4}",
            mode.f_undamped_hz, mode.f_natural_hz, mode.f_damped_hz, mode.damping_ratio
        );
    }
    let peak = response.frequency_response.z_s_peak;
    println!("peak |z_s/z_r| = {:.4} at {:.4} Hz", peak.mag, peak.f_hz);
    Ok(())
}

fn bench(json: bool, threads: Option<usize>, seconds: f64) -> anyhow::Result<()> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let budget = Duration::from_secs_f64(seconds.clamp(0.01, 600.0));
    let mut cases = crate::bench::run_engine_cases(threads, budget);
    cases.extend(crate::bench::run_ingest_cases(budget));
    if json {
        println!("{}", serde_json::json!({ "cases": cases }));
    } else {
        println!(
            "{:<22} {:>12} {:>12} {:>14}",
            "case", "samples", "seconds", "samples/s"
        );
        for c in &cases {
            println!(
                "{:<22} {:>12} {:>12.6} {:>14.3e}",
                c.name, c.samples, c.seconds, c.samples_per_s
            );
        }
    }
    Ok(())
}

/// A plain HTTP/1.1 GET of `url` (http only); succeeds on a 200 answer.
async fn check_health(url: &str) -> anyhow::Result<()> {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| anyhow::anyhow!("only http:// URLs are supported: {url}"))?;
    let (host, path) = rest
        .split_once('/')
        .map_or((rest, "/".to_string()), |(h, p)| (h, format!("/{p}")));
    let mut stream =
        tokio::time::timeout(Duration::from_secs(5), tokio::net::TcpStream::connect(host))
            .await
            .map_err(|_| anyhow::anyhow!("timed out connecting to {host}"))??;
    let request = format!("GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await?;
    let mut answer = Vec::new();
    tokio::time::timeout(Duration::from_secs(5), stream.read_to_end(&mut answer))
        .await
        .map_err(|_| anyhow::anyhow!("timed out waiting for {url}"))??;
    let answer = String::from_utf8_lossy(&answer);
    let status_line = answer.lines().next().unwrap_or("");
    if status_line.split_whitespace().nth(1) == Some("200") {
        println!("healthy");
        Ok(())
    } else {
        Err(anyhow::anyhow!("unhealthy: {status_line}"))
    }
}

/// Runs the parsed command.
///
/// # Errors
/// Whatever stopped the command, with context for the user.
pub async fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Serve(args) => {
            let app = App::build(&args.config()).await?;
            println!("listening on http://{}", app.addr);
            std::io::stdout().flush()?;
            app.run(shutdown_signal()).await?;
            Ok(())
        }
        Command::Simulate { spec, format, out } => simulate_file(&spec, format, out.as_ref()),
        Command::Modal { params } => modal_file(&params),
        Command::Health { url } => check_health(&url).await,
        Command::Bench {
            json,
            threads,
            seconds,
        } => bench(json, threads, seconds),
    }
}
