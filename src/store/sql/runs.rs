//! The queries of [`crate::store::runs`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use super::jobs::{NEW_JOB_COLUMNS, NEW_JOB_VALUES, QUEUED, capacity_bound, job_values, key_taken};
use super::owner::{OWNER_COLUMNS, OWNER_VALUES, push_visibility};
use super::run::{PROFILE_COLUMNS, PROFILE_JOIN, RUN_COLUMNS, RUN_SOURCES};
use crate::model::excitation::Excitation;
use crate::model::params::ParamSet;
use crate::model::spec::Simulation;
use crate::store::ids::RunId;
use crate::store::jobs::NewJob;
use crate::store::kinds::{RunKind, RunStatus};
use crate::store::owner::Owner;
use crate::store::run::{RunRow, StoredRun};
use crate::store::runs::*;
use super::profiles::{delete_unused_profile, insert_profile};
use crate::store::profiles::{self, ProfileBlobs};
use crate::store::{StoreError, blob};
use sqlx::{QueryBuilder, Row};
use std::collections::BTreeMap;
use std::ops::Range;

fn encode<T: serde::Serialize>(value: &T) -> Result<String, StoreError> {
    serde_json::to_string(value).map_err(|e| StoreError::Corrupt(e.to_string()))
}

/// Inserts a simulation run's row and tags with `status` inside a write transaction;
/// returns its `seq`. The row holds the whole simulation (parameters, excitation, initial
/// state and grid) but a profile's samples, which go to `profiles` once: `profile` is
/// their blobs, from [`ProfileBlobs::of_excitation`] of the same simulation.
pub(super) async fn insert_simulation_row(
    tx: &mut DbConnection,
    run_id: &RunId,
    (sim, profile): (&Simulation, Option<&ProfileBlobs>),
    status: RunStatus,
    owner: &Owner,
) -> Result<i64, StoreError> {
    let spec = &sim.spec;
    if let Some(profile) = profile {
        insert_profile(tx, profile).await?;
    }
    let run_seq: i64 = query_scalar(&format!(
        "insert into runs (id, kind, name, status, created_at, params, excitation, \
         profile_digest, initial, duration_s, sample_rate_hz, n_samples, notes, \
         {OWNER_COLUMNS}) \
         values (?, ?, ?, ?, {NOW}, ?, ?, ?, ?, ?, ?, ?, ?, {OWNER_VALUES}) returning seq"
    ))
    .bind(run_id)
    .bind(RunKind::Simulation)
    .bind(&sim.meta.name)
    .bind(status)
    .bind(encode(&ParamSet::from_parts(spec.params, sim.terms))?)
    .bind(profiles::column_of(&spec.excitation)?)
    .bind(profile.map(|p| p.digest.as_str()))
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

/// Inserts a run's tags inside a write transaction.
pub(super) async fn insert_tags(
    tx: &mut DbConnection,
    run_seq: i64,
    tags: &BTreeMap<String, String>,
) -> Result<(), StoreError> {
    for (key, value) in tags {
        query("insert into run_tags (run_seq, key, value) values (?, ?, ?)")
            .bind(run_seq)
            .bind(key)
            .bind(value)
            .execute(&mut *tx)
            .await?;
    }
    Ok(())
}

/// A run's sample channels, named, as the little-endian f64 blobs they are stored as.
pub(super) type EncodedChannels<'a> = Vec<(&'a str, Vec<u8>)>;

/// Encodes channels for [`insert_channels`], before the write transaction begins (the
/// single writer is not held while they are copied).
pub(super) fn encode_channels<'a>(channels: &[(&'a str, &[f64])]) -> EncodedChannels<'a> {
    channels
        .iter()
        .map(|(name, values)| (*name, blob::encode(values)))
        .collect()
}

/// Inserts a run's sample channels inside a write transaction.
pub(super) async fn insert_channels(
    tx: &mut DbConnection,
    run_seq: i64,
    channels: &[(&str, Vec<u8>)],
) -> Result<(), StoreError> {
    if channels.is_empty() {
        return Ok(());
    }
    // One statement for all channels: one round trip to the database thread.
    let mut insert = QueryBuilder::<Db>::new("insert into run_channels (run_seq, name, data) ");
    insert.push_values(channels, |mut row, (name, blob)| {
        row.push_bind(run_seq).push_bind(*name).push_bind(blob.as_slice());
    });
    insert.build().execute(&mut *tx).await?;
    Ok(())
}

/// The stored channels `names` of the run `run_id` at `run_seq`, decoded, in one
/// statement (so from one snapshot of the database: the run and its channels, whole or
/// the samples `rows` of each, read from the database as that part of their bytes);
/// `None` when that run is gone or not finished (SQLite may give a deleted run's `seq` to
/// a new one, hence the id).
///
/// # Errors
/// [`StoreError::Corrupt`] when a blob is not a whole number of f64 values.
pub(super) async fn get_run_channels(
    pool: &sqlx::Pool<Db>,
    (run_seq, run_id): (i64, &RunId),
    names: &[&str],
    rows: Option<Range<usize>>,
) -> Result<Option<BTreeMap<String, Vec<f64>>>, StoreError> {
    let mut q = QueryBuilder::<Db>::new("select c.name, ");
    match rows {
        // `substr` counts bytes from 1, on both backends.
        Some(rows) => {
            let byte = |k: usize| i64::try_from(k.saturating_mul(8)).unwrap_or(i64::MAX);
            q.push("substr(c.data, cast(")
                .push_bind(byte(rows.start).saturating_add(1))
                .push(" as integer), cast(")
                .push_bind(byte(rows.len()))
                .push(" as integer))")
        }
        None => q.push("c.data"),
    };
    q.push(" from runs r left join run_channels c on c.run_seq = r.seq");
    // `in ()` is a syntax error on PostgreSQL (SQLite accepts it): no channel then.
    if names.is_empty() {
        q.push(" and 1 = 0");
    } else {
        q.push(" and c.name in (");
        let mut list = q.separated(", ");
        for n in names {
            list.push_bind(n.to_string());
        }
        q.push(")");
    }
    q.push(" where r.seq = ")
        .push_bind(run_seq)
        .push(" and r.id = ")
        .push_bind(run_id.as_str().to_string())
        .push(" and r.status = 'succeeded'");
    let rows = q.build().fetch_all(pool).await?;
    if rows.is_empty() {
        return Ok(None);
    }
    let mut out = BTreeMap::new();
    for row in rows {
        let (Some(name), Some(data)) = (
            row.get::<Option<String>, _>(0),
            row.get::<Option<Vec<u8>>, _>(1),
        ) else {
            continue;
        };
        let values = blob::decode(&data)
            .ok_or_else(|| StoreError::Corrupt(format!("channel {name} of run {run_seq}")))?;
        out.insert(name, values);
    }
    Ok(Some(out))
}

impl Backend {
    pub async fn insert_simulation(
        &self,
        job: &NewJob<'_>,
        sim: &Simulation,
    ) -> Result<RunId, StoreError> {
        let profile = ProfileBlobs::of_excitation_blocking(&sim.spec.excitation).await?;
        let mut tx = self.write.begin().await?;
        lock_queue(&mut tx).await?;
        let run_id = RunId::new();
        let new = (sim, profile.as_ref());
        let run_seq =
            insert_simulation_row(&mut tx, &run_id, new, RunStatus::Queued, job.owner).await?;
        // The queue's room is checked in the job's insert (one statement fewer while the
        // writer is held); with no room the transaction, run and all, is rolled back.
        let sql = format!(
            "insert into jobs ({NEW_JOB_COLUMNS}, kind, run_seq, status, created_at, \
             {OWNER_COLUMNS}) select {NEW_JOB_VALUES}, 'simulation', seq, 'queued', {NOW}, \
             {OWNER_COLUMNS} from runs where seq = ? and {QUEUED} < ?"
        );
        let inserted = job_values(query(&sql), job)
            .bind(run_seq)
            .bind(capacity_bound(job))
            .execute(&mut *tx)
            .await
            .map_err(key_taken)?;
        if inserted.rows_affected() == 0 {
            return Err(StoreError::QueueFull {
                capacity: job.capacity,
            });
        }
        notify(&mut tx, crate::store::QUEUED_CHANNEL, "").await?;
        tx.commit().await.map_err(crate::store::unconfirmed)?;
        Ok(run_id)
    }

    pub async fn get_run(&self, id: &RunId) -> Result<StoredRun, StoreError> {
        let row: RunRow = query_as(&format!(
            "select {RUN_COLUMNS}, {PROFILE_COLUMNS} from {RUN_SOURCES} {PROFILE_JOIN} \
             where r.id = ?"
        ))
        .bind(id)
        .fetch_one(&self.read)
        .await?;
        row.decode()
    }

    pub async fn list_runs(&self, filter: &RunFilter) -> Result<Vec<StoredRun>, StoreError> {
        let mut q = QueryBuilder::<Db>::new(format!(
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
            q.push(format!(" and r.name {LIKE} "))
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
            let value = param_number(name);
            if let Some(lo) = lo {
                q.push(format!(" and {value} >= ")).push_bind(*lo);
            }
            if let Some(hi) = hi {
                q.push(format!(" and {value} <= ")).push_bind(*hi);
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

    pub async fn move_earlier_profiles(&self) -> Result<usize, StoreError> {
        // A profile excitation written whole starts with its tag (serde writes `kind`
        // first); a stub has a digest beside it.
        let earlier: Vec<i64> = query_scalar(
            "select seq from runs where kind = 'simulation' and profile_digest is null \
             and excitation like '{\"kind\":\"profile\",%' order by seq",
        )
        .fetch_all(&self.read)
        .await?;
        for seq in &earlier {
            let column: String = query_scalar("select excitation from runs where seq = ?")
                .bind(seq)
                .fetch_one(&self.read)
                .await?;
            let excitation: Excitation = serde_json::from_str(&column)
                .map_err(|e| StoreError::Corrupt(format!("excitation of run {seq}: {e}")))?;
            let Some(profile) = ProfileBlobs::of_excitation(&excitation) else {
                continue;
            };
            let mut tx = self.write.begin().await?;
            insert_profile(&mut tx, &profile).await?;
            query("update runs set excitation = ?, profile_digest = ? where seq = ?")
                .bind(profiles::column_of(&excitation)?)
                .bind(&profile.digest)
                .bind(seq)
                .execute(&mut *tx)
                .await?;
            tx.commit().await?;
        }
        Ok(earlier.len())
    }

    pub async fn delete_run(&self, id: &RunId) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let deleted: Option<Option<String>> =
            query_scalar("delete from runs where id = ? returning profile_digest")
                .bind(id)
                .fetch_optional(&mut *tx)
                .await?;
        let Some(profile) = deleted else {
            return Err(StoreError::NotFound);
        };
        if let Some(digest) = profile {
            delete_unused_profile(&mut tx, &digest).await?;
        }
        tx.commit().await?;
        Ok(())
    }
}
