//! The audit log: who did what to which course, newest first.

use super::ids::CourseId;

/// An audit row to append.
#[derive(Debug, Clone)]
pub struct NewAudit<'a> {
    /// A username, `token:<name>`, `admin` (the command line) or `local`.
    pub actor: &'a str,
    pub course: Option<&'a CourseId>,
    /// `login`, `token_created`, `person_added`, … (see the migration).
    pub action: &'a str,
    pub target: Option<&'a str>,
    pub detail: Option<&'a str>,
}

/// A stored audit row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AuditEntry {
    /// The paging cursor: pass it as `before_seq` for the next page.
    pub seq: i64,
    pub at: String,
    pub actor: String,
    pub course: Option<CourseId>,
    pub action: String,
    pub target: Option<String>,
    pub detail: Option<String>,
}
