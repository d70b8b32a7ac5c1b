//! The PostgreSQL backend: a database on a server that several server and worker
//! processes share.
//!
//! One pool serves reads and writes; PostgreSQL's row locks and MVCC do what the SQLite
//! backend's single writer does. Sessions run in UTC, so the times the queries write
//! ([`dialect::NOW`]) and those they read agree with SQLite's. Schema: `migrations/postgres`.

#[macro_use]
mod dialect;
mod writer;

// The shared queries, compiled for PostgreSQL (the SQLite backend compiles them too).
shared_queries!();

use super::{DONE_CHANNEL, JobId, QUEUED_CHANNEL, QueueEvent, StoreError};
use dialect::{query, query_scalar};
use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions};
use std::str::FromStr;
use std::time::Duration;
use tokio::sync::{broadcast, watch};

/// Connections a process keeps open.
const MAX_CONNECTIONS: u32 = 16;

/// The pool of an open PostgreSQL database (`write` and `read` are one pool, named as the
/// shared queries name the SQLite backend's writer and readers).
#[derive(Debug, Clone)]
pub struct Backend {
    write: writer::Writer,
    read: PgPool,
    /// The queue's notifications, as [`listen`] receives them.
    events: broadcast::Sender<QueueEvent>,
    /// Turns true when the store closes: the listener stops.
    closed: watch::Sender<bool>,
}

/// Notifications kept for a slow receiver before it misses some (it then looks at the
/// database, as on a wake-up).
const EVENTS_KEPT: usize = 1024;

/// Receives the queue's notifications on a connection of its own and sends them on,
/// reconnecting after a lost connection (until then, workers and waiters fall back to
/// polling); ends when the store closes.
async fn listen(
    pool: PgPool,
    events: broadcast::Sender<QueueEvent>,
    mut closed: watch::Receiver<bool>,
) {
    while !*closed.borrow() {
        let listening = async {
            let mut listener = PgListener::connect_with(&pool).await?;
            listener.listen_all([QUEUED_CHANNEL, DONE_CHANNEL]).await?;
            // Anything may have happened while no connection listened.
            let _ = events.send(QueueEvent::Queued);
            loop {
                let n = listener.recv().await?;
                let event = if n.channel() == DONE_CHANNEL {
                    QueueEvent::Finished(JobId::from_client(n.payload()))
                } else {
                    QueueEvent::Queued
                };
                let _ = events.send(event);
            }
        };
        tokio::select! {
            result = listening => {
                let result: Result<(), sqlx::Error> = result;
                if let Err(e) = result {
                    tracing::warn!(error = %e, "not listening for queue notifications; retrying");
                }
                tokio::select! {
                    () = tokio::time::sleep(Duration::from_secs(1)) => {}
                    _ = closed.changed() => {}
                }
            }
            _ = closed.changed() => {}
        }
    }
}

impl Backend {
    /// Connects to and migrates the database of `url`; hears the queue's notifications
    /// when `listen`.
    pub(super) async fn open(url: &str, listen: bool) -> Result<Self, StoreError> {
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
        let (events, _) = broadcast::channel(EVENTS_KEPT);
        let (closed, closed_rx) = watch::channel(false);
        if listen {
            tokio::spawn(self::listen(pool.clone(), events.clone(), closed_rx));
        }
        Ok(Self {
            write: writer::Writer(pool.clone()),
            read: pool,
            events,
            closed,
        })
    }

    /// The queue's notifications from now on.
    pub(super) fn events(&self) -> broadcast::Receiver<QueueEvent> {
        self.events.subscribe()
    }

    pub async fn close(&self) {
        let _ = self.closed.send(true);
        // The one pool, writer's and readers'.
        self.read.close().await;
    }

    pub async fn ping(&self) -> Result<(), StoreError> {
        query("select 1").execute(&self.read).await?;
        Ok(())
    }

    pub async fn probe_write(&self) -> Result<(), StoreError> {
        self.ping().await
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
        sqlx::raw_sql("vacuum").execute(&self.write.0).await?;
        Ok(())
    }
}
