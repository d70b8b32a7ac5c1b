//! The one connection that writes the SQLite file, held behind a lock instead of a pool.
//!
//! A pool of one connection would serialise the writes just as well, but sqlx's pool
//! hands a returned connection to the next caller only after a task it spawns has pinged
//! the connection's thread: two more hand-offs between threads after every transaction,
//! during which the writer does nothing. On a busy server that was a large part of the
//! time the single writer is held. Here the next caller has the connection the moment the
//! lock is released.
//!
//! Every transaction is a [`WriteTx`]. Dropping one that was not committed (an error, a
//! request cancelled mid-way) queues its rollback on the connection before the lock is
//! released, so the next caller's statements run after it.

use crate::store::BUSY_TIMEOUT;
use sqlx::sqlite::{SqliteConnectOptions, SqliteConnection};
use sqlx::{ConnectOptions, Connection, Database, Sqlite, TransactionManager};
use std::ops::{Deref, DerefMut};
use std::sync::Arc;
use tokio::sync::{MappedMutexGuard, Mutex, MutexGuard};

type Manager = <Sqlite as Database>::TransactionManager;

/// The writing connection, shared by the store's clones.
#[derive(Debug, Clone)]
pub struct Writer(Arc<Shared>);

#[derive(Debug)]
struct Shared {
    /// `None` once closed.
    conn: Mutex<Option<SqliteConnection>>,
    /// To open it again.
    options: SqliteConnectOptions,
}

/// The writing connection, held until dropped.
pub type WriterConnection<'a> = MappedMutexGuard<'a, SqliteConnection>;

impl Writer {
    /// Opens the connection.
    ///
    /// # Errors
    /// When the file cannot be opened.
    pub async fn connect(options: SqliteConnectOptions) -> Result<Self, sqlx::Error> {
        let conn = options.connect().await?;
        Ok(Self(Arc::new(Shared {
            conn: Mutex::new(Some(conn)),
            options,
        })))
    }

    /// The connection, once no one else holds it, outside any transaction.
    ///
    /// A write that fails for a full disk (or an I/O error) may have SQLite roll its
    /// transaction back by itself; the `ROLLBACK` that follows then fails, and sqlx still
    /// counts the transaction as open, so its next `begin` would be a `SAVEPOINT` whose
    /// release commits nothing. Such a connection is replaced by a fresh one.
    ///
    /// # Errors
    /// [`sqlx::Error::PoolTimedOut`] after [`BUSY_TIMEOUT`] of waiting,
    /// [`sqlx::Error::PoolClosed`] once closed, or the error of reopening.
    pub async fn acquire(&self) -> Result<WriterConnection<'_>, sqlx::Error> {
        let guard = tokio::time::timeout(BUSY_TIMEOUT, self.0.conn.lock())
            .await
            .map_err(|_| sqlx::Error::PoolTimedOut)?;
        let mut conn =
            MutexGuard::try_map(guard, Option::as_mut).map_err(|_| sqlx::Error::PoolClosed)?;
        if conn.is_in_transaction() {
            // A rollback queued by a dropped transaction may not have run yet.
            conn.ping().await?;
        }
        if conn.is_in_transaction() {
            tracing::warn!("the writer was left inside a transaction; reconnecting");
            let stale = std::mem::replace(&mut *conn, self.0.options.connect().await?);
            if let Err(e) = stale.close_hard().await {
                tracing::debug!(error = %e, "closing the stale writer");
            }
        }
        Ok(conn)
    }

    /// A transaction on the connection.
    ///
    /// # Errors
    /// As [`Writer::acquire`], or when `BEGIN` fails.
    pub async fn begin(&self) -> Result<WriteTx<'_>, sqlx::Error> {
        let mut conn = self.acquire().await?;
        Manager::begin(&mut conn, None).await?;
        Ok(WriteTx { conn, open: true })
    }

    /// Closes the connection; later calls get [`sqlx::Error::PoolClosed`].
    pub async fn close(&self) {
        if let Some(conn) = self.0.conn.lock().await.take()
            && let Err(e) = conn.close().await
        {
            tracing::warn!(error = %e, "could not close the writer");
        }
    }
}

/// A write transaction, holding the connection: committed by [`WriteTx::commit`], rolled
/// back when dropped otherwise.
pub struct WriteTx<'a> {
    conn: WriterConnection<'a>,
    open: bool,
}

impl WriteTx<'_> {
    /// Commits.
    ///
    /// # Errors
    /// When `COMMIT` fails (the transaction is then rolled back).
    pub async fn commit(mut self) -> Result<(), sqlx::Error> {
        Manager::commit(&mut self.conn).await?;
        self.open = false;
        Ok(())
    }
}

impl Drop for WriteTx<'_> {
    fn drop(&mut self) {
        if self.open {
            Manager::start_rollback(&mut self.conn);
        }
    }
}

impl Deref for WriteTx<'_> {
    type Target = SqliteConnection;
    fn deref(&self) -> &SqliteConnection {
        &self.conn
    }
}

impl DerefMut for WriteTx<'_> {
    fn deref_mut(&mut self) -> &mut SqliteConnection {
        &mut self.conn
    }
}
