//! Whole tables, for `quartercar db copy`: what tables and columns this database has,
//! every row of a plan's tables read in one snapshot, and the same rows written into an
//! empty database in one transaction that checks, before it commits, that it holds
//! exactly what was read (row counts and checksums, see [`crate::store::tables`]).

use super::Backend;
use super::dialect::*;
use crate::store::StoreError;
use crate::store::copy::Message;
use crate::store::tables::{Cell, Checksum, Kind, TablePlan, TableShape, TableSum};
use futures_util::TryStreamExt;
use sqlx::Row;
use tokio::sync::mpsc;

/// The cells of `row`, whose columns are declared of `kinds` at this end.
fn cells(row: &DbRow, kinds: impl Iterator<Item = Kind>) -> Result<Vec<Cell>, sqlx::Error> {
    kinds
        .enumerate()
        .map(|(i, kind)| {
            Ok(match kind {
                Kind::Integer => row.try_get::<Option<i64>, _>(i)?.map(Cell::Integer),
                Kind::Real => row.try_get::<Option<f64>, _>(i)?.map(Cell::Real),
                Kind::Text => row.try_get::<Option<String>, _>(i)?.map(Cell::Text),
                Kind::Blob => row.try_get::<Option<Vec<u8>>, _>(i)?.map(Cell::Blob),
                Kind::Boolean => row.try_get::<Option<bool>, _>(i)?.map(Cell::Boolean),
            }
            .unwrap_or(Cell::Null))
        })
        .collect()
}

/// `select` of every row of `plan`'s table, its columns in the plan's order; by `seq`
/// where the table has one, so that a row comes after the rows of its own table it
/// references (a sweep's chunks after the sweep).
fn select_all(plan: &TablePlan) -> String {
    let order = if plan.columns.iter().any(|(c, _, _)| c == "seq") {
        " order by \"seq\""
    } else {
        ""
    };
    format!(
        "select {} from \"{}\"{order}",
        plan.column_list(),
        plan.name
    )
}

/// The checksum of every row of `plan`'s table as this end (the target) holds it.
async fn checksum(conn: &mut DbConnection, plan: &TablePlan) -> Result<Checksum, StoreError> {
    let sql = select_all(plan);
    let mut rows = query(&sql).fetch(conn);
    let mut sum = TableSum::default();
    while let Some(row) = rows.try_next().await? {
        sum.add(&cells(&row, plan.columns.iter().map(|c| c.2))?);
    }
    Ok(sum.finish())
}

/// Inserts one row of `plan`'s table, `cells` already of the target's kinds.
async fn insert(
    conn: &mut DbConnection,
    plan: &TablePlan,
    sql: &str,
    cells: Vec<Cell>,
) -> Result<(), StoreError> {
    let mut q = query(sql);
    for (cell, (_, _, kind)) in cells.into_iter().zip(&plan.columns) {
        q = match (cell, kind) {
            (Cell::Null, Kind::Integer) => q.bind(None::<i64>),
            (Cell::Null, Kind::Real) => q.bind(None::<f64>),
            (Cell::Null, Kind::Text) => q.bind(None::<String>),
            (Cell::Null, Kind::Blob) => q.bind(None::<Vec<u8>>),
            (Cell::Null, Kind::Boolean) => q.bind(None::<bool>),
            (Cell::Integer(i), _) => q.bind(i),
            (Cell::Real(x), _) => q.bind(x),
            (Cell::Text(t), _) => q.bind(t),
            (Cell::Blob(b), _) => q.bind(b),
            (Cell::Boolean(b), _) => q.bind(b),
        };
    }
    q.execute(conn).await?;
    Ok(())
}

impl Backend {
    /// The tables of the store's schema (the migrations' own bookkeeping left out), with
    /// their columns and references.
    pub async fn table_shapes(&self) -> Result<Vec<TableShape>, StoreError> {
        let names: Vec<String> = query_scalar(TABLES).fetch_all(&self.read).await?;
        let mut shapes = Vec::with_capacity(names.len());
        for name in names {
            let mut columns = Vec::new();
            let mut generated = None;
            let declared: Vec<(String, String, String)> = query_as(COLUMNS)
                .bind(&name)
                .fetch_all(&self.read)
                .await?;
            for (column, ty, identity) in declared {
                let kind = Kind::of_declared(&ty).ok_or_else(|| {
                    StoreError::Invalid(format!("{name}.{column} has the unknown type {ty}"))
                })?;
                if identity.eq_ignore_ascii_case("yes") {
                    generated = Some(column.clone());
                }
                columns.push((column, kind));
            }
            let parents = query_scalar(REFERENCES)
                .bind(&name)
                .fetch_all(&self.read)
                .await?
                .into_iter()
                .collect();
            shapes.push(TableShape {
                name,
                columns,
                generated,
                parents,
            });
        }
        Ok(shapes)
    }

    /// Sends every row of `plans`' tables, in one snapshot, converted to the target's
    /// kinds, then [`Message::End`] with each table's checksum. Stops early, without an
    /// error, when the receiver has stopped (it reports why).
    pub async fn send_tables(
        &self,
        plans: &[TablePlan],
        out: mpsc::Sender<Message>,
    ) -> Result<(), StoreError> {
        let mut snapshot = self.snapshot().await?;
        let mut sums = Vec::with_capacity(plans.len());
        for (table, plan) in plans.iter().enumerate() {
            let sql = select_all(plan);
            let mut rows = query(&sql).fetch(&mut *snapshot);
            let mut sum = TableSum::default();
            while let Some(row) = rows.try_next().await? {
                let read = cells(&row, plan.columns.iter().map(|c| c.1))?;
                let cells = read
                    .into_iter()
                    .zip(&plan.columns)
                    .map(|(cell, (column, _, kind))| {
                        cell.into_kind(*kind)
                            .map_err(|e| StoreError::Invalid(format!("{}.{column}: {e}", plan.name)))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                sum.add(&cells);
                if out.send(Message::Row { table, cells }).await.is_err() {
                    return Ok(());
                }
            }
            sums.push(sum.finish());
        }
        snapshot.commit().await?;
        let _ = out.send(Message::End(sums)).await;
        Ok(())
    }

    /// Writes the rows `input` brings into `plans`' tables, which must all be empty, in
    /// one transaction; commits only when every table then holds exactly the rows the
    /// source counted and summed ([`Message::End`]). Returns the tables' checksums.
    pub async fn receive_tables(
        &self,
        plans: &[TablePlan],
        mut input: mpsc::Receiver<Message>,
    ) -> Result<Vec<Checksum>, StoreError> {
        let mut tx = self.write.begin().await?;
        for plan in plans {
            let rows: i64 = query_scalar(&format!("select count(*) from \"{}\"", plan.name))
                .fetch_one(&mut *tx)
                .await?;
            if rows > 0 {
                return Err(StoreError::TargetNotEmpty {
                    table: plan.name.clone(),
                    rows,
                });
            }
        }
        let inserts: Vec<String> = plans
            .iter()
            .map(|p| {
                let marks = vec!["?"; p.columns.len()].join(", ");
                format!("insert into \"{}\" ({}) values ({marks})", p.name, p.column_list())
            })
            .collect();
        let sent = loop {
            match input.recv().await {
                Some(Message::Row { table, cells }) => {
                    insert(&mut tx, &plans[table], &inserts[table], cells).await?;
                }
                Some(Message::End(sums)) => break sums,
                // The source stopped: it reports why; nothing here is committed.
                None => return Err(StoreError::Mismatch("the source stopped sending".into())),
            }
        };
        let mut held = Vec::with_capacity(plans.len());
        for (plan, sent) in plans.iter().zip(&sent) {
            if let Some(column) = &plan.generated {
                query(&continue_generated(&plan.name, column))
                    .execute(&mut *tx)
                    .await?;
            }
            let sum = checksum(&mut tx, plan).await?;
            if sum != *sent {
                return Err(StoreError::Mismatch(format!(
                    "{}: {} rows read with checksum {}, {} rows written with checksum {}",
                    plan.name, sent.rows, sent.sha256, sum.rows, sum.sha256
                )));
            }
            held.push(sum);
        }
        tx.commit().await?;
        Ok(held)
    }
}
