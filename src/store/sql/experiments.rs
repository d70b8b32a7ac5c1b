//! The queries of [`crate::store::experiments`]'s rows, compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use super::owner::{OWNER_COLUMNS, OWNER_VALUES};
use super::jobs::key_taken;
use super::runs::{encode_channels, insert_channels, insert_tags};
use crate::store::StoreError;
use crate::store::experiments::*;
use crate::store::ids::RunId;
use crate::store::jobs::SubmissionKey;
use crate::store::kinds::{RunKind, RunStatus};
use serde_json::Value;

/// The newest experiment run with a given duplicate key.
const BY_KEY: &str = "select r.id from experiments e join runs r on r.seq = e.run_seq \
    where e.duplicate_key = ? order by r.seq desc limit 1";

/// What an upload's key stored before: the run, when the request is the same; `None`
/// when the key stored nothing (or the upload has none).
///
/// # Errors
/// [`StoreError::KeyReused`] when the key came with another request.
async fn stored_under(
    conn: &mut DbConnection,
    key: Option<&SubmissionKey>,
) -> Result<Option<Stored>, StoreError> {
    let Some(key) = key else {
        return Ok(None);
    };
    let found: Option<(RunId, Option<String>)> = query_as(
        "select r.id, e.request_digest from experiments e join runs r on r.seq = e.run_seq \
         where e.idempotency_key = ?",
    )
    .bind(&key.key)
    .fetch_optional(&mut *conn)
    .await?;
    match found {
        None => Ok(None),
        Some((run_id, request)) if request.as_deref() == Some(key.request.as_str()) => {
            Ok(Some(Stored::Repeated { run_id }))
        }
        Some(_) => Err(StoreError::KeyReused),
    }
}

impl Backend {
    pub async fn experiment_by_key(&self, key: &SubmissionKey) -> Result<Option<RunId>, StoreError> {
        let mut conn = self.read.acquire().await?;
        Ok(match stored_under(&mut conn, Some(key)).await? {
            Some(Stored::Repeated { run_id }) => Some(run_id),
            _ => None,
        })
    }

    pub async fn find_duplicate(&self, duplicate_key: &str) -> Result<Option<RunId>, StoreError> {
        Ok(query_scalar(BY_KEY)
            .bind(duplicate_key)
            .fetch_optional(&self.read)
            .await?)
    }

    pub async fn unkeyed_experiments(&self) -> Result<Vec<UnkeyedExperiment>, StoreError> {
        let rows: Vec<(i64, String, String, Option<String>)> = query_as(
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

    pub async fn set_duplicate_key(&self, run_seq: i64, key: &str) -> Result<(), StoreError> {
        query(
            "update experiments set duplicate_key = ? where run_seq = ? and duplicate_key is null",
        )
        .bind(key)
        .bind(run_seq)
        .execute(&mut *self.write.acquire().await?)
        .await?;
        Ok(())
    }

    pub async fn insert_experiment(
        &self,
        new: &NewExperiment,
        allow_duplicate: bool,
    ) -> Result<Stored, StoreError> {
        match self.insert_experiment_once(new, allow_duplicate).await {
            // Two repetitions raced past the look-up: the second is the first's.
            Err(StoreError::Conflict(_)) if new.key.is_some() => {
                let mut conn = self.write.acquire().await?;
                match stored_under(&mut conn, new.key.as_ref()).await? {
                    Some(stored) => Ok(stored),
                    None => Err(StoreError::Conflict("the upload's key".into())),
                }
            }
            other => other,
        }
    }

    async fn insert_experiment_once(
        &self,
        new: &NewExperiment,
        allow_duplicate: bool,
    ) -> Result<Stored, StoreError> {
        let mut channels: Vec<(&str, &[f64])> = vec![("t", &new.t), ("z_s", &new.z_s)];
        if let Some(z_u) = &new.z_u {
            channels.push(("z_u", z_u));
        }
        let channels = encode_channels(&channels);
        let mut tx = self.write.begin().await?;
        if let Some(stored) = stored_under(&mut tx, new.key.as_ref()).await? {
            return Ok(stored);
        }
        if !allow_duplicate {
            let existing: Option<RunId> = query_scalar(BY_KEY)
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
        let run_seq: i64 = query_scalar(&format!(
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
        insert_channels(&mut tx, run_seq, &channels).await?;
        let original = &new.original;
        query(
            "insert into experiments (run_seq, sha256, filename, media_type, size_bytes, \
             original, metadata, diagnostics, duplicate_key, idempotency_key, request_digest) \
             values (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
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
        .bind(new.key.as_ref().map(|k| k.key.as_str()))
        .bind(new.key.as_ref().map(|k| k.request.as_str()))
        .execute(&mut *tx)
        .await
        .map_err(key_taken)?;
        tx.commit().await.map_err(crate::store::unconfirmed)?;
        Ok(Stored::Created { run_id })
    }

    pub async fn get_original(&self, run_id: &RunId) -> Result<Original, StoreError> {
        let (filename, media_type, sha256, bytes): (String, String, String, Vec<u8>) = query_as(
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
