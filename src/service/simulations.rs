//! Simulating: a validated simulation becomes a queued job with its run, optionally
//! waited for.

use super::{Actor, Service, ServiceError, Waited};
use crate::jobs::Submission;
use crate::model::spec::Simulation;
use crate::store::StoredRun;
use std::time::Duration;

impl Service {
    /// Queues `sim` and, with `wait`, waits up to that long for it to finish. Returns the
    /// run as stored after the wait.
    ///
    /// # Errors
    /// `queue_full` and storage errors.
    pub async fn simulate(
        &self,
        actor: &Actor,
        sim: Simulation,
        wait: Option<Duration>,
    ) -> Result<Waited<StoredRun>, ServiceError> {
        let owner = actor.home().map_err(ServiceError::denied("course"))?;
        let mut submitted = self
            .jobs
            .submit(
                Submission::Simulation(Box::new(sim)),
                &owner,
                wait.is_some(),
            )
            .await?;
        let finished = match wait {
            Some(w) => submitted.wait(w).await,
            None => false,
        };
        let run_id = submitted
            .run_id
            .ok_or_else(|| ServiceError::Internal("a simulation job without a run".into()))?;
        Ok(Waited {
            value: self.run(actor, &run_id).await?,
            finished,
        })
    }
}
