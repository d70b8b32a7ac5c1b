//! The SQLite backend: one database file, written by one process.
//!
//! Writes go through a pool of exactly one connection, so write transactions never race
//! each other for the lock ("database is locked" cannot happen inside one process), and
//! reads use a separate pool that WAL mode lets run beside the writer. A third connection
//! folds the write-ahead log into the database file in the background (see
//! [`checkpoint`]), so that no commit waits for that copy and its `fsync`.

mod checkpoint;
#[macro_use]
mod dialect;
pub mod maintenance;

// The shared queries, compiled for SQLite (the PostgreSQL backend compiles them again).
shared_queries!();

use super::StoreError;
use dialect::{query, query_scalar};
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use std::str::FromStr;

/// The pools of an open SQLite database.
#[derive(Debug, Clone)]
pub struct Backend {
    write: SqlitePool,
    read: SqlitePool,
    checkpoint: SqlitePool,
}

/// Connection options from a file path or a `sqlite://` URL, with every pragma explicit.
///
/// # Errors
/// When the URL cannot be parsed.
pub fn connect_options(database: &str) -> Result<SqliteConnectOptions, StoreError> {
    Ok(location(database)?
        .create_if_missing(true)
        .journal_mode(SqliteJournalMode::Wal)
        // NORMAL in WAL mode survives a process crash; only power loss may lose the
        // last commits.
        .synchronous(SqliteSynchronous::Normal)
        .busy_timeout(super::BUSY_TIMEOUT)
        .foreign_keys(true))
}

/// The database a file path or `sqlite://` URL names, with no pragma set.
fn location(database: &str) -> Result<SqliteConnectOptions, StoreError> {
    Ok(if database.starts_with("sqlite:") {
        SqliteConnectOptions::from_str(database)?
    } else {
        SqliteConnectOptions::new().filename(database)
    })
}

/// Whether the writer, about to be handed out, is outside any transaction, as every
/// transaction of the store ends before its connection goes back to the pool. A write
/// that fails for a full disk (or an I/O error) may have SQLite roll the transaction
/// back by itself; the `ROLLBACK` that follows then fails, and sqlx still counts the
/// transaction as open. Its next `begin` would be a `SAVEPOINT` whose release commits
/// nothing, and every later write would be acknowledged inside a transaction that is
/// never committed. Such a connection is closed instead (`false`) and the pool opens a
/// fresh one. The pool's own ping before this check (`test_before_acquire`, on by
/// default) has let the connection's worker finish a rollback still queued.
async fn outside_any_transaction(conn: &mut sqlx::SqliteConnection) -> Result<bool, sqlx::Error> {
    use sqlx::Connection;
    let clean = !conn.is_in_transaction();
    if !clean {
        tracing::warn!("the writer was left inside a transaction; reconnecting");
    }
    Ok(clean)
}

impl Backend {
    /// Opens (creating the file and its folder) and migrates the database.
    pub(super) async fn open(database: &str) -> Result<Self, StoreError> {
        let options = connect_options(database)?;
        let file = options.get_filename().to_path_buf();
        if let Some(parent) = file.parent()
            && !parent.as_os_str().is_empty()
            && file.as_os_str() != ":memory:"
        {
            std::fs::create_dir_all(parent).map_err(|source| StoreError::Folder {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        let write = SqlitePoolOptions::new()
            .max_connections(1)
            .before_acquire(|conn, _| Box::pin(outside_any_transaction(conn)))
            .connect_with(checkpoint::writer_options(options.clone()))
            .await?;
        sqlx::migrate::Migrator::new(super::migrations::Embedded::Sqlite)
            .await?
            .run(&write)
            .await?;
        let checkpoint = checkpoint::start(options.clone()).await?;
        let read = SqlitePoolOptions::new()
            .max_connections(8)
            .connect_with(options.read_only(true))
            .await?;
        Ok(Self {
            write,
            read,
            checkpoint,
        })
    }

    pub async fn close(&self) {
        self.checkpoint.close().await;
        self.read.close().await;
        if let Err(e) = query("pragma wal_checkpoint(truncate)")
            .execute(&self.write)
            .await
        {
            tracing::warn!(error = %e, "could not fold the write-ahead log into the database");
        }
        self.write.close().await;
    }

    pub async fn ping(&self) -> Result<(), StoreError> {
        query("select 1").execute(&self.read).await?;
        Ok(())
    }

    pub async fn probe_write(&self) -> Result<(), StoreError> {
        let mut writer = self.write.acquire().await?;
        let version: i64 = query_scalar("pragma user_version")
            .fetch_one(&mut *writer)
            .await?;
        query(&format!("pragma user_version = {version}"))
            .execute(&mut *writer)
            .await?;
        Ok(())
    }

    pub async fn normalize_time(&self, text: &str) -> Result<String, StoreError> {
        let normalized: Option<String> = if super::looks_like_a_date(text) {
            query_scalar("select strftime('%Y-%m-%dT%H:%M:%fZ', ?)")
                .bind(text)
                .fetch_one(&self.read)
                .await?
        } else {
            None
        };
        normalized.ok_or_else(|| super::not_a_time(text))
    }

    /// A read transaction: its statements see one snapshot (WAL mode gives every read
    /// transaction its own).
    async fn snapshot(&self) -> Result<sqlx::Transaction<'static, dialect::Db>, StoreError> {
        Ok(self.read.begin().await?)
    }

    pub async fn file_size_bytes(&self) -> Result<i64, StoreError> {
        let pages: i64 = query_scalar("pragma page_count")
            .fetch_one(&self.write)
            .await?;
        let size: i64 = query_scalar("pragma page_size")
            .fetch_one(&self.write)
            .await?;
        Ok(pages * size)
    }

    pub async fn vacuum(&self) -> Result<(), StoreError> {
        query("vacuum").execute(&self.write).await?;
        query("pragma wal_checkpoint(truncate)")
            .execute(&self.write)
            .await?;
        Ok(())
    }
}
