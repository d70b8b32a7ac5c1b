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
    run(cli)
}

#[tokio::main]
async fn run(cli: quartercar::cli::Cli) -> std::process::ExitCode {
    match quartercar::cli::run(cli).await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quartercar: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
