//! `quartercar bench`: the engine and ingest benchmark cases, as a table or JSON, with the
//! processor they ran on and the engine against a reference loop (see [`crate::bench::Cpu`]).

use std::time::Duration;

/// Runs every case within `seconds` each.
pub(super) fn run(json: bool, threads: Option<usize>, seconds: f64) -> anyhow::Result<()> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let budget = Duration::from_secs_f64(seconds.clamp(0.01, 600.0));
    let cpu = crate::bench::Cpu::detect();
    let mut cases = crate::bench::run_engine_cases(threads, budget);
    let (reference, ratios) = crate::bench::run_reference_cases(budget);
    cases.extend(reference);
    cases.extend(crate::bench::run_ingest_cases(budget));
    cases.extend(crate::bench::run_class_cases(budget));
    if json {
        println!(
            "{}",
            serde_json::json!({ "cpu": cpu, "cases": cases, "engine_vs_reference": ratios })
        );
    } else {
        println!("cpu: {} ({} threads)", cpu.model_name, cpu.threads);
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
        for r in &ratios {
            println!(
                "{}: its propagation is {:.2}× the reference loop of the same update, the \
                 whole simulation {:.2}×",
                r.case, r.propagation_ratio, r.ratio
            );
        }
    }
    Ok(())
}
