//! The writing side of a PostgreSQL store: its pool, with the calls the shared queries
//! make of the SQLite backend's single writer (PostgreSQL's row locks let many
//! connections write at once).

use sqlx::pool::PoolConnection;
use sqlx::{PgPool, Postgres, Transaction};

/// The pool, as the shared queries write through it.
#[derive(Debug, Clone)]
pub struct Writer(pub PgPool);

impl Writer {
    /// A connection of the pool.
    ///
    /// # Errors
    /// [`sqlx::Error::PoolTimedOut`] when none is free in time.
    pub async fn acquire(&self) -> Result<PoolConnection<Postgres>, sqlx::Error> {
        self.0.acquire().await
    }

    /// A transaction on a connection of the pool.
    ///
    /// # Errors
    /// As [`Writer::acquire`], or when `BEGIN` fails.
    pub async fn begin(&self) -> Result<Transaction<'static, Postgres>, sqlx::Error> {
        self.0.begin().await
    }
}
