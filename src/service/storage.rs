//! Whether the database can take writes: set when a write was refused because the disk
//! (or the database's page limit) is full, cleared by the next write that succeeds.
//! `/healthz` reports it and `/readyz` fails while it is set.

use std::sync::atomic::{AtomicBool, Ordering};

/// The state of the storage as the last write found it.
#[derive(Debug, Default)]
pub struct StorageHealth {
    full: AtomicBool,
}

impl StorageHealth {
    /// Whether the last write found the storage full.
    #[must_use]
    pub fn is_full(&self) -> bool {
        self.full.load(Ordering::Relaxed)
    }

    /// Records the outcome of a write: refused for a full storage, or committed.
    pub fn record_write(&self, refused_full: bool) {
        let was = self.full.swap(refused_full, Ordering::Relaxed);
        if was != refused_full {
            if refused_full {
                tracing::error!("storage full: writes are refused until space is freed");
            } else {
                tracing::info!("storage writable again");
            }
        }
    }
}
