//! The audit log: who did what to which course, newest first.

use super::ids::CourseId;
use super::{NOW, Store, StoreError};
use sqlx::sqlite::SqliteRow;
use sqlx::{FromRow, Row};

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

impl FromRow<'_, SqliteRow> for AuditEntry {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            seq: row.try_get("seq")?,
            at: row.try_get("at")?,
            actor: row.try_get("actor")?,
            course: row.try_get("course")?,
            action: row.try_get("action")?,
            target: row.try_get("target")?,
            detail: row.try_get("detail")?,
        })
    }
}

impl Store {
    /// Appends an audit row.
    ///
    /// # Errors
    /// Database errors.
    pub async fn append_audit(&self, entry: &NewAudit<'_>) -> Result<(), StoreError> {
        sqlx::query(&format!(
            "insert into audit (at, actor, course_seq, action, target, detail) \
             values ({NOW}, ?, (select seq from courses where id = ?), ?, ?, ?)"
        ))
        .bind(entry.actor)
        .bind(entry.course)
        .bind(entry.action)
        .bind(entry.target)
        .bind(entry.detail)
        .execute(&self.write)
        .await?;
        Ok(())
    }

    /// A course's audit rows, newest first: at most `limit`, older than `before_seq`.
    ///
    /// # Errors
    /// Database errors.
    pub async fn course_audit(
        &self,
        course: &CourseId,
        before_seq: Option<i64>,
        limit: i64,
    ) -> Result<Vec<AuditEntry>, StoreError> {
        Ok(sqlx::query_as(
            "select a.seq, a.at, a.actor, c.id as course, a.action, a.target, a.detail \
             from audit a join courses c on c.seq = a.course_seq \
             where c.id = ? and (? is null or a.seq < ?) order by a.seq desc limit ?",
        )
        .bind(course)
        .bind(before_seq)
        .bind(before_seq)
        .bind(limit)
        .fetch_all(&self.read)
        .await?)
    }
}
