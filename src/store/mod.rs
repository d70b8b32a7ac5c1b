//! Storage through sqlx, on SQLite (the embedded default: one file) or PostgreSQL (a
//! server several processes share), chosen by the database URL ([`Store::open`]). The use
//! cases and the job runner call [`Store`]'s methods (the interface, in `interface.rs`);
//! no SQL lives elsewhere, and what they exchange are decoded values ([`StoredRun`],
//! [`StoredJob`], typed ids and kinds), never row text. They cannot tell the backends
//! apart.
//!
//! One text of each query serves both engines. The row types and what is pure stay in
//! the files of this folder (`jobs.rs`, `runs.rs`, …); the queries are in `sql/`, and each
//! backend compiles those files as its own modules (`sqlite/` and `postgres/`, through
//! `#[path]`) against its `dialect`: the types `Db`, `DbRow`, `DbConnection`, the
//! statement builders and the few fragments the engines write differently (the current
//! time, case-insensitive `LIKE`, a number inside a JSON document, a JSON object
//! aggregate). Queries are written with `?` placeholders, which the PostgreSQL dialect
//! numbers. What only one engine has lives in its backend folder: SQLite's single-writer
//! pools, pragmas, checkpoints, backup and check; PostgreSQL's pool and UTC sessions.
//!
//! Both keep the same values: `seq` integers order rows and never leave the store, ids
//! are opaque text, times are RFC 3339 UTC text with milliseconds (so they compare as
//! text), JSON documents are text, samples are little-endian f64 blobs (`bytea` on
//! PostgreSQL, 8 bytes a value), flags are booleans (SQLite: 0/1). Each backend has its
//! migration folder, `migrations/sqlite` and `migrations/postgres`.

/// Declares the shared queries of `sql/` as modules of the backend module that invokes it
/// (each backend compiles them against its own `dialect`; paths are from its folder).
macro_rules! shared_queries {
    () => {
        #[allow(clippy::duplicate_mod)]
        #[path = "../sql/audit.rs"]
        mod audit;
        #[allow(clippy::duplicate_mod)]
        #[path = "../sql/chunks.rs"]
        mod chunks;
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
        #[path = "../sql/leases.rs"]
        mod leases;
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
        #[path = "../sql/profiles.rs"]
        mod profiles;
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
        #[path = "../sql/statements.rs"]
        mod statements;
        #[allow(clippy::duplicate_mod)]
        #[path = "../sql/tables.rs"]
        mod tables;
        #[allow(clippy::duplicate_mod)]
        #[path = "../sql/tokens.rs"]
        mod tokens;
    };
}

mod audit;
mod blob;
mod column;
mod copy;
mod courses;
mod experiments;
mod ids;
mod interface;
mod jobs;
mod kinds;
mod migrations;
mod owner;
mod people;
mod postgres;
mod profiles;
mod run;
mod runs;
mod sessions;
mod sqlite;
mod tables;
mod tokens;

pub use audit::{AuditEntry, NewAudit};
pub(crate) use column::name_column;
pub use copy::copy_database;
pub use courses::{Course, NewCourse, Team};
pub use experiments::{NewExperiment, Original, Stored, UnkeyedExperiment};
pub use ids::{CourseId, JobId, PersonId, RunId, TeamId, TokenId};
pub use jobs::{
    CancelOutcome, ClaimedJob, KeyedJob, NewJob, NextClaim, ParentJob, StoredJob, StudyFilter,
    StudyRun, SubmissionKey,
};
pub use kinds::{JobKind, JobStatus, RunKind, RunStatus};
pub use owner::{Owner, OwnerNames, Visibility};
pub use people::{Membership, Memberships, NewMember, Person, RosterEntry};
pub use profiles::{StoredExcitation, profile_stub};
pub use run::{
    ChannelFacts, ExperimentSource, JobRef, OriginalInfo, RunSource, SimulationSource,
    StoredAnalysis, StoredJson, StoredRun,
};
pub use runs::RunFilter;
pub use sessions::SessionInfo;
pub use sqlite::connect_options;
pub use sqlite::maintenance::{backup, check};
pub use tables::Checksum;
pub use tokens::{NewToken, TokenCheck, TokenGrant, TokenHolder, TokenInfo, TokenOwner};

use std::path::PathBuf;
use std::time::Duration;

/// How long a connection waits for a lock held by another process before giving up.
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(10);

/// The error a cancelled job and its run keep: whether the store cancels it while it is
/// queued or its worker stops it.
pub const CANCELLED_REASON: &str = "cancelled by request";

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
    /// A submission's `Idempotency-Key` already queued a job for another request.
    #[error("the idempotency key was used for another request")]
    KeyReused,
    /// The job queue is at capacity.
    #[error("the job queue is full ({capacity} jobs waiting)")]
    QueueFull { capacity: usize },
    /// The database stayed locked beyond the busy timeout.
    #[error("the database is busy")]
    Busy,
    /// The database cannot be reached (its server restarts, the connection broke, no
    /// connection came free in time): nothing was committed; the same call may succeed
    /// once it is back.
    #[error("the database cannot be reached")]
    Unavailable,
    /// The connection broke while a submitted job or an upload was being committed: it may
    /// or may not have been stored (a retry under the same `Idempotency-Key` tells which).
    #[error("the database went away while the request was being committed")]
    Unconfirmed,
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
    /// A copy's target already holds rows.
    #[error(
        "the target's table {table} holds {rows} rows: a copy goes into an empty database only"
    )]
    TargetNotEmpty { table: String, rows: i64 },
    /// What a copy wrote is not what it read (or the source stopped before the end).
    #[error("the copy does not match its source: {0}")]
    Mismatch(String),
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
                    // SQLite: busy, locked, busy snapshot; PostgreSQL: serialization
                    // failure, deadlock, lock not available.
                    .is_some_and(|c| {
                        matches!(&*c, "5" | "6" | "517" | "40001" | "40P01" | "55P03")
                    }) =>
            {
                Self::Busy
            }
            // SQLITE_FULL; PostgreSQL's disk_full.
            sqlx::Error::Database(db) if db.code().is_some_and(|c| c == "13" || c == "53100") => {
                Self::Full
            }
            // PostgreSQL: connection exceptions (class 08), the server shutting down or
            // starting (57P01–57P03), too many connections (53300).
            sqlx::Error::Database(db)
                if db.code().is_some_and(|c| {
                    c.starts_with("08") || matches!(&*c, "57P01" | "57P02" | "57P03" | "53300")
                }) =>
            {
                Self::Unavailable
            }
            sqlx::Error::Io(_)
            | sqlx::Error::Tls(_)
            | sqlx::Error::PoolTimedOut
            | sqlx::Error::PoolClosed
            | sqlx::Error::WorkerCrashed => Self::Unavailable,
            _ => Self::Sqlx(e),
        }
    }
}

/// The class's shared database: SQLite (the default, one file) or PostgreSQL (a server
/// several processes share), chosen by the URL it is opened with.
#[derive(Debug, Clone)]
pub struct Store {
    engine: Engine,
}

/// How a [`Store`] is opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OpenOptions {
    /// PostgreSQL: hear the queue's notifications (`LISTEN`), which wake workers and
    /// `?wait=` answers at once. Off, they poll the database every second instead: for
    /// connection poolers in transaction mode, which do not pass `LISTEN` on.
    pub listen: bool,
}

impl Default for OpenOptions {
    fn default() -> Self {
        Self { listen: true }
    }
}

/// The backend a [`Store`] opened.
#[derive(Debug, Clone)]
enum Engine {
    Sqlite(sqlite::Backend),
    Postgres(postgres::Backend),
}

/// Whether `database` names a PostgreSQL database (`postgres://` or `postgresql://`);
/// anything else is a SQLite path or `sqlite:` URL.
#[must_use]
pub fn is_postgres(database: &str) -> bool {
    database.starts_with("postgres://") || database.starts_with("postgresql://")
}

/// `database` fit for a message or a log: a URL's password (before the host, or as the
/// `password` parameter) replaced by `***` (`postgres://ana:***@db/class`).
#[must_use]
pub fn redacted(database: &str) -> String {
    let Some((scheme, rest)) = database.split_once("://") else {
        return database.to_owned();
    };
    let (authority, path) = rest.split_at(rest.find('/').unwrap_or(rest.len()));
    let authority = match authority.rsplit_once('@') {
        Some((user, host)) if user.contains(':') => {
            let name = user.split_once(':').map_or(user, |(n, _)| n);
            format!("{name}:***@{host}")
        }
        _ => authority.to_owned(),
    };
    let path = match path.split_once('?') {
        Some((path, query)) => {
            let query: Vec<&str> = query
                .split('&')
                .map(|p| {
                    if p.starts_with("password=") {
                        "password=***"
                    } else {
                        p
                    }
                })
                .collect();
            format!("{path}?{}", query.join("&"))
        }
        None => path.to_owned(),
    };
    format!("{scheme}://{authority}{path}")
}

impl Store {
    /// Opens and migrates the database `database` names: a `postgres://` URL, or a SQLite
    /// path or `sqlite://` URL (the file and its folder are created).
    ///
    /// # Errors
    /// When the database cannot be reached or created, or a migration fails.
    pub async fn open(database: &str) -> Result<Self, StoreError> {
        Self::open_with(database, &OpenOptions::default()).await
    }

    /// [`Store::open`] with `options`.
    ///
    /// # Errors
    /// As [`Store::open`].
    pub async fn open_with(database: &str, options: &OpenOptions) -> Result<Self, StoreError> {
        let engine = if is_postgres(database) {
            Engine::Postgres(postgres::Backend::open(database, options.listen).await?)
        } else {
            Engine::Sqlite(sqlite::Backend::open(database).await?)
        };
        Ok(Self { engine })
    }

    /// The engine's name: `sqlite` or `postgres`.
    #[must_use]
    pub fn engine(&self) -> &'static str {
        match self.engine {
            Engine::Sqlite(_) => "sqlite",
            Engine::Postgres(_) => "postgres",
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_url_password_never_reaches_a_message() {
        use super::redacted;
        assert_eq!(
            redacted("postgres://ana:s3cr%40t@db.example:5432/class?sslmode=require"),
            "postgres://ana:***@db.example:5432/class?sslmode=require"
        );
        assert_eq!(
            redacted("postgres://ana@db/class"),
            "postgres://ana@db/class"
        );
        assert_eq!(
            redacted("postgres:///class?host=/run/pg"),
            "postgres:///class?host=/run/pg"
        );
        assert_eq!(
            redacted("postgres://db/class?user=ana&password=x&sslmode=require"),
            "postgres://db/class?user=ana&password=***&sslmode=require"
        );
        assert_eq!(redacted("./quartercar.db"), "./quartercar.db");
    }
}

/// The notification channel of "a job was queued" (PostgreSQL `NOTIFY`; no payload).
const QUEUED_CHANNEL: &str = "quartercar_queued";

/// The notification channel of "a job reached a final status" (its public id).
const DONE_CHANNEL: &str = "quartercar_done";

/// What the queue tells the processes that share the database.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum QueueEvent {
    /// A job was queued: an idle worker looks for it.
    Queued,
    /// A job reached a final status: `?wait=` answers.
    Finished(JobId),
}

impl Store {
    /// The queue's events from every process on a shared database, this one's included;
    /// `None` when no other process writes to it (SQLite), where this process's own
    /// wake-ups say everything.
    #[must_use]
    pub fn queue_events(&self) -> Option<tokio::sync::broadcast::Receiver<QueueEvent>> {
        match &self.engine {
            Engine::Sqlite(_) => None,
            Engine::Postgres(b) => Some(b.events()),
        }
    }
}

/// Writes within this long of the last one are skipped (`last_used_at`, `last_seen_at`).
const TOUCH_EVERY: Duration = Duration::from_secs(60);

/// Maps an error of a submission's or upload's commit: a broken connection leaves its outcome unknown
/// ([`StoreError::Unconfirmed`]); any other error means it was not committed.
fn unconfirmed(e: sqlx::Error) -> StoreError {
    match StoreError::from(e) {
        StoreError::Unavailable => StoreError::Unconfirmed,
        other => other,
    }
}

/// Maps a database error to [`StoreError::Conflict`] naming `what` when it is a unique
/// constraint's violation (a name or id already taken), else to the database error.
fn conflict_on_unique(what: impl FnOnce() -> String) -> impl FnOnce(sqlx::Error) -> StoreError {
    move |e| match &e {
        sqlx::Error::Database(db) if db.is_unique_violation() => StoreError::Conflict(what()),
        _ => e.into(),
    }
}

/// The interval text that adds `d` (whole seconds) to now, bound in place of the `?` of a
/// backend's `NOW_PLUS`: `+3600 seconds` (an SQLite modifier and a PostgreSQL interval).
fn plus(d: Duration) -> String {
    format!("+{} seconds", d.as_secs())
}

/// The interval text of [`plus`] that subtracts `d` (whole seconds).
fn minus(d: Duration) -> String {
    format!("-{} seconds", d.as_secs())
}

/// Whether `text` starts like an RFC 3339 date (`YYYY-MM-DD`), before a backend reads it.
fn looks_like_a_date(text: &str) -> bool {
    text.len() >= 10
        && text.as_bytes()[..10].iter().enumerate().all(|(i, c)| {
            if i == 4 || i == 7 {
                *c == b'-'
            } else {
                c.is_ascii_digit()
            }
        })
}

/// The refusal of `text` as a time.
fn not_a_time(text: &str) -> StoreError {
    StoreError::Invalid(format!("{text:?} is no RFC 3339 time"))
}
