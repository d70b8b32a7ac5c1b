//! Fit jobs: the track is read from the experiment run, the fit runs on a worker's
//! blocking thread, and the simulated run of the fitted model is stored with the result.

use super::worker::{Control, Failure, Inputs, Output, ProducedRun, simulate_checked};
use crate::analysis::fit_request::FitRequest;
use crate::analysis::identify::{
    FitError, FitOutcome, ModelChoice, Track, compare_models, fit_or_reuse,
};
use crate::model::modal::modal_table;
use crate::model::params::ParamsInput;
use crate::model::spec::SimulationRequest;
use crate::store::jobs::ClaimedJob;
use crate::store::{Store, StoreError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::ControlFlow;

/// Channels of an experiment run a fit reads.
pub const TRACK_CHANNELS: [&str; 3] = ["t", "z_s", "z_u"];

/// What a fit job stores as its spec: the request and the experiment run it reads.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FitJob {
    pub request: FitRequest,
    /// Internal sequence number of the experiment run.
    pub experiment_seq: i64,
    /// Name of the experiment run (for the fitted run's name).
    pub experiment_name: String,
}

/// The stored result of a fit.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct FitResult {
    pub experiment: String,
    pub channels: Vec<String>,
    /// The requested fit.
    pub fit: FitOutcome,
    /// Viscous against viscous + Coulomb on the same data (when `compare_models`).
    pub model_choice: Option<ModelChoice>,
    /// Id of the stored simulated run of the fitted model.
    pub fitted_run: String,
    /// Wall time of the whole job [s].
    pub seconds: f64,
}

/// The track of `channels` as slices, or why it cannot be used.
///
/// # Errors
/// A message when `t` or `z_s` is missing, lengths differ, or fewer than 3 samples.
pub fn track_of(channels: &BTreeMap<String, Vec<f64>>) -> Result<Track<'_>, String> {
    let (Some(t), Some(z_s)) = (channels.get("t"), channels.get("z_s")) else {
        return Err("the experiment has no t and z_s channels".into());
    };
    let z_u = channels.get("z_u").map(Vec::as_slice);
    if t.len() != z_s.len() || z_u.is_some_and(|z| z.len() != t.len()) || t.len() < 3 {
        return Err(
            "the experiment's channels have unequal lengths or fewer than 3 samples".into(),
        );
    }
    if t.windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        || t.iter().chain(z_s).any(|v| !v.is_finite())
    {
        return Err(
            "the experiment's track is not strictly increasing in time or not finite".into(),
        );
    }
    Ok(Track {
        t,
        z_s,
        z_u: z_u.filter(|z| z.iter().all(|v| v.is_finite())),
    })
}

/// Reads what a job needs before it computes: a fit's track; nothing for other kinds.
///
/// # Errors
/// Database errors (the job is then retried).
pub(super) async fn load_inputs(store: &Store, job: &ClaimedJob) -> Result<Inputs, StoreError> {
    if job.kind != "fit" {
        return Ok(Inputs::new());
    }
    let Ok(spec) = serde_json::from_str::<FitJob>(&job.spec) else {
        // Reported as the job's failure by `compute`.
        return Ok(Inputs::new());
    };
    store
        .get_channels(spec.experiment_seq, &TRACK_CHANNELS)
        .await
}

fn fit_failure(e: FitError) -> Failure {
    match e {
        FitError::Cancelled => Failure::Cancelled,
        other => Failure::Failed(other.to_string()),
    }
}

pub(super) fn compute(
    spec: &str,
    inputs: &Inputs,
    control: &Control<'_>,
) -> Result<Output, Failure> {
    let started = std::time::Instant::now();
    let job: FitJob = serde_json::from_str(spec)
        .map_err(|e| Failure::Failed(format!("stored fit unreadable: {e}")))?;
    let track = track_of(inputs).map_err(Failure::Failed)?;
    let spec = job
        .request
        .validate(&track)
        .map_err(|e| Failure::Failed(format!("stored fit invalid: {e}")))?;
    let report = |n: usize| control.report(0.95 * n as f64 / (n as f64 + 200.0));
    let comparison = if job.request.compare_models {
        Some(compare_models(track, &spec, &report).map_err(fit_failure)?)
    } else {
        None
    };
    let main = fit_or_reuse(track, &spec, comparison.as_ref(), &report).map_err(fit_failure)?;
    let choice = comparison.map(|c| c.choice);
    if control.report(0.99).is_break() {
        return Err(Failure::Cancelled);
    }
    let run = fitted_run(&job, &main, &track)?;
    let result = FitResult {
        experiment: job.request.experiment.clone(),
        channels: job.request.channels.clone(),
        fit: main,
        model_choice: choice,
        fitted_run: run.run_id.clone(),
        seconds: started.elapsed().as_secs_f64(),
    };
    let result_json = serde_json::to_string(&result)
        .map_err(|e| Failure::Failed(format!("cannot encode the result: {e}")))?;
    Ok(Output::Study {
        result_json,
        runs: vec![run],
    })
}

/// The simulated run of the fitted model on the track's mean frame rate, from release.
fn fitted_run(
    job: &FitJob,
    outcome: &FitOutcome,
    track: &Track<'_>,
) -> Result<ProducedRun, Failure> {
    let m = &outcome.fitted;
    let n = track.t.len();
    let rate = (n - 1) as f64 / (track.t[n - 1] - track.t[0]);
    let duration = (track.t[n - 1] - m.t0_s).max(2.0 / rate);
    let excitation = match &job.request.excitation {
        Some(e) => e.clone(),
        None => serde_json::json!({
            "kind": "release",
            "from_height_m": m.offset_m + m.z0_m,
            "rest_height_m": m.offset_m,
            "lift": job.request.lift,
        }),
    };
    let request = SimulationRequest {
        name: Some(
            format!("fit of {}", job.experiment_name)
                .chars()
                .take(200)
                .collect(),
        ),
        params: ParamsInput::from_parts(m.params, m.terms),
        excitation,
        initial: None,
        duration_s: duration,
        sample_rate_hz: rate,
        tags: BTreeMap::from([
            ("experiment".to_string(), job.request.experiment.clone()),
            ("source".to_string(), "fit".to_string()),
        ]),
        notes: Some(format!(
            "Simulated with the fitted parameters; t = 0 is the release at {:.4} s of the track.",
            m.t0_s
        )),
    };
    let sim = request
        .validate(usize::MAX)
        .map_err(|e| Failure::Failed(format!("the fitted model is not a valid simulation: {e}")))?;
    let series = simulate_checked(&sim, &mut |_| ControlFlow::Continue(()))?;
    let new = super::new_simulation(&sim).map_err(|e| Failure::Failed(e.to_string()))?;
    let analysis = serde_json::json!({
        "modal": modal_table(&sim.spec.params),
        "fit": {"t0_s": m.t0_s, "offset_m": m.offset_m, "offset_u_m": m.offset_u_m},
    });
    Ok(ProducedRun {
        run_id: crate::store::new_id(),
        new,
        series,
        analysis_json: analysis.to_string(),
    })
}
