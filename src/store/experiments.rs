//! Queries on experiments: storing an upload whole (run, channels, tags, original bytes,
//! metadata, diagnostics, analysis) in one transaction, finding a previous upload by its
//! duplicate key (the same bytes read the same way by the same owner), giving the rows
//! stored before there were such keys theirs, and reading the original back.

use super::ids::RunId;
use super::kinds::{RunKind, RunStatus};
use super::owner::{OWNER_COLUMNS, OWNER_VALUES, Owner};
use super::runs::{insert_channels, insert_tags};
use super::{NOW, Store, StoreError};
use crate::model::params::ParamSet;
use serde_json::Value;
use std::collections::BTreeMap;

/// The bytes a client uploaded, as it named and typed them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Original {
    pub filename: String,
    pub media_type: String,
    /// Lower-case hex SHA-256 of `bytes`.
    pub sha256: String,
    pub bytes: Vec<u8>,
}

/// An experiment to store: everything its run needs, already parsed and analysed.
#[derive(Debug, Clone)]
pub struct NewExperiment {
    pub name: String,
    pub tags: BTreeMap<String, String>,
    pub notes: Option<String>,
    /// The bench parameters the students measured, when given (JSON).
    /// The bench's parameters as the uploader gave them.
    pub params: Option<ParamSet>,
    /// The upload's metadata as validated.
    pub metadata: Value,
    /// How the parser read the file.
    pub diagnostics: Value,
    /// The analysis of the track.
    pub analysis: Value,
    /// Times [s], strictly increasing.
    pub t: Vec<f64>,
    /// Sprung-mass heights [m].
    pub z_s: Vec<f64>,
    /// Unsprung-mass heights [m], when the file has that track.
    pub z_u: Option<Vec<f64>>,
    /// Frame rate of the time base [Hz], when the times give one.
    pub sample_rate_hz: Option<f64>,
    pub original: Original,
    /// Hex SHA-256 of the bytes, reading options and owner: equal keys are duplicates.
    pub duplicate_key: String,
    /// The course, team and author the run belongs to.
    pub owner: Owner,
}

/// What storing an upload did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Stored {
    /// A new run.
    Created { run_id: RunId },
    /// A run with the same duplicate key exists and no copy was asked for: nothing was
    /// written.
    Duplicate { run_id: RunId },
}

/// An experiment stored before duplicate keys existed, with what its key is made of.
#[derive(Debug, Clone)]
pub struct UnkeyedExperiment {
    pub run_seq: i64,
    pub sha256: String,
    /// The metadata document as stored.
    pub metadata: Value,
    /// The run's parameters, when the uploader gave them.
    pub params: Option<ParamSet>,
}

/// The newest experiment run with a given duplicate key.
const BY_KEY: &str = "select r.id from experiments e join runs r on r.seq = e.run_seq \
    where e.duplicate_key = ? order by r.seq desc limit 1";

impl Store {
    /// The newest experiment with this duplicate key.
    ///
    /// # Errors
    /// Database errors.
    pub async fn find_duplicate(&self, duplicate_key: &str) -> Result<Option<RunId>, StoreError> {
        Ok(sqlx::query_scalar(BY_KEY)
            .bind(duplicate_key)
            .fetch_optional(&self.read)
            .await?)
    }

    /// The experiments that have no duplicate key yet (stored before keys existed).
    ///
    /// # Errors
    /// Database errors; [`StoreError::Corrupt`] for a stored document that is not JSON.
    pub async fn unkeyed_experiments(&self) -> Result<Vec<UnkeyedExperiment>, StoreError> {
        let rows: Vec<(i64, String, String, Option<String>)> = sqlx::query_as(
            "select e.run_seq, e.sha256, e.metadata, r.params from experiments e \
             join runs r on r.seq = e.run_seq where e.duplicate_key is null order by e.run_seq",
        )
        .fetch_all(&self.read)
        .await?;
        let corrupt = |seq: i64, e: serde_json::Error| {
            StoreError::Corrupt(format!("experiment of run {seq}: {e}"))
        };
        rows.into_iter()
            .map(|(run_seq, sha256, metadata, params)| {
                Ok(UnkeyedExperiment {
                    run_seq,
                    sha256,
                    metadata: serde_json::from_str(&metadata).map_err(|e| corrupt(run_seq, e))?,
                    params: params
                        .map(|p| serde_json::from_str(&p))
                        .transpose()
                        .map_err(|e| corrupt(run_seq, e))?,
                })
            })
            .collect()
    }

    /// Gives the experiment of run `run_seq` its duplicate key, if it has none yet.
    ///
    /// # Errors
    /// Database errors.
    pub async fn set_duplicate_key(&self, run_seq: i64, key: &str) -> Result<(), StoreError> {
        sqlx::query(
            "update experiments set duplicate_key = ? where run_seq = ? and duplicate_key is null",
        )
        .bind(key)
        .bind(run_seq)
        .execute(&self.write)
        .await?;
        Ok(())
    }

    /// Stores an experiment in one transaction, unless `allow_duplicate` is false and an
    /// experiment with the same duplicate key is already stored (checked inside the
    /// transaction, so two identical uploads at once still give one run).
    ///
    /// # Errors
    /// Database errors; nothing is stored then.
    pub async fn insert_experiment(
        &self,
        new: &NewExperiment,
        allow_duplicate: bool,
    ) -> Result<Stored, StoreError> {
        let mut tx = self.write.begin().await?;
        if !allow_duplicate {
            let existing: Option<RunId> = sqlx::query_scalar(BY_KEY)
                .bind(&new.duplicate_key)
                .fetch_optional(&mut *tx)
                .await?;
            if let Some(run_id) = existing {
                return Ok(Stored::Duplicate { run_id });
            }
        }
        let run_id = RunId::new();
        let json = |v: &Value| v.to_string();
        let duration_s = match (new.t.first(), new.t.last()) {
            (Some(first), Some(last)) => last - first,
            _ => 0.0,
        };
        let run_seq: i64 = sqlx::query_scalar(&format!(
            "insert into runs (id, kind, name, status, created_at, finished_at, params, \
             duration_s, sample_rate_hz, n_samples, notes, analysis, {OWNER_COLUMNS}) \
             values (?, ?, ?, ?, {NOW}, {NOW}, ?, ?, ?, ?, ?, ?, {OWNER_VALUES}) returning seq"
        ))
        .bind(&run_id)
        .bind(RunKind::Experiment)
        .bind(&new.name)
        .bind(RunStatus::Succeeded)
        .bind(
            new.params
                .as_ref()
                .map(serde_json::to_string)
                .transpose()
                .map_err(|e| StoreError::Corrupt(e.to_string()))?,
        )
        .bind(duration_s)
        .bind(new.sample_rate_hz)
        .bind(new.t.len() as i64)
        .bind(&new.notes)
        .bind(json(&new.analysis))
        .bind(new.owner.course.as_ref())
        .bind(new.owner.team.as_ref())
        .bind(new.owner.author.as_ref())
        .fetch_one(&mut *tx)
        .await?;
        insert_tags(&mut tx, run_seq, &new.tags).await?;
        let mut channels: Vec<(&str, &[f64])> = vec![("t", &new.t), ("z_s", &new.z_s)];
        if let Some(z_u) = &new.z_u {
            channels.push(("z_u", z_u));
        }
        insert_channels(&mut tx, run_seq, &channels).await?;
        let original = &new.original;
        sqlx::query(
            "insert into experiments (run_seq, sha256, filename, media_type, size_bytes, \
             original, metadata, diagnostics, duplicate_key) values (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(run_seq)
        .bind(&original.sha256)
        .bind(&original.filename)
        .bind(&original.media_type)
        .bind(original.bytes.len() as i64)
        .bind(&original.bytes)
        .bind(json(&new.metadata))
        .bind(json(&new.diagnostics))
        .bind(&new.duplicate_key)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Stored::Created { run_id })
    }

    /// The original upload of an experiment.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the run does not exist or is not an experiment.
    pub async fn get_original(&self, run_id: &RunId) -> Result<Original, StoreError> {
        let (filename, media_type, sha256, bytes): (String, String, String, Vec<u8>) =
            sqlx::query_as(
                "select e.filename, e.media_type, e.sha256, e.original from experiments e \
                 join runs r on r.seq = e.run_seq where r.id = ?",
            )
            .bind(run_id)
            .fetch_one(&self.read)
            .await?;
        Ok(Original {
            filename,
            media_type,
            sha256,
            bytes,
        })
    }
}
