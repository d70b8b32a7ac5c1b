//! The `quartercar` command line: `serve`, `simulate`, `modal`, `sweep`, `fit`, `bench`.
//!
//! `sweep` and `fit` run the pure core in-process (no server) with progress bars on
//! standard error, for lab scripts that prefer a terminal.

use crate::analysis::fit_request::FitRequest;
use crate::analysis::identify::{compare_models, fit_or_reuse};
use crate::api::modal::ModalRequest;
use crate::app::{
    App, DEFAULT_MAX_UPLOAD_BYTES, DEFAULT_MAX_UPLOAD_ROWS, ServeConfig, shutdown_signal,
};
use crate::export::{Column, columns_csv, columns_json};
use crate::ingest::{LengthUnit, ParseOptions, TrackSelection, parse_tracker};
use crate::model::channels::Channel;
use crate::model::engine;
use crate::model::params::ParamsInput;
use crate::model::spec::{DEFAULT_MAX_SAMPLES, SimulationRequest};
use crate::model::sweep::{SweepRequest, run_sweep};
use crate::sim::fit_job::track_of;
use crate::wire::{JsonError, parse_json};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::ops::ControlFlow;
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
    let series = engine::simulate(&sim.spec, &sim.terms, &mut |_| ControlFlow::Continue(()))
        .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    let owned: Vec<(Channel, std::borrow::Cow<'_, [f64]>)> = Channel::of_run(&sim.terms)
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

fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {percent:>3}% eta {eta}",
    ) {
        bar.set_style(style);
    }
    bar.set_message(what.to_string());
    bar
}

fn sweep_file(
    spec: &PathBuf,
    format: OutputFormat,
    out: Option<&PathBuf>,
    threads: Option<usize>,
) -> anyhow::Result<()> {
    let request: SweepRequest = read_json(spec)?;
    let sweep = request
        .validate(DEFAULT_MAX_SAMPLES)
        .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    if !sweep.traces.is_empty() {
        eprintln!("quartercar: store_traces needs the server; ignored here");
    }
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let bar = progress_bar(1000, &format!("sweep of {} points", sweep.points));
    let table = run_sweep(&sweep, threads, &mut |f| {
        bar.set_position((f * 1000.0) as u64);
        ControlFlow::Continue(())
    })
    .ok_or_else(|| anyhow::anyhow!("the sweep was stopped"))?;
    bar.finish();
    let columns: Vec<Column<'_>> = table
        .columns
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    let text = match format {
        OutputFormat::Json => columns_json(&columns),
        OutputFormat::Csv => columns_csv(&columns),
    };
    write_output(out, &text)
}

/// Reads the track of a fit: a samples CSV when its first line is a header naming `t`
/// and `z_s`, a Tracker export otherwise (parsed as the upload parses it).
fn read_track(
    path: &PathBuf,
    options: &ParseOptions,
) -> anyhow::Result<std::collections::BTreeMap<String, Vec<f64>>> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    let first_line = bytes
        .split(|b| *b == b'\n')
        .map(|l| String::from_utf8_lossy(l).trim().to_string())
        .find(|l| !l.is_empty())
        .unwrap_or_default();
    let names: Vec<&str> = first_line.split(',').map(str::trim).collect();
    if names.contains(&"t") && names.contains(&"z_s") {
        return read_samples_csv(path, &String::from_utf8_lossy(&bytes));
    }
    // The parser's messages already name the line and column at fault.
    let parsed = parse_tracker(&bytes, options)
        .map_err(|e| anyhow::anyhow!("{}: {e} ({})", path.display(), e.code()))?;
    let mut channels = std::collections::BTreeMap::new();
    channels.insert("t".to_string(), parsed.t);
    channels.insert("z_s".to_string(), parsed.z_s);
    if let Some(z_u) = parsed.z_u {
        channels.insert("z_u".to_string(), z_u);
    }
    Ok(channels)
}

/// Reads a samples CSV: a header row naming the columns, then numbers.
fn read_samples_csv(
    path: &std::path::Path,
    text: &str,
) -> anyhow::Result<std::collections::BTreeMap<String, Vec<f64>>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| anyhow::anyhow!("{}: empty file", path.display()))?;
    let names: Vec<String> = header.split(',').map(|n| n.trim().to_string()).collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (i, line) in lines {
        for (c, cell) in line.split(',').enumerate().take(names.len()) {
            let v: f64 = cell.trim().parse().map_err(|_| {
                anyhow::anyhow!(
                    "{} line {}, column {}: not a number: {cell:?}",
                    path.display(),
                    i + 1,
                    c + 1
                )
            })?;
            columns[c].push(v);
        }
    }
    Ok(names.into_iter().zip(columns).collect())
}

fn fit_file(
    spec: &PathBuf,
    track: &PathBuf,
    options: &ParseOptions,
    json: bool,
    out: Option<&PathBuf>,
) -> anyhow::Result<()> {
    let request: FitRequest = read_json(spec)?;
    let channels = read_track(track, options)?;
    let track_data =
        track_of(&channels).map_err(|e| anyhow::anyhow!("{}: {e}", track.display()))?;
    let fit_spec = request
        .validate(&track_data)
        .map_err(|e| anyhow::anyhow!("{}: {e}", spec.display()))?;
    let started = std::time::Instant::now();
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_draw_target(indicatif::ProgressDrawTarget::stderr());
    let report = |n: usize| {
        spinner.set_message(format!("fitting: {n} model evaluations"));
        spinner.tick();
        ControlFlow::Continue(())
    };
    let comparison = if request.compare_models {
        Some(compare_models(track_data, &fit_spec, &report).map_err(|e| anyhow::anyhow!("{e}"))?)
    } else {
        None
    };
    let main = fit_or_reuse(track_data, &fit_spec, comparison.as_ref(), &report)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    spinner.finish_and_clear();
    let choice = comparison.map(|c| c.choice);
    let result = serde_json::json!({
        "fit": main, "model_choice": choice, "seconds": started.elapsed().as_secs_f64()
    });
    if let Some(path) = out {
        write_output(Some(path), &result.to_string())?;
    }
    if json {
        return write_output(None, &format!("{result}\n"));
    }
    println!("{:<10} {:>14} {:>14}", "parameter", "value", "std. error");
    for name in &main.names {
        let e = main.estimates[name];
        let se = e.std_error.map_or("—".to_string(), |s| format!("{s:.6}"));
        println!("{name:<10} {:>14.6} {:>14}", e.value, se);
    }
    println!(
        "RMS residual {:.3} mm → {:.3} mm; {} iterations, {} evaluations; {}",
        main.rms_before_m * 1e3,
        main.rms_after_m * 1e3,
        main.iterations,
        main.evaluations,
        main.stop_reason
    );
    if let Some(c) = choice {
        for k in &c.candidates {
            println!(
                "{:<16} RMS {:.3} mm  AIC {:.1}  BIC {:.1}",
                k.model,
                k.rms_m * 1e3,
                k.aic,
                k.bic
            );
        }
        println!("{}", c.verdict);
    }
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
        Command::Sweep {
            spec,
            format,
            out,
            threads,
        } => sweep_file(&spec, format, out.as_ref(), threads),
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
            fit_file(&spec, &track, &options, json, out.as_ref())
        }
        Command::Bench {
            json,
            threads,
            seconds,
        } => bench(json, threads, seconds),
    }
}
