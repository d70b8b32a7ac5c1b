//! Simulating: a validated simulation becomes a queued job with its run, optionally
//! waited for.

use super::{Actor, Service, ServiceError, Submit, Waited};
use crate::jobs::Submission;
use crate::model::spec::Simulation;
use crate::store::StoredRun;

impl Service {
    /// Queues `sim` and waits for it as `how` says. Returns the run as stored after the
    /// wait.
    ///
    /// # Errors
    /// `queue_full`, `idempotency_key_reused` and storage errors.
    pub async fn simulate(
        &self,
        actor: &Actor,
        sim: Simulation,
        how: &Submit,
    ) -> Result<Waited<StoredRun>, ServiceError> {
        let (submitted, finished) = self
            .queue(actor, Submission::Simulation(Box::new(sim)), how)
            .await?;
        let run_id = submitted
            .run_id
            .ok_or_else(|| ServiceError::Internal("a simulation job without a run".into()))?;
        Ok(Waited {
            value: self.run(actor, &run_id).await?,
            finished,
        })
    }
}
