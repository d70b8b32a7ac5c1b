//! Fit jobs: the experiment's track is read from its run, the fit runs on a worker's
//! computing thread, and the simulated run of the fitted model is stored with the result.

use super::failure::{Failure, Study};
use super::runner::{Control, Output, ProducedRun, off_runtime};
use super::simulation::simulate_checked;
use super::spec::FitJob;
use crate::analysis::identify::{FitOutcome, FitSpec, ModelChoice};
use crate::analysis::track_fit::{identify, track_of};
use crate::model::excitation::{Excitation, Release};
use crate::model::modal::modal_table;
use crate::model::series::MeasuredSeries;
use crate::model::spec::{MAX_NAME_CHARS, RunMeta, SimSpec, Simulation, sample_count};
use crate::store::{RunId, RunKind, Store, StoreError};
use serde::Serialize;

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
    pub fitted_run: RunId,
    /// Wall time of the whole job [s].
    pub seconds: f64,
}

/// A fit ready to compute: the job, the experiment's track and the validated spec.
pub(super) struct FitInput {
    job: FitJob,
    track: MeasuredSeries,
    spec: FitSpec,
}

/// Reads the experiment's track and validates the request against it (off the async
/// runtime: a request's road profile can be a million points).
///
/// # Errors
/// Storage faults (the job runs again later).
pub(super) async fn load(
    store: &Store,
    job: FitJob,
) -> Result<Result<FitInput, Failure>, StoreError> {
    let id = RunId::from_client(&job.request.experiment);
    let run = match store.get_run(&id).await {
        Ok(run) if run.kind() == RunKind::Experiment => run,
        Ok(_) | Err(StoreError::NotFound) => {
            return Ok(Err(Failure::Failed(
                "the experiment of this fit is no longer stored".into(),
            )));
        }
        Err(e) => return Err(e),
    };
    let track = store.load_track(&run).await?;
    Ok(off_runtime(move || {
        let spec = track_of(&track).map_err(Failure::Internal).and_then(|t| {
            job.request
                .validate(&t)
                .map_err(|e| Failure::Inapplicable(Study::Fit, e))
        })?;
        Ok(FitInput { job, track, spec })
    })
    .await)
}

pub(super) fn compute(input: &FitInput, control: &Control<'_>) -> Result<Output, Failure> {
    let started = std::time::Instant::now();
    let track = track_of(&input.track).map_err(Failure::Internal)?;
    let request = &input.job.request;
    let report = |n: usize| control.report(0.95 * n as f64 / (n as f64 + 200.0));
    let identified = identify(
        track,
        &input.spec,
        request.compare_models,
        control.meter,
        &report,
    )?;
    if control.report(0.99).is_break() {
        return Err(Failure::Cancelled);
    }
    let run = fitted_run(
        &input.job,
        &input.spec,
        &identified.fit,
        &input.track,
        control,
    )?;
    let result = FitResult {
        experiment: request.experiment.clone(),
        channels: request.channels.clone(),
        fit: identified.fit,
        model_choice: identified.model_choice,
        fitted_run: run.run_id.clone(),
        seconds: started.elapsed().as_secs_f64(),
    };
    let result_json = serde_json::to_string(&result)
        .map_err(|e| Failure::Internal(format!("cannot encode the result: {e}")))?;
    Ok(Output::Study {
        result_json,
        runs: vec![run],
    })
}

/// The simulated run of the fitted model on the track's mean frame rate, from release
/// (or under the fit's road excitation), tagged with the experiment it came from.
fn fitted_run(
    job: &FitJob,
    spec: &FitSpec,
    outcome: &FitOutcome,
    track: &MeasuredSeries,
    control: &Control<'_>,
) -> Result<ProducedRun, Failure> {
    let m = &outcome.fitted;
    let t = &track.t;
    let n = t.len();
    let rate = (n - 1) as f64 / (t[n - 1] - t[0]);
    let duration_s = (t[n - 1] - m.t0_s).max(2.0 / rate);
    let excitation = spec
        .excitation
        .clone()
        .unwrap_or(Excitation::Release(Release {
            from_height_m: Some(m.offset_m + m.z0_m),
            rest_height_m: Some(m.offset_m),
            displacement_m: None,
            lift: spec.lift,
        }));
    let n_samples = sample_count(duration_s, rate)
        .ok_or_else(|| Failure::Internal("the fitted run's grid is not representable".into()))?;
    let initial = excitation
        .initial_state(&m.params)
        .unwrap_or([0.0; crate::model::STATES]);
    // The experiment's own tags (its group, its load) carry over to the fitted run.
    let mut tags = job.experiment_tags.clone();
    tags.extend([
        ("experiment".to_string(), job.request.experiment.clone()),
        ("source".to_string(), "fit".to_string()),
    ]);
    let simulation = Simulation {
        meta: RunMeta {
            name: format!("fit of {}", job.experiment_name)
                .chars()
                .take(MAX_NAME_CHARS)
                .collect(),
            tags,
            notes: Some(format!(
                "Simulated with the fitted parameters; t = 0 is the release at {:.4} s of the track.",
                m.t0_s
            )),
        },
        spec: SimSpec {
            params: m.params,
            excitation,
            initial,
            duration_s,
            sample_rate_hz: rate,
            n_samples,
        },
        initial_input: None,
        terms: m.terms,
    };
    let series = simulate_checked(&simulation, control.meter, &mut |_| control.report(0.99))?;
    let analysis = serde_json::json!({
        "modal": modal_table(&simulation.spec.params),
        "fit": {"t0_s": m.t0_s, "offset_m": m.offset_m, "offset_u_m": m.offset_u_m},
    });
    Ok(ProducedRun {
        run_id: RunId::new(),
        simulation,
        series,
        analysis,
    })
}
