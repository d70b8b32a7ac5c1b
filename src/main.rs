//! The `quartercar` binary: parse the command line and hand over to the library.

use clap::Parser;

/// mimalloc keeps freed memory for reuse: fresh sample buffers then cost no page faults.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[tokio::main]
async fn main() -> std::process::ExitCode {
    quartercar::telemetry::init();
    let cli = quartercar::cli::Cli::parse();
    match quartercar::cli::run(cli).await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quartercar: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
