//! The SQLite backend: one database file, written by one process.
//!
//! Writes go through exactly one connection ([`writer`]), so write transactions never race
//! each other for the lock ("database is locked" cannot happen inside one process), and
//! reads use a pool that WAL mode lets run beside the writer. A third connection
//! folds the write-ahead log into the database file in the background (see
//! [`checkpoint`]), so that no commit waits for that copy and its `fsync`.

mod checkpoint;
#[macro_use]
mod dialect;
pub mod maintenance;
mod writer;

// The shared queries, compiled for SQLite (the PostgreSQL backend compiles them again).
shared_queries!();

use super::StoreError;
use dialect::{query, query_scalar};
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use std::str::FromStr;

/// The connections of an open SQLite database.
#[derive(Debug, Clone)]
pub struct Backend {
    write: writer::Writer,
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
        let write = writer::Writer::connect(checkpoint::writer_options(options.clone())).await?;
        sqlx::migrate::Migrator::new(super::migrations::Embedded::Sqlite)
            .await?
            .run(&mut *write.acquire().await?)
            .await?;
        let checkpoint = checkpoint::start(options.clone()).await?;
        let read = SqlitePoolOptions::new()
            .max_connections(8)
            // Read-only connections of this process's own file: nothing to test.
            .test_before_acquire(false)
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
        let folded = match self.write.acquire().await {
            Ok(mut writer) => query("pragma wal_checkpoint(truncate)")
                .execute(&mut *writer)
                .await
                .map(|_| ()),
            Err(e) => Err(e),
        };
        if let Err(e) = folded {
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
        let mut writer = self.write.acquire().await?;
        let pages: i64 = query_scalar("pragma page_count")
            .fetch_one(&mut *writer)
            .await?;
        let size: i64 = query_scalar("pragma page_size")
            .fetch_one(&mut *writer)
            .await?;
        Ok(pages * size)
    }

    pub async fn vacuum(&self) -> Result<(), StoreError> {
        let mut writer = self.write.acquire().await?;
        query("vacuum").execute(&mut *writer).await?;
        query("pragma wal_checkpoint(truncate)")
            .execute(&mut *writer)
            .await?;
        Ok(())
    }
}
