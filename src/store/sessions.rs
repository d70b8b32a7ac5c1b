//! Page sessions, kept under the SHA-256 hex of their id: an absolute expiry set when
//! created, and an idle expiry the server chooses on every look-up.

use super::ids::PersonId;

/// A live session.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SessionInfo {
    pub person: PersonId,
    pub created_at: String,
    pub last_seen_at: String,
    pub expires_at: String,
}

pub(super) struct SessionRow {
    pub(super) info: SessionInfo,
    pub(super) stale: bool,
}
