//! Whether the database can take writes: set when a write was refused because the disk
//! (or the database's page limit) is full, cleared by the next write that succeeds, or by
//! a probe write (see [`crate::store::Store::probe_write`]) that `/healthz` and `/readyz`
//! make at most every [`PROBE_EVERY`] while it is set, so that a server nobody writes to
//! (a load balancer keeps traffic away from one that is not ready) still finds out that
//! space has returned. `/healthz` reports it and `/readyz` fails while it is set.

use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Least time between two probe writes while the storage is full.
pub const PROBE_EVERY: Duration = Duration::from_secs(5);

/// The state of the storage as the last write found it.
#[derive(Debug, Default)]
pub struct StorageHealth {
    /// When a write (or probe) last found the storage full; `None` while writes succeed.
    full_since: Mutex<Option<Instant>>,
}

impl StorageHealth {
    /// Whether the last write found the storage full.
    #[must_use]
    pub fn is_full(&self) -> bool {
        self.last_refusal().is_some()
    }

    fn last_refusal(&self) -> Option<Instant> {
        *self.full_since.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Whether a probe write is due: the storage is full and the last refusal is at least
    /// [`PROBE_EVERY`] old.
    #[must_use]
    pub fn probe_due(&self) -> bool {
        self.last_refusal()
            .is_some_and(|at| at.elapsed() >= PROBE_EVERY)
    }

    /// Records the outcome of a write: refused for a full storage, or committed.
    pub fn record_write(&self, refused_full: bool) {
        let mut state = self.full_since.lock().unwrap_or_else(|e| e.into_inner());
        let was_full = state.is_some();
        *state = refused_full.then(Instant::now);
        if was_full != refused_full {
            if refused_full {
                tracing::error!("storage full: writes are refused until space is freed");
            } else {
                tracing::info!("storage writable again");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_marks_the_storage_full_until_a_write_succeeds_and_probes_wait_their_turn() {
        let health = StorageHealth::default();
        assert!(!health.is_full() && !health.probe_due());
        health.record_write(true);
        assert!(health.is_full());
        assert!(
            !health.probe_due(),
            "a probe right after a refusal is not due"
        );
        *health.full_since.lock().unwrap() = Instant::now().checked_sub(PROBE_EVERY);
        assert!(health.probe_due());
        health.record_write(false);
        assert!(!health.is_full() && !health.probe_due());
    }
}
