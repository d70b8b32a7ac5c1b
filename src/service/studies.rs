//! Fits, sweeps and jobs: queueing a study (optionally waiting for it), reading it back,
//! following and cancelling any job.

use super::{Actor, Service, ServiceError, Submit, Waited};
use crate::access::Scope;
use crate::analysis::track_fit::track_of;
use crate::jobs::FitJob;
use crate::jobs::Submission;
use crate::model::validation::ValidationError;
use crate::store::{CancelOutcome, JobId, JobKind, RunId, RunKind, StoredJob, StudyFilter};
use crate::wire::fit::FitRequest;
use crate::wire::sweep::SweepRequest;

impl Service {
    async fn submit_study(
        &self,
        actor: &Actor,
        submission: Submission,
        how: &Submit,
    ) -> Result<Waited<StoredJob>, ServiceError> {
        let (submitted, finished) = self.queue(actor, submission, how).await?;
        Ok(Waited {
            value: self.store.get_job(&submitted.job_id).await?,
            finished,
        })
    }

    /// Queues a fit of the request's model to its experiment's track, after checking the
    /// request against that track.
    ///
    /// # Errors
    /// `invalid_parameters` at `/experiment` for an unknown or unusable experiment, or at
    /// the fields at fault; `queue_full`; `idempotency_key_reused`; storage errors.
    pub async fn fit(
        &self,
        actor: &Actor,
        request: FitRequest,
        how: &Submit,
    ) -> Result<Waited<StoredJob>, ServiceError> {
        let bad_experiment = |message: String| ValidationError::single("/experiment", message);
        let id = RunId::from_client(&request.experiment);
        let run = match self.run(actor, &id).await {
            Ok(run) => run,
            Err(ServiceError::NotFound { .. }) => {
                return Err(bad_experiment("no run with that id".into()).into());
            }
            Err(e) => return Err(e),
        };
        if run.kind() != RunKind::Experiment {
            return Err(bad_experiment(format!(
                "run {} is a {}, not an experiment",
                run.id,
                run.kind().name()
            ))
            .into());
        }
        let series = self.store.load_track(&run).await?;
        let track = track_of(&series).map_err(bad_experiment)?;
        request.validate(&track)?;
        let job = FitJob {
            request,
            experiment_name: run.meta.name,
            experiment_tags: run.meta.tags,
        };
        self.submit_study(actor, Submission::Fit(Box::new(job)), how)
            .await
    }

    /// Queues a sweep, after validating it under the server's sample limit.
    ///
    /// # Errors
    /// `invalid_parameters` at the fields at fault; `queue_full`; `idempotency_key_reused`; storage errors.
    pub async fn sweep(
        &self,
        actor: &Actor,
        request: SweepRequest,
        how: &Submit,
    ) -> Result<Waited<StoredJob>, ServiceError> {
        actor.home().map_err(ServiceError::denied("course"))?;
        request.clone().validate(self.limits.max_samples)?;
        self.submit_study(actor, Submission::Sweep(Box::new(request)), how)
            .await
    }

    /// A job of any kind.
    ///
    /// # Errors
    /// `not_found`; storage errors.
    pub async fn job(&self, actor: &Actor, id: &JobId) -> Result<StoredJob, ServiceError> {
        let job = self
            .store
            .get_job(id)
            .await
            .map_err(ServiceError::not_found("job"))?;
        actor
            .read(&job.owner)
            .map_err(ServiceError::denied("job"))?;
        Ok(job)
    }

    /// The fits or sweeps (`kind`) matching `filter`, newest first (a sweep without its
    /// table).
    ///
    /// # Errors
    /// Storage errors.
    pub async fn studies(
        &self,
        actor: &Actor,
        kind: JobKind,
        filter: &StudyFilter,
    ) -> Result<Vec<StoredJob>, ServiceError> {
        actor
            .require(Scope::RunsRead)
            .map_err(ServiceError::denied("job"))?;
        let filter = StudyFilter {
            visibility: actor.visibility(),
            ..filter.clone()
        };
        Ok(self.store.list_studies(kind, &filter).await?)
    }

    /// A fit or sweep by its id; `not_found` for a job of another kind.
    ///
    /// # Errors
    /// `not_found`; storage errors.
    pub async fn study(
        &self,
        actor: &Actor,
        kind: JobKind,
        id: &JobId,
    ) -> Result<StoredJob, ServiceError> {
        match self.job(actor, id).await {
            Ok(job) if job.kind == kind => Ok(job),
            Ok(_) | Err(ServiceError::NotFound { .. }) => Err(ServiceError::NotFound {
                what: kind.name(),
                id: None,
            }),
            Err(e) => Err(e),
        }
    }

    /// Cancels a job: at once when queued (`true`), at its next progress check when
    /// running (`false`). Returns the job after the request.
    ///
    /// # Errors
    /// `not_found`; `job_finished` for a job that has already finished.
    pub async fn cancel_job(
        &self,
        actor: &Actor,
        id: &JobId,
    ) -> Result<(StoredJob, bool), ServiceError> {
        let job = self.job(actor, id).await?;
        actor
            .change(&job.owner)
            .map_err(ServiceError::denied("job"))?;
        if let Some(course) = &job.owner.course {
            self.course_audit_entry(actor, course, "job_cancelled", Some(id.as_str()), None)
                .await;
        }
        let outcome = self
            .store
            .cancel_job(id)
            .await
            .map_err(ServiceError::not_found("job"))?;
        let job = self.job(actor, id).await?;
        match outcome {
            CancelOutcome::Cancelled => Ok((job, true)),
            CancelOutcome::Requested => Ok((job, false)),
            CancelOutcome::AlreadyFinished => Err(ServiceError::JobFinished { status: job.status }),
        }
    }
}

/// The table of a succeeded sweep's result, column by column in the result's order.
///
/// # Errors
/// `no_table` before the sweep succeeded.
pub fn sweep_table(job: &StoredJob) -> Result<Vec<(String, Vec<f64>)>, ServiceError> {
    let no_table = || ServiceError::NoTable { status: job.status };
    let result = job.result.as_ref().ok_or_else(no_table)?;
    let table = || -> Option<Vec<(String, Vec<f64>)>> {
        let names = result.get("columns")?.as_array()?;
        let table = result.get("table")?;
        names
            .iter()
            .map(|n| {
                let name = n.as_str()?;
                let values = table
                    .get(name)?
                    .as_array()?
                    .iter()
                    .map(|v| v.as_f64().unwrap_or(f64::NAN))
                    .collect();
                Some((name.to_string(), values))
            })
            .collect()
    };
    table().ok_or_else(|| ServiceError::Internal("a stored sweep result has no table".into()))
}
