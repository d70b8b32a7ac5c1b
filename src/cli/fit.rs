//! `quartercar fit FIT.json --track TRACK`: parameter identification (the body of
//! `POST /api/v1/fits`, its `experiment` ignored) of a Tracker export or a samples CSV,
//! read by the same reader as uploads; prints the estimates or the whole result as JSON.

use super::output::{read_json, write_output};
use crate::analysis::track_fit::{identify, track_of};
use crate::ingest::{ParseOptions, read_track};
use crate::model::budget::{Budget, Meter};
use crate::model::series::MeasuredSeries;
use crate::wire::fit::FitRequest;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

pub(super) fn run(
    spec: &Path,
    track: &PathBuf,
    options: &ParseOptions,
    json: bool,
    out: Option<&PathBuf>,
) -> anyhow::Result<()> {
    let request: FitRequest = read_json(spec)?;
    let bytes = std::fs::read(track)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", track.display()))?;
    // The reader's messages already name the line and column at fault.
    let columns = read_track(&bytes, options)
        .map_err(|e| anyhow::anyhow!("{}: {e} ({})", track.display(), e.code()))?;
    let series = MeasuredSeries {
        t: columns.t,
        z_s: columns.z_s,
        z_u: columns.z_u,
    };
    let track_data = track_of(&series).map_err(|e| anyhow::anyhow!("{}: {e}", track.display()))?;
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
    let meter = Meter::new(Budget::default());
    let identified = identify(
        track_data,
        &fit_spec,
        request.compare_models,
        &meter,
        &report,
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    spinner.finish_and_clear();
    let (main, choice) = (&identified.fit, &identified.model_choice);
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
