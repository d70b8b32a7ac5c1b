//! Page sessions, kept under the SHA-256 hex of their id: an absolute expiry set when
//! created, and an idle expiry the server chooses on every look-up.

use super::ids::PersonId;
use super::{NOW, NOW_PLUS, Store, StoreError, TOUCH_EVERY, minus, plus};
use sqlx::sqlite::SqliteRow;
use sqlx::{FromRow, Row, SqliteConnection};
use std::time::Duration;

/// A live session.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SessionInfo {
    pub person: PersonId,
    pub created_at: String,
    pub last_seen_at: String,
    pub expires_at: String,
}

impl FromRow<'_, SqliteRow> for SessionInfo {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            person: row.try_get("person")?,
            created_at: row.try_get("created_at")?,
            last_seen_at: row.try_get("last_seen_at")?,
            expires_at: row.try_get("expires_at")?,
        })
    }
}

struct SessionRow {
    info: SessionInfo,
    stale: bool,
}

impl FromRow<'_, SqliteRow> for SessionRow {
    fn from_row(row: &SqliteRow) -> sqlx::Result<Self> {
        Ok(Self {
            info: SessionInfo::from_row(row)?,
            stale: row.try_get("stale")?,
        })
    }
}

/// Deletes every session of a person inside a write transaction.
pub(super) async fn delete_of(
    tx: &mut SqliteConnection,
    person: &PersonId,
) -> Result<u64, StoreError> {
    Ok(
        sqlx::query(
            "delete from sessions where person_seq = (select seq from people where id = ?)",
        )
        .bind(person)
        .execute(&mut *tx)
        .await?
        .rows_affected(),
    )
}

impl Store {
    /// Stores a session of `person` that ends `lifetime` from now whatever its use.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn create_session(
        &self,
        hash: &str,
        person: &PersonId,
        lifetime: Duration,
    ) -> Result<(), StoreError> {
        let done = sqlx::query(&format!(
            "insert into sessions (hash, person_seq, created_at, last_seen_at, expires_at) \
             select ?, seq, {NOW}, {NOW}, {NOW_PLUS} from people where id = ?"
        ))
        .bind(hash)
        .bind(plus(lifetime))
        .bind(person)
        .execute(&self.write)
        .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    /// The session of that hash, unless it passed its absolute expiry or was unused for
    /// `idle`. Marks it seen (at most once a minute, so most requests write nothing).
    ///
    /// # Errors
    /// Database errors.
    pub async fn session(
        &self,
        hash: &str,
        idle: Duration,
    ) -> Result<Option<SessionInfo>, StoreError> {
        let row: Option<SessionRow> = sqlx::query_as(&format!(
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
            sqlx::query(&format!(
                "update sessions set last_seen_at = {NOW} where hash = ?"
            ))
            .bind(hash)
            .execute(&self.write)
            .await?;
        }
        Ok(Some(row.info))
    }

    /// Ends one session (a logout).
    ///
    /// # Errors
    /// Database errors.
    pub async fn delete_session(&self, hash: &str) -> Result<(), StoreError> {
        sqlx::query("delete from sessions where hash = ?")
            .bind(hash)
            .execute(&self.write)
            .await?;
        Ok(())
    }

    /// Ends every session of a person; returns how many there were.
    ///
    /// # Errors
    /// Database errors.
    pub async fn delete_sessions_of(&self, person: &PersonId) -> Result<u64, StoreError> {
        let mut conn = self.write.acquire().await?;
        delete_of(&mut conn, person).await
    }

    /// Deletes sessions past their absolute expiry or idle for `idle`; returns how many.
    ///
    /// # Errors
    /// Database errors.
    pub async fn purge_sessions(&self, idle: Duration) -> Result<u64, StoreError> {
        Ok(sqlx::query(&format!(
            "delete from sessions where expires_at <= {NOW} or last_seen_at <= {NOW_PLUS}"
        ))
        .bind(minus(idle))
        .execute(&self.write)
        .await?
        .rows_affected())
    }
}
