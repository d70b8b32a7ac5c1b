//! The `quartercar` binary: read `.env`, parse the command line and hand over to the
//! library.

use clap::Parser;

/// mimalloc keeps freed memory for reuse: fresh sample buffers then cost no page faults.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    // Settings from `.env` in the working directory (see `.env.example`), read while the
    // process has one thread, before the log filter and the flags: a variable already set
    // keeps its value, and a flag wins over both.
    match dotenvy::from_path(".env") {
        Ok(()) => {}
        Err(e) if e.not_found() => {}
        Err(e) => eprintln!("quartercar: .env not read: {e}"),
    }
    quartercar::telemetry::init();
    let cli = quartercar::cli::Cli::parse();
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(runtime) => runtime,
        Err(e) => {
            eprintln!("quartercar: cannot start the async runtime: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    let code = runtime.block_on(run(cli));
    // A blocking task still running (a plot, an upload's parsing) must not hold the
    // process: dropping the runtime would wait for its thread without end. (A job's
    // computation is on a thread of its own, which the exit ends.)
    runtime.shutdown_timeout(EXIT_WITHIN);
    code
}

/// Longest the process waits, after the server stopped, for blocking threads to end.
const EXIT_WITHIN: std::time::Duration = std::time::Duration::from_secs(1);

async fn run(cli: quartercar::cli::Cli) -> std::process::ExitCode {
    match quartercar::cli::run(cli).await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quartercar: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
