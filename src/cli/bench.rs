//! `quartercar bench`: the engine and ingest benchmark cases, as a table or JSON.

use std::time::Duration;

/// Runs every case within `seconds` each.
pub(super) fn run(json: bool, threads: Option<usize>, seconds: f64) -> anyhow::Result<()> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let budget = Duration::from_secs_f64(seconds.clamp(0.01, 600.0));
    let mut cases = crate::bench::run_engine_cases(threads, budget);
    cases.extend(crate::bench::run_ingest_cases(budget));
    cases.extend(crate::bench::run_class_cases(budget));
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
