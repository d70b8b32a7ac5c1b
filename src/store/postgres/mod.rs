//! The PostgreSQL backend: a database on a server that several server and worker
//! processes share.
//!
//! One pool serves reads and writes; PostgreSQL's row locks and MVCC do what the SQLite
//! backend's single writer does. Sessions run in UTC, so the times the queries write
//! ([`dialect::NOW`]) and those they read agree with SQLite's. Schema: `migrations/postgres`.

#[macro_use]
mod dialect;

// The shared queries, compiled for PostgreSQL (the SQLite backend compiles them too).
#[allow(clippy::duplicate_mod)]
#[path = "../sql/audit.rs"]
mod audit;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/courses.rs"]
mod courses;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/experiments.rs"]
mod experiments;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/jobs.rs"]
mod jobs;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/owner.rs"]
mod owner;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/password_links.rs"]
mod password_links;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/people.rs"]
mod people;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/run.rs"]
mod run;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/runs.rs"]
mod runs;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/series.rs"]
mod series;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/sessions.rs"]
mod sessions;
#[allow(clippy::duplicate_mod)]
#[path = "../sql/tokens.rs"]
mod tokens;

use super::StoreError;
use dialect::{query, query_scalar};
use sqlx::postgres::{PgConnectOptions, PgPool, PgPoolOptions};
use std::str::FromStr;
use std::time::Duration;

/// Connections a process keeps open.
const MAX_CONNECTIONS: u32 = 16;

/// The pool of an open PostgreSQL database (`write` and `read` are one pool, named as the
/// shared queries name the SQLite backend's two).
#[derive(Debug, Clone)]
pub struct Backend {
    write: PgPool,
    read: PgPool,
}

impl Backend {
    /// Connects to and migrates the database of `url`.
    pub(super) async fn open(url: &str) -> Result<Self, StoreError> {
        let options = PgConnectOptions::from_str(url)?.options([("TimeZone", "UTC")]);
        let pool = PgPoolOptions::new()
            .max_connections(MAX_CONNECTIONS)
            .acquire_timeout(super::BUSY_TIMEOUT)
            .idle_timeout(Duration::from_secs(300))
            .connect_with(options)
            .await?;
        sqlx::migrate::Migrator::new(super::migrations::Embedded::Postgres)
            .await?
            .run(&pool)
            .await?;
        Ok(Self {
            write: pool.clone(),
            read: pool,
        })
    }

    pub async fn close(&self) {
        self.write.close().await;
    }

    pub async fn ping(&self) -> Result<(), StoreError> {
        query("select 1").execute(&self.read).await?;
        Ok(())
    }

    pub async fn normalize_time(&self, text: &str) -> Result<String, StoreError> {
        if !super::looks_like_a_date(text) {
            return Err(super::not_a_time(text));
        }
        let normalized: Result<String, sqlx::Error> = query_scalar(
            "select to_char(cast(? as timestamptz), 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')",
        )
        .bind(text)
        .fetch_one(&self.read)
        .await;
        match normalized {
            Ok(t) => Ok(t),
            // 22007 invalid datetime format, 22008 datetime field overflow.
            Err(sqlx::Error::Database(e)) if e.code().is_some_and(|c| c.starts_with("22")) => {
                Err(super::not_a_time(text))
            }
            Err(e) => Err(e.into()),
        }
    }

    /// A read-only transaction whose statements see one snapshot.
    async fn snapshot(&self) -> Result<sqlx::Transaction<'static, dialect::Db>, StoreError> {
        let mut tx = self.read.begin().await?;
        query("set transaction isolation level repeatable read, read only")
            .execute(&mut *tx)
            .await?;
        Ok(tx)
    }

    pub async fn file_size_bytes(&self) -> Result<i64, StoreError> {
        Ok(query_scalar("select pg_database_size(current_database())")
            .fetch_one(&self.read)
            .await?)
    }

    pub async fn vacuum(&self) -> Result<(), StoreError> {
        // Outside any transaction, as VACUUM must run.
        sqlx::raw_sql("vacuum").execute(&self.write).await?;
        Ok(())
    }
}
