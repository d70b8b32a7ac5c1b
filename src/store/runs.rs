//! Queries on runs, their tags and their sample channels.

use super::ids::{CourseId, JobId, RunId};
use super::jobs::ensure_room;
use super::kinds::{RunKind, RunStatus};
use super::owner::{OWNER_COLUMNS, OWNER_VALUES, Owner, Visibility, push_visibility};
use super::run::{RUN_COLUMNS, RUN_SOURCES, RunRow, StoredRun};
use super::{NOW, Store, StoreError, blob};
use crate::model::params::ParamSet;
use crate::model::spec::Simulation;
use sqlx::{QueryBuilder, Row, Sqlite, SqliteConnection};
use std::collections::BTreeMap;

fn encode<T: serde::Serialize>(value: &T) -> Result<String, StoreError> {
    serde_json::to_string(value).map_err(|e| StoreError::Corrupt(e.to_string()))
}

/// Inserts a simulation run's row and tags with `status` inside a write transaction;
/// returns its `seq`. The row holds the whole simulation: parameters, excitation, initial
/// state and grid.
pub(super) async fn insert_simulation_row(
    tx: &mut SqliteConnection,
    run_id: &RunId,
    sim: &Simulation,
    status: RunStatus,
    owner: &Owner,
) -> Result<i64, StoreError> {
    let spec = &sim.spec;
    let run_seq: i64 = sqlx::query_scalar(&format!(
        "insert into runs (id, kind, name, status, created_at, params, excitation, initial, \
         duration_s, sample_rate_hz, n_samples, notes, {OWNER_COLUMNS}) \
         values (?, ?, ?, ?, {NOW}, ?, ?, ?, ?, ?, ?, ?, {OWNER_VALUES}) returning seq"
    ))
    .bind(run_id)
    .bind(RunKind::Simulation)
    .bind(&sim.meta.name)
    .bind(status)
    .bind(encode(&ParamSet::from_parts(spec.params, sim.terms))?)
    .bind(encode(&spec.excitation)?)
    .bind(sim.initial_input.as_ref().map(encode).transpose()?)
    .bind(spec.duration_s)
    .bind(spec.sample_rate_hz)
    .bind(spec.n_samples as i64)
    .bind(&sim.meta.notes)
    .bind(owner.course.as_ref())
    .bind(owner.team.as_ref())
    .bind(owner.author.as_ref())
    .fetch_one(&mut *tx)
    .await?;
    insert_tags(tx, run_seq, &sim.meta.tags).await?;
    Ok(run_seq)
}

/// Filters of `GET /api/v1/runs`.
#[derive(Debug, Clone, Default)]
pub struct RunFilter {
    pub kind: Option<RunKind>,
    /// Case-insensitive substring of the name.
    pub name: Option<String>,
    /// Every `(key, value)` must match.
    pub tags: Vec<(String, String)>,
    /// Only runs older than this `seq` (the cursor).
    pub before_seq: Option<i64>,
    /// Each `(parameter, min, max)`: the run's parameter lies within the bounds given.
    pub param_ranges: Vec<(&'static str, Option<f64>, Option<f64>)>,
    /// Oldest first instead of newest first (then `before_seq` means "after").
    pub oldest_first: bool,
    pub limit: i64,
    /// Which runs the caller may see.
    pub visibility: Visibility,
    /// Only the runs of this course.
    pub course: Option<CourseId>,
}

/// Inserts a run's tags inside a write transaction.
pub(super) async fn insert_tags(
    tx: &mut SqliteConnection,
    run_seq: i64,
    tags: &BTreeMap<String, String>,
) -> Result<(), StoreError> {
    for (key, value) in tags {
        sqlx::query("insert into run_tags (run_seq, key, value) values (?, ?, ?)")
            .bind(run_seq)
            .bind(key)
            .bind(value)
            .execute(&mut *tx)
            .await?;
    }
    Ok(())
}

/// Inserts a run's sample channels (little-endian f64 blobs) inside a write transaction.
pub(super) async fn insert_channels(
    tx: &mut SqliteConnection,
    run_seq: i64,
    channels: &[(&str, &[f64])],
) -> Result<(), StoreError> {
    if channels.is_empty() {
        return Ok(());
    }
    // One statement for all channels: one round trip to the database thread.
    let mut insert = QueryBuilder::<Sqlite>::new("insert into run_channels (run_seq, name, data) ");
    insert.push_values(channels, |mut row, (name, values)| {
        row.push_bind(run_seq)
            .push_bind(*name)
            .push_bind(blob::encode(values));
    });
    insert.build().execute(&mut *tx).await?;
    Ok(())
}

/// The stored channels `names` of the run at `run_seq`, decoded, read on `conn` (inside
/// the caller's transaction, so with the run's row from the same snapshot).
///
/// # Errors
/// [`StoreError::Corrupt`] when a blob is not a whole number of f64 values.
pub(super) async fn get_channels(
    conn: &mut SqliteConnection,
    run_seq: i64,
    names: &[&str],
) -> Result<BTreeMap<String, Vec<f64>>, StoreError> {
    let mut q = QueryBuilder::<Sqlite>::new("select name, data from run_channels where run_seq = ");
    q.push_bind(run_seq).push(" and name in (");
    let mut list = q.separated(", ");
    for n in names {
        list.push_bind(n.to_string());
    }
    q.push(")");
    let rows = q.build().fetch_all(&mut *conn).await?;
    let mut out = BTreeMap::new();
    for row in rows {
        let name: String = row.get(0);
        let data: Vec<u8> = row.get(1);
        let values = blob::decode(&data)
            .ok_or_else(|| StoreError::Corrupt(format!("channel {name} of run {run_seq}")))?;
        out.insert(name, values);
    }
    Ok(out)
}

impl Store {
    /// Inserts a run and its queued job `job_id` (whose spec is `job_spec`) in one
    /// transaction, unless `capacity` jobs are already waiting. Returns the run's id.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] at capacity; database errors.
    pub async fn insert_simulation(
        &self,
        job_id: &JobId,
        sim: &Simulation,
        job_spec: &str,
        capacity: usize,
        owner: &Owner,
    ) -> Result<RunId, StoreError> {
        let mut tx = self.write.begin().await?;
        ensure_room(&mut tx, capacity).await?;
        let run_id = RunId::new();
        let run_seq =
            insert_simulation_row(&mut tx, &run_id, sim, RunStatus::Queued, owner).await?;
        sqlx::query(&format!(
            "insert into jobs (id, kind, run_seq, status, spec, created_at, {OWNER_COLUMNS}) \
             select ?, 'simulation', seq, 'queued', ?, {NOW}, {OWNER_COLUMNS} from runs where seq = ?"
        ))
        .bind(job_id)
        .bind(job_spec)
        .bind(run_seq)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(run_id)
    }

    /// One run by its public id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_run(&self, id: &RunId) -> Result<StoredRun, StoreError> {
        let row: RunRow = sqlx::query_as(&format!(
            "select {RUN_COLUMNS} from {RUN_SOURCES} where r.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        row.decode()
    }

    /// Runs matching `filter`, newest first.
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_runs(&self, filter: &RunFilter) -> Result<Vec<StoredRun>, StoreError> {
        let mut q = QueryBuilder::<Sqlite>::new(format!(
            "select {RUN_COLUMNS} from {RUN_SOURCES} where 1 = 1"
        ));
        if let Some(kind) = &filter.kind {
            q.push(" and r.kind = ").push_bind(*kind);
        }
        if let Some(name) = &filter.name {
            let escaped = name
                .replace('\\', "\\\\")
                .replace('%', "\\%")
                .replace('_', "\\_");
            q.push(" and r.name like ")
                .push_bind(format!("%{escaped}%"))
                .push(" escape '\\'");
        }
        for (key, value) in &filter.tags {
            q.push(" and exists (select 1 from run_tags t where t.run_seq = r.seq and t.key = ")
                .push_bind(key.clone())
                .push(" and t.value = ")
                .push_bind(value.clone())
                .push(")");
        }
        for (name, lo, hi) in &filter.param_ranges {
            // `name` is one of the fixed parameter names, never client text.
            let path = format!("'$.{name}'");
            if let Some(lo) = lo {
                q.push(format!(" and json_extract(r.params, {path}) >= "))
                    .push_bind(*lo);
            }
            if let Some(hi) = hi {
                q.push(format!(" and json_extract(r.params, {path}) <= "))
                    .push_bind(*hi);
            }
        }
        push_visibility(&mut q, &filter.visibility, "r");
        if let Some(course) = &filter.course {
            q.push(" and co.id = ")
                .push_bind(course.as_str().to_string());
        }
        if let Some(cursor) = filter.before_seq {
            q.push(if filter.oldest_first {
                " and r.seq > "
            } else {
                " and r.seq < "
            })
            .push_bind(cursor);
        }
        q.push(if filter.oldest_first {
            " order by r.seq asc limit "
        } else {
            " order by r.seq desc limit "
        })
        .push_bind(filter.limit);
        let rows: Vec<RunRow> = q.build_query_as().fetch_all(&self.read).await?;
        rows.into_iter().map(RunRow::decode).collect()
    }

    /// Deletes a run with its samples, tags and job.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn delete_run(&self, id: &RunId) -> Result<(), StoreError> {
        let done = sqlx::query("delete from runs where id = ?")
            .bind(id)
            .execute(&self.write)
            .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    /// Total size of the database file in bytes (page count × page size).
    ///
    /// # Errors
    /// Database errors.
    pub async fn file_size_bytes(&self) -> Result<i64, StoreError> {
        let pages: i64 = sqlx::query_scalar("pragma page_count")
            .fetch_one(&self.write)
            .await?;
        let size: i64 = sqlx::query_scalar("pragma page_size")
            .fetch_one(&self.write)
            .await?;
        Ok(pages * size)
    }

    /// Rebuilds the file without free pages and folds the WAL into it.
    ///
    /// # Errors
    /// Database errors.
    pub async fn vacuum(&self) -> Result<(), StoreError> {
        sqlx::query("vacuum").execute(&self.write).await?;
        sqlx::query("pragma wal_checkpoint(truncate)")
            .execute(&self.write)
            .await?;
        Ok(())
    }
}
