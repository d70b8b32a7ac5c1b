//! The queries of [`crate::store::audit`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use crate::store::StoreError;
use crate::store::audit::*;
use crate::store::ids::CourseId;
use sqlx::{FromRow, Row};

impl FromRow<'_, DbRow> for AuditEntry {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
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

impl Backend {
    pub async fn append_audit(&self, entry: &NewAudit<'_>) -> Result<(), StoreError> {
        query(&format!(
            "insert into audit (at, actor, course_seq, action, target, detail) \
             values ({NOW}, ?, (select seq from courses where id = ?), ?, ?, ?)"
        ))
        .bind(entry.actor)
        .bind(entry.course)
        .bind(entry.action)
        .bind(entry.target)
        .bind(entry.detail)
        .execute(&mut *self.write.acquire().await?)
        .await?;
        Ok(())
    }

    pub async fn course_audit(
        &self,
        course: &CourseId,
        before_seq: Option<i64>,
        limit: i64,
    ) -> Result<Vec<AuditEntry>, StoreError> {
        Ok(query_as(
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
