//! The use cases: what a lab script, a page or the command line can ask of the server,
//! each a function of domain values and the acting [`Actor`], returning domain results or
//! a [`ServiceError`]. HTTP handlers and the CLI call these and nothing below them.
//!
//! CPU work (parsing an upload, a comparison, a plot) runs here on blocking threads; jobs
//! are handed to [`crate::jobs`]; every query goes through [`crate::store`].

pub mod accounts;
pub mod aggregates;
pub mod class;
pub mod compare;
pub mod courses;
mod error;
pub mod experiments;
mod identity;
pub mod model;
pub mod plots;
pub mod runs;
pub mod simulations;
pub mod spectrum;
pub mod storage;
pub mod studies;
mod submit;
pub mod token_cache;

pub use crate::access::Actor;
pub use error::ServiceError;
pub use identity::IdentityError;
pub use submit::{Retry, Submit};

use crate::ingest::Limits;
use crate::jobs::Jobs;
use crate::store::Store;
use std::sync::Arc;

/// Limits the use cases enforce.
#[derive(Debug, Clone)]
pub struct ServiceLimits {
    /// Most samples one simulated run may have.
    pub max_samples: usize,
    /// Largest uploaded Tracker file [bytes] and most data rows in it.
    pub upload: Limits,
}

/// The use cases over one store and job queue, cheap to clone.
#[derive(Clone)]
pub struct Service {
    store: Store,
    jobs: Jobs,
    limits: Arc<ServiceLimits>,
    tokens: Arc<token_cache::TokenCache>,
    storage: Arc<storage::StorageHealth>,
}

/// A result and whether it waited to a finished job (`?wait=`).
pub struct Waited<T> {
    pub value: T,
    pub finished: bool,
}

impl Service {
    #[must_use]
    pub fn new(store: Store, jobs: Jobs, limits: ServiceLimits) -> Self {
        Self {
            store,
            jobs,
            limits: Arc::new(limits),
            tokens: Arc::default(),
            storage: Arc::default(),
        }
    }

    /// Whether writes currently find the storage full.
    #[must_use]
    pub fn storage(&self) -> &storage::StorageHealth {
        &self.storage
    }

    /// The store, for the authentication layer's mode check.
    #[must_use]
    pub fn store(&self) -> &Store {
        &self.store
    }

    #[must_use]
    pub fn limits(&self) -> &ServiceLimits {
        &self.limits
    }

    /// Checks that the database answers; returns the number of queued jobs.
    ///
    /// # Errors
    /// When the database does not answer.
    pub async fn queue_length(&self) -> Result<i64, ServiceError> {
        self.store.ping().await?;
        Ok(self.store.queued_jobs().await?)
    }

    /// Whether writes find the storage full, after a probe write when one is due (see
    /// [`storage::StorageHealth`]).
    pub async fn storage_full(&self) -> bool {
        if self.storage.probe_due() {
            match self.store.probe_write().await {
                Ok(()) => self.storage.record_write(false),
                Err(crate::store::StoreError::Full) => self.storage.record_write(true),
                Err(e) => tracing::warn!(error = %e, "the storage probe failed"),
            }
        }
        self.storage.is_full()
    }

    /// Number of workers of this process.
    #[must_use]
    pub fn workers(&self) -> usize {
        self.jobs.config().workers
    }
}

/// Runs CPU work on a blocking thread.
///
/// # Errors
/// [`ServiceError::Internal`] when the thread panicked.
pub(crate) async fn blocking<T: Send + 'static>(
    work: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ServiceError> {
    tokio::task::spawn_blocking(work)
        .await
        .map_err(|e| ServiceError::Internal(format!("a worker thread failed: {e}")))
}
