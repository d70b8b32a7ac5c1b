//! `quartercar db copy`: every row of one database into another, empty one, on either
//! backend (SQLite to PostgreSQL when a department outgrows one process, and back).
//!
//! Both databases are opened (and so migrated) by this binary first, so both have its
//! schema. The source is read in one snapshot (the server may keep serving meanwhile),
//! table by table with parents before the tables that reference them; the rows pass
//! through a short channel to the target, which writes them in one transaction and,
//! before it commits, reads every table back and compares its row count and checksum with
//! the source's. A target that holds any row is refused; a failed copy leaves the target
//! as it was. Ids, times, documents, sample blobs, original uploads, token and session
//! hashes and the jobs' queue state are copied as they are: a job that was running in the
//! source is taken over when its lease runs out, as after a crash.

use super::tables::{Cell, Checksum, plan};
use super::{Engine, Store, StoreError};
use tokio::sync::mpsc;

/// Rows in flight between the two ends (a row may be a channel of megabytes).
const ROWS_IN_FLIGHT: usize = 64;

/// What the source end sends the target end.
#[derive(Debug)]
pub enum Message {
    /// A row of the plan's table number `table`, its cells of the target's kinds.
    Row { table: usize, cells: Vec<Cell> },
    /// Every row was sent: each table's row count and checksum, in the plan's order.
    End(Vec<Checksum>),
}

/// Copies every row of the database `from` into the empty database `to` (URLs or paths,
/// as [`Store::open`] takes them) and returns `(table, checksum)` of each table copied,
/// in the order copied.
///
/// # Errors
/// When either database cannot be opened, their schemas differ, the target holds rows,
/// a value does not fit the target, or what was written does not match what was read
/// (nothing is then committed).
pub async fn copy_database(from: &str, to: &str) -> Result<Vec<(String, Checksum)>, StoreError> {
    let source = Store::open(from).await?;
    let target = Store::open(to).await?;
    let result = copy_between(&source, &target).await;
    source.close().await;
    target.close().await;
    result
}

async fn copy_between(
    source: &Store,
    target: &Store,
) -> Result<Vec<(String, Checksum)>, StoreError> {
    let plans = plan(&source.table_shapes().await?, &target.table_shapes().await?)
        .map_err(StoreError::Mismatch)?;
    let (out, input) = mpsc::channel(ROWS_IN_FLIGHT);
    let sending = {
        let (source, plans) = (source.clone(), plans.clone());
        tokio::spawn(async move { source.send_tables(&plans, out).await })
    };
    let received = target.receive_tables(&plans, input).await;
    // The source's failure is the cause when the target saw the rows stop.
    let sent = sending
        .await
        .map_err(|e| StoreError::Mismatch(format!("the source's reader ended: {e}")))?;
    let sums = match (sent, received) {
        (Err(e), Err(StoreError::Mismatch(_))) | (Err(e), Ok(_)) => return Err(e),
        (_, received) => received?,
    };
    Ok(plans.into_iter().map(|p| p.name).zip(sums).collect())
}

impl Store {
    /// See [`super::tables`]: the tables, columns and references of this database.
    async fn table_shapes(&self) -> Result<Vec<super::tables::TableShape>, StoreError> {
        match &self.engine {
            Engine::Sqlite(b) => b.table_shapes().await,
            Engine::Postgres(b) => b.table_shapes().await,
        }
    }

    async fn send_tables(
        &self,
        plans: &[super::tables::TablePlan],
        out: mpsc::Sender<Message>,
    ) -> Result<(), StoreError> {
        match &self.engine {
            Engine::Sqlite(b) => b.send_tables(plans, out).await,
            Engine::Postgres(b) => b.send_tables(plans, out).await,
        }
    }

    async fn receive_tables(
        &self,
        plans: &[super::tables::TablePlan],
        input: mpsc::Receiver<Message>,
    ) -> Result<Vec<Checksum>, StoreError> {
        match &self.engine {
            Engine::Sqlite(b) => b.receive_tables(plans, input).await,
            Engine::Postgres(b) => b.receive_tables(plans, input).await,
        }
    }
}
