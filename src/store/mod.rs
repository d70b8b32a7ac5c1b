//! SQLite storage through sqlx: connection set-up, migrations, and the queries of runs,
//! samples and jobs. The use cases and the job runner call these functions; no SQL lives
//! elsewhere, and what they exchange are decoded values ([`StoredRun`], [`StoredJob`],
//! typed ids and kinds), never row text.
//!
//! Writes go through a pool of exactly one connection, so write transactions never race
//! each other for the lock ("database is locked" cannot happen inside one process), and
//! reads use a separate pool that WAL mode lets run beside the writer. A third connection
//! folds the write-ahead log into the database file in the background (see
//! [`checkpoint`]), so that no commit waits for that copy and its `fsync`.

mod audit;
mod blob;
mod checkpoint;
mod column;
mod courses;
mod experiments;
mod ids;
mod jobs;
mod kinds;
mod maintenance;
mod migrations;
mod owner;
mod password_links;
mod people;
mod run;
mod runs;
mod series;
mod sessions;
mod tokens;

pub use audit::{AuditEntry, NewAudit};
pub(crate) use column::name_column;
pub use courses::{Course, NewCourse, Team};
pub use experiments::{NewExperiment, Original, Stored, UnkeyedExperiment};
pub use ids::{CourseId, JobId, PersonId, RunId, TeamId, TokenId};
pub use jobs::{CancelOutcome, ClaimedJob, StoredJob, StudyFilter, StudyRun};
pub use kinds::{JobKind, JobStatus, RunKind, RunStatus};
pub use maintenance::{backup, check};
use migrations::Embedded as Migrations;
pub use owner::{Owner, OwnerNames, Visibility};
pub use people::{Membership, Memberships, NewMember, Person, RosterEntry};
pub use run::{
    ChannelFacts, ExperimentSource, JobRef, OriginalInfo, RunSource, SimulationSource,
    StoredAnalysis, StoredJson, StoredRun,
};
pub use runs::RunFilter;
pub use sessions::SessionInfo;
pub use tokens::{NewToken, TokenCheck, TokenGrant, TokenHolder, TokenInfo, TokenOwner};

use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use std::path::PathBuf;
use std::str::FromStr;
use std::time::Duration;

/// How long a connection waits for a lock held by another process before giving up.
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(10);

/// Storage failures, split by what the caller can do about them.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("not found")]
    NotFound,
    /// A unique value (a course code, a username, a team name, an enrollment) exists.
    #[error("{0} exists")]
    Conflict(String),
    /// A value the store checks (a time, a team of another course) is not acceptable.
    #[error("{0}")]
    Invalid(String),
    /// The job queue is at capacity.
    #[error("the job queue is full ({capacity} jobs waiting)")]
    QueueFull { capacity: usize },
    /// The database stayed locked beyond the busy timeout.
    #[error("the database is busy")]
    Busy,
    /// The disk (or the database's page limit) is full: the write was not committed.
    #[error("the database or its disk is full")]
    Full,
    /// A stored document could not be read back.
    #[error("corrupt stored data: {0}")]
    Corrupt(String),
    #[error(transparent)]
    Sqlx(sqlx::Error),
    #[error(transparent)]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("cannot create the database folder {path}: {source}")]
    Folder {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A backup would overwrite an existing file.
    #[error("{} exists: a backup never overwrites a file", path.display())]
    TargetExists { path: PathBuf },
}

impl From<sqlx::Error> for StoreError {
    fn from(e: sqlx::Error) -> Self {
        match &e {
            sqlx::Error::RowNotFound => Self::NotFound,
            sqlx::Error::Database(db)
                if db
                    .code()
                    .is_some_and(|c| c == "5" || c == "6" || c == "517") =>
            {
                Self::Busy
            }
            // SQLITE_FULL.
            sqlx::Error::Database(db) if db.code().is_some_and(|c| c == "13") => Self::Full,
            _ => Self::Sqlx(e),
        }
    }
}

/// The class's shared database.
#[derive(Debug, Clone)]
pub struct Store {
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
        .busy_timeout(BUSY_TIMEOUT)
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

impl Store {
    /// Opens (creating the file and its folder) and migrates the database.
    ///
    /// # Errors
    /// When the folder or file cannot be created, or a migration fails.
    pub async fn open(database: &str) -> Result<Self, StoreError> {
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
            .connect_with(checkpoint::writer_options(options.clone()))
            .await?;
        sqlx::migrate::Migrator::new(Migrations)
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

    /// Closes both pools, waiting for connections to return, and folds the write-ahead
    /// log into the main file (then empty), so that the file alone is the whole database.
    pub async fn close(&self) {
        self.checkpoint.close().await;
        self.read.close().await;
        if let Err(e) = sqlx::query("pragma wal_checkpoint(truncate)")
            .execute(&self.write)
            .await
        {
            tracing::warn!(error = %e, "could not fold the write-ahead log into the database");
        }
        self.write.close().await;
    }

    /// Checks that the database answers a trivial query.
    ///
    /// # Errors
    /// When it does not.
    pub async fn ping(&self) -> Result<(), StoreError> {
        sqlx::query("select 1").execute(&self.read).await?;
        Ok(())
    }
}

/// The current time as RFC 3339 UTC with milliseconds, as SQLite writes it.
const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

/// The current time moved by the SQLite modifier bound in its place (`'+3600 seconds'`),
/// in the format of [`NOW`], so that stored times compare as text.
const NOW_PLUS: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now', ?)";

/// The modifier of [`NOW_PLUS`] that adds `d` (whole seconds).
fn plus(d: Duration) -> String {
    format!("+{} seconds", d.as_secs())
}

/// The modifier of [`NOW_PLUS`] that subtracts `d` (whole seconds).
fn minus(d: Duration) -> String {
    format!("-{} seconds", d.as_secs())
}

/// Writes within this long of the last one are skipped (`last_used_at`, `last_seen_at`).
const TOUCH_EVERY: Duration = Duration::from_secs(60);

/// Whether a unique constraint refused the statement.
/// Maps a database error to [`StoreError::Conflict`] naming `what` when it is a unique
/// constraint's violation (a name or id already taken), else to the database error.
fn conflict_on_unique(what: impl FnOnce() -> String) -> impl FnOnce(sqlx::Error) -> StoreError {
    move |e| match &e {
        sqlx::Error::Database(db) if db.is_unique_violation() => StoreError::Conflict(what()),
        _ => e.into(),
    }
}

impl Store {
    /// `text` (RFC 3339, any offset) as the store writes times: UTC with milliseconds
    /// (`2025-06-30T21:59:59.000Z`), so stored times compare as text.
    ///
    /// # Errors
    /// [`StoreError::Invalid`] when `text` is no RFC 3339 time.
    pub async fn normalize_time(&self, text: &str) -> Result<String, StoreError> {
        let looks_like_a_date = text.len() >= 10
            && text.as_bytes()[..10].iter().enumerate().all(|(i, c)| {
                if i == 4 || i == 7 {
                    *c == b'-'
                } else {
                    c.is_ascii_digit()
                }
            });
        let normalized: Option<String> = if looks_like_a_date {
            sqlx::query_scalar("select strftime('%Y-%m-%dT%H:%M:%fZ', ?)")
                .bind(text)
                .fetch_one(&self.read)
                .await?
        } else {
            None
        };
        normalized.ok_or_else(|| StoreError::Invalid(format!("{text:?} is no RFC 3339 time")))
    }
}
