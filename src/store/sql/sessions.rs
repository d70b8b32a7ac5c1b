//! The queries of [`crate::store::sessions`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use crate::store::ids::PersonId;
use crate::store::sessions::*;
use crate::store::{StoreError, TOUCH_EVERY, minus, plus};
use sqlx::{FromRow, Row};
use std::time::Duration;

impl FromRow<'_, DbRow> for SessionInfo {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            person: row.try_get("person")?,
            created_at: row.try_get("created_at")?,
            last_seen_at: row.try_get("last_seen_at")?,
            expires_at: row.try_get("expires_at")?,
        })
    }
}

impl FromRow<'_, DbRow> for SessionRow {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            info: SessionInfo::from_row(row)?,
            stale: row.try_get("stale")?,
        })
    }
}

/// Deletes every session of a person inside a write transaction.
pub(super) async fn delete_of(tx: &mut DbConnection, person: &PersonId) -> Result<u64, StoreError> {
    Ok(
        query("delete from sessions where person_seq = (select seq from people where id = ?)")
            .bind(person)
            .execute(&mut *tx)
            .await?
            .rows_affected(),
    )
}

impl Backend {
    pub async fn create_session(
        &self,
        hash: &str,
        person: &PersonId,
        lifetime: Duration,
    ) -> Result<(), StoreError> {
        let done = query(&format!(
            "insert into sessions (hash, person_seq, created_at, last_seen_at, expires_at) \
             select ?, seq, {NOW}, {NOW}, {NOW_PLUS} from people where id = ?"
        ))
        .bind(hash)
        .bind(plus(lifetime))
        .bind(person)
        .execute(&mut *self.write.acquire().await?)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    pub async fn session(
        &self,
        hash: &str,
        idle: Duration,
    ) -> Result<Option<SessionInfo>, StoreError> {
        let row: Option<SessionRow> = query_as(&format!(
            "select p.id as person, s.created_at, s.last_seen_at, s.expires_at, \
               s.last_seen_at < {NOW_PLUS} as stale \
             from sessions s join people p on p.seq = s.person_seq \
             where s.hash = ? and s.expires_at > {NOW} and s.last_seen_at > {NOW_PLUS}"
        ))
        .bind(minus(TOUCH_EVERY))
        .bind(hash)
        .bind(minus(idle))
        .fetch_optional(&self.read)
        .await?;
        let Some(row) = row else { return Ok(None) };
        if row.stale {
            query(&format!(
                "update sessions set last_seen_at = {NOW} where hash = ?"
            ))
            .bind(hash)
            .execute(&mut *self.write.acquire().await?)
            .await?;
        }
        Ok(Some(row.info))
    }

    pub async fn delete_session(&self, hash: &str) -> Result<(), StoreError> {
        query("delete from sessions where hash = ?")
            .bind(hash)
            .execute(&mut *self.write.acquire().await?)
            .await?;
        Ok(())
    }

    pub async fn delete_sessions_of(&self, person: &PersonId) -> Result<u64, StoreError> {
        let mut conn = self.write.acquire().await?;
        delete_of(&mut conn, person).await
    }

    pub async fn purge_sessions(&self, idle: Duration) -> Result<u64, StoreError> {
        Ok(query(&format!(
            "delete from sessions where expires_at <= {NOW} or last_seen_at <= {NOW_PLUS}"
        ))
        .bind(minus(idle))
        .execute(&mut *self.write.acquire().await?)
        .await?
        .rows_affected())
    }
}
