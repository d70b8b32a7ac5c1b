//! Queries on runs, their tags and their sample channels.

use super::jobs::ensure_room;
use super::{NOW, Store, StoreError, blob, new_id};
use sqlx::{QueryBuilder, Row, Sqlite, SqliteConnection};
use std::collections::BTreeMap;

/// A stored run, as read back (JSON documents still as text).
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct RunRow {
    pub seq: i64,
    pub id: String,
    pub kind: String,
    pub name: String,
    pub status: String,
    pub error: Option<String>,
    pub created_at: String,
    pub finished_at: Option<String>,
    pub params: Option<String>,
    pub excitation: Option<String>,
    pub initial: Option<String>,
    pub duration_s: Option<f64>,
    pub sample_rate_hz: Option<f64>,
    pub n_samples: Option<i64>,
    pub offset_m: Option<f64>,
    pub notes: Option<String>,
    pub analysis: Option<String>,
    pub job_id: Option<String>,
    pub job_status: Option<String>,
    pub job_progress: Option<f64>,
    /// Names of the stored channels, comma-separated.
    pub stored_channels: Option<String>,
    /// Experiments only: the upload's metadata (JSON).
    pub experiment: Option<String>,
    /// Experiments only: how the parser read the file (JSON).
    pub diagnostics: Option<String>,
    pub original_filename: Option<String>,
    pub original_media_type: Option<String>,
    pub original_size_bytes: Option<i64>,
    pub original_sha256: Option<String>,
    /// The tags as a JSON object, as SQLite's `json_group_object` writes it.
    #[sqlx(json)]
    pub tags: BTreeMap<String, String>,
}

/// A simulation to queue: the run's row and the job that will compute it.
#[derive(Debug, Clone)]
pub struct NewSimulation {
    pub name: String,
    pub tags: BTreeMap<String, String>,
    pub notes: Option<String>,
    pub params_json: String,
    pub excitation_json: String,
    pub initial_json: Option<String>,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
    pub n_samples: i64,
    pub offset_m: Option<f64>,
    /// The request the worker runs.
    pub spec_json: String,
}

/// Identifiers of a newly queued run and its job.
#[derive(Debug, Clone)]
pub struct Queued {
    pub run_seq: i64,
    pub run_id: String,
    pub job_id: String,
}

/// Inserts a simulation run's row and tags with `status` inside a write transaction;
/// returns its `seq`.
pub(crate) async fn insert_run_row(
    tx: &mut SqliteConnection,
    run_id: &str,
    new: &NewSimulation,
    status: &str,
) -> Result<i64, StoreError> {
    let run_seq: i64 = sqlx::query_scalar(&format!(
        "insert into runs (id, kind, name, status, created_at, params, excitation, initial, \
         duration_s, sample_rate_hz, n_samples, offset_m, notes) \
         values (?, 'simulation', ?, ?, {NOW}, ?, ?, ?, ?, ?, ?, ?, ?) returning seq"
    ))
    .bind(run_id)
    .bind(&new.name)
    .bind(status)
    .bind(&new.params_json)
    .bind(&new.excitation_json)
    .bind(&new.initial_json)
    .bind(new.duration_s)
    .bind(new.sample_rate_hz)
    .bind(new.n_samples)
    .bind(new.offset_m)
    .bind(&new.notes)
    .fetch_one(&mut *tx)
    .await?;
    insert_tags(tx, run_seq, &new.tags).await?;
    Ok(run_seq)
}

/// Filters of `GET /api/v1/runs`.
#[derive(Debug, Clone, Default)]
pub struct RunFilter {
    pub kind: Option<String>,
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
}

const RUN_COLUMNS: &str = "r.seq, r.id, r.kind, r.name, r.status, r.error, r.created_at, \
    r.finished_at, r.params, r.excitation, r.initial, r.duration_s, r.sample_rate_hz, \
    r.n_samples, r.offset_m, r.notes, r.analysis, j.id as job_id, j.status as job_status, \
    j.progress as job_progress, \
    (select group_concat(c.name) from run_channels c where c.run_seq = r.seq) as stored_channels, \
    e.metadata as experiment, e.diagnostics, e.filename as original_filename, \
    e.media_type as original_media_type, e.size_bytes as original_size_bytes, \
    e.sha256 as original_sha256, \
    (select coalesce(json_group_object(t.key, t.value), '{}') from run_tags t where t.run_seq = r.seq) as tags";

/// The runs with their job (simulations) or experiment row (uploads).
const RUN_SOURCES: &str = "runs r left join jobs j on j.run_seq = r.seq \
    left join experiments e on e.run_seq = r.seq";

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

impl Store {
    /// Inserts a run and its queued job in one transaction, unless `capacity` jobs are
    /// already waiting.
    ///
    /// # Errors
    /// [`StoreError::QueueFull`] at capacity; database errors.
    pub async fn insert_simulation(
        &self,
        run_id: &str,
        new: &NewSimulation,
        capacity: usize,
    ) -> Result<Queued, StoreError> {
        let mut tx = self.write.begin().await?;
        ensure_room(&mut tx, capacity).await?;
        let run_seq = insert_run_row(&mut tx, run_id, new, "queued").await?;
        let job_id = new_id();
        sqlx::query(&format!(
            "insert into jobs (id, run_seq, status, spec, created_at) values (?, ?, 'queued', ?, {NOW})"
        ))
        .bind(&job_id)
        .bind(run_seq)
        .bind(&new.spec_json)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Queued {
            run_seq,
            run_id: run_id.to_string(),
            job_id,
        })
    }

    /// One run by its public id.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn get_run(&self, id: &str) -> Result<RunRow, StoreError> {
        let run: RunRow = sqlx::query_as(&format!(
            "select {RUN_COLUMNS} from {RUN_SOURCES} where r.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        Ok(run)
    }

    /// Runs matching `filter`, newest first.
    ///
    /// # Errors
    /// Database errors.
    pub async fn list_runs(&self, filter: &RunFilter) -> Result<Vec<RunRow>, StoreError> {
        let mut q = QueryBuilder::<Sqlite>::new(format!(
            "select {RUN_COLUMNS} from {RUN_SOURCES} where 1 = 1"
        ));
        if let Some(kind) = &filter.kind {
            q.push(" and r.kind = ").push_bind(kind.clone());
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
        Ok(q.build_query_as().fetch_all(&self.read).await?)
    }

    /// Deletes a run with its samples, tags and job.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is none.
    pub async fn delete_run(&self, id: &str) -> Result<(), StoreError> {
        let done = sqlx::query("delete from runs where id = ?")
            .bind(id)
            .execute(&self.write)
            .await?;
        if done.rows_affected() == 0 {
            return Err(StoreError::NotFound);
        }
        Ok(())
    }

    /// The stored channels of a run, decoded, in storage order of `names`.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when a blob is not a whole number of f64 values.
    pub async fn get_channels(
        &self,
        run_seq: i64,
        names: &[&str],
    ) -> Result<BTreeMap<String, Vec<f64>>, StoreError> {
        let mut q =
            QueryBuilder::<Sqlite>::new("select name, data from run_channels where run_seq = ");
        q.push_bind(run_seq).push(" and name in (");
        let mut list = q.separated(", ");
        for n in names {
            list.push_bind(n.to_string());
        }
        q.push(")");
        let rows = q.build().fetch_all(&self.read).await?;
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
