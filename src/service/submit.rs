//! Submitting a job: queueing it for the caller, under their `Idempotency-Key` when they
//! sent one, and waiting for it when asked to.

use super::{Actor, Service, ServiceError};
use crate::jobs::{Submission, Submitted};
use crate::store::SubmissionKey;
use sha2::{Digest, Sha256};
use std::time::Duration;

/// How a job is submitted.
#[derive(Debug, Clone, Default)]
pub struct Submit {
    /// How long to wait for it to finish (`?wait=`).
    pub wait: Option<Duration>,
    /// The caller's key for retrying this submission, if they sent one.
    pub retry: Option<Retry>,
}

/// A submission's `Idempotency-Key` and the fingerprint of its request (any text that is
/// equal for equal requests and differs otherwise; a digest, say).
#[derive(Debug, Clone)]
pub struct Retry {
    pub key: String,
    pub request: String,
}

impl Retry {
    /// The retry under `key` of a request to `route` whose content is `request`: its
    /// fingerprint is the SHA-256 of the route and the request as the server read it (so
    /// equal requests written differently are one request). `None` when `request` does
    /// not serialise (a request the server has read always does).
    pub fn of(key: String, route: &str, request: &impl serde::Serialize) -> Option<Self> {
        let mut digest = Sha256::new();
        digest.update(route.as_bytes());
        digest.update(b"\n");
        // Written into the digest as it is serialised, never held whole.
        serde_json::to_writer(&mut digest, request).ok()?;
        let request = format!("{:x}", digest.finalize());
        Some(Self { key, request })
    }

    /// The key as the store keeps it: scoped to `actor` (another caller's equal key names
    /// something else), with the request's fingerprint.
    pub(super) fn scoped(&self, actor: &Actor) -> SubmissionKey {
        let scoped = format!("{}\n{}", actor.principal(), self.key);
        SubmissionKey {
            key: format!("{:x}", Sha256::digest(scoped.as_bytes())),
            request: self.request.clone(),
        }
    }
}

impl Service {
    /// Queues `submission` for `actor` (or finds the job their key queued before) and
    /// waits for it as `how` says; returns the job and whether it finished in the wait.
    ///
    /// # Errors
    /// `forbidden` for a caller with no course to work in; `queue_full`,
    /// `idempotency_key_reused` and storage errors.
    pub(super) async fn queue(
        &self,
        actor: &Actor,
        submission: Submission,
        how: &Submit,
    ) -> Result<(Submitted, bool), ServiceError> {
        let owner = actor.home().map_err(ServiceError::denied("course"))?;
        let key = how.retry.as_ref().map(|retry| retry.scoped(actor));
        let mut submitted = self
            .jobs
            .submit(submission, &owner, how.wait.is_some(), key)
            .await?;
        let finished = match how.wait {
            Some(w) => submitted.wait(w).await,
            None => false,
        };
        Ok((submitted, finished))
    }
}
