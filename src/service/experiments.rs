//! Storing a Tracker upload as an experiment run, or previewing what would be stored.
//!
//! Parsing, hashing and analysis run on a blocking thread; the run, its channels, tags,
//! original bytes, metadata, diagnostics and analysis are stored in one transaction. The
//! same bytes uploaded again with the same reading options by the same owner answer the
//! existing run (a duplicate, see [`crate::analysis::experiment`]) unless a copy is asked
//! for; anything else is a run of its own. A position column that does not fit the bench in a unit nobody stated
//! (`ingest`'s `plausible` rule) is refused unless `force` is given; the preview only
//! warns of it.

use super::{Actor, Retry, Service, ServiceError, blocking};
use crate::analysis::analyse_run;
use crate::analysis::experiment::{ExperimentSpec, ReadingOptions, duplicate_key};
use crate::ingest::{ParsedTrack, parse_tracker};
use crate::store::{NewExperiment, Original, RunId, Stored, StoredRun};
use serde::Deserialize;
use serde_json::Value;
use sha2::{Digest, Sha256};

/// The route of uploads, part of an upload's fingerprint under its `Idempotency-Key`.
const UPLOAD_ROUTE: &str = "/api/v1/experiments";

/// An upload as received: the file, its name and media type as the client gave them, and
/// what the uploader said about it.
#[derive(Debug, Clone)]
pub struct Upload {
    pub bytes: Vec<u8>,
    pub filename: String,
    pub media_type: String,
    pub spec: ExperimentSpec,
}

/// An upload parsed, hashed and analysed.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Lower-case hex SHA-256 of the bytes.
    pub sha256: String,
    pub parsed: ParsedTrack,
    pub analysis: Value,
}

/// What an upload would store.
#[derive(Debug, Clone)]
pub struct Preview {
    pub upload: Upload,
    pub prepared: Prepared,
    /// The run this upload would duplicate (same bytes, reading options and owner).
    pub duplicate_of: Option<RunId>,
}

/// Mean frame rate of the stored times [Hz]: (n − 1) / (t_last − t_first), which is the
/// rate the parser rebuilt Tracker's 1 ms-rounded times at, or the given `fps`.
fn sample_rate_hz(t: &[f64]) -> Option<f64> {
    let span = t.last()? - t.first()?;
    Some((t.len() - 1) as f64 / span).filter(|f| f.is_finite() && *f > 0.0)
}

/// Lower-case hex SHA-256 of an upload's bytes.
fn hash(bytes: &[u8]) -> String {
    format!("{:x}", Sha256::digest(bytes))
}

fn document<T: serde::Serialize>(value: &T) -> Result<Value, ServiceError> {
    serde_json::to_value(value).map_err(|e| ServiceError::Internal(e.to_string()))
}

impl Service {
    /// Parses, hashes (unless `sha256` is its hash already) and analyses an upload off
    /// the async threads.
    async fn prepare(
        &self,
        upload: Upload,
        sha256: Option<String>,
    ) -> Result<(Upload, Prepared), ServiceError> {
        let options = upload.spec.parse_options(self.limits.upload);
        let ctx = upload.spec.analysis_context();
        blocking(move || {
            let parsed = parse_tracker(&upload.bytes, &options)?;
            let analysis = analyse_run(&parsed.t, &parsed.z_s, parsed.z_u.as_deref(), &ctx);
            let prepared = Prepared {
                sha256: sha256.unwrap_or_else(|| hash(&upload.bytes)),
                analysis: document(&analysis)?,
                parsed,
            };
            Ok((upload, prepared))
        })
        .await?
    }

    /// Stores an upload; returns the run and whether it is the earlier run of the same
    /// bytes. Under a `key` (the caller's `Idempotency-Key`) it is stored once: a
    /// repetition of the same upload is answered with the run the first one stored, even
    /// when it asked for a copy.
    ///
    /// # Errors
    /// The parser's refusal (with line and column); `idempotency_key_reused` when the key
    /// came with another upload; storage errors.
    pub async fn upload(
        &self,
        actor: &Actor,
        upload: Upload,
        key: Option<String>,
    ) -> Result<(StoredRun, bool), ServiceError> {
        let owner = actor.home().map_err(ServiceError::denied("course"))?;
        // A repetition is the same file, named and typed the same, said the same of: it
        // is answered with the run the first one stored before the file is read again.
        let (upload, sha256, retry) = match key {
            None => (upload, None, None),
            Some(key) => {
                let (upload, sha256) = blocking(move || {
                    let sha256 = hash(&upload.bytes);
                    (upload, sha256)
                })
                .await?;
                let request = (&sha256, &upload.filename, &upload.media_type, &upload.spec);
                let retry = Retry::of(key, UPLOAD_ROUTE, &request).map(|r| r.scoped(actor));
                if let Some(key) = &retry
                    && let Some(run_id) = self.store.experiment_by_key(key).await?
                {
                    return Ok((self.run(actor, &run_id).await?, false));
                }
                (upload, Some(sha256), retry)
            }
        };
        let (upload, prepared) = self.prepare(upload, sha256).await?;
        let Prepared {
            sha256,
            parsed,
            analysis,
        } = prepared;
        let spec = &upload.spec;
        let implausible = &parsed.diagnostics.implausible_units;
        if !implausible.is_empty() && !spec.force {
            return Err(ServiceError::ImplausibleUnits(implausible.clone()));
        }
        let duplicate_key = duplicate_key(&actor.owner_key(), &sha256, &spec.reading_options());
        let new = NewExperiment {
            name: spec.meta.name.clone(),
            tags: spec.meta.tags.clone(),
            notes: spec.meta.notes.clone(),
            params: spec.params.map(crate::model::params::ParamSet::from),
            metadata: document(&spec.stored_metadata())?,
            diagnostics: document(&parsed.diagnostics)?,
            analysis,
            sample_rate_hz: sample_rate_hz(&parsed.t),
            t: parsed.t,
            z_s: parsed.z_s,
            z_u: parsed.z_u,
            original: Original {
                filename: upload.filename,
                media_type: upload.media_type,
                sha256,
                bytes: upload.bytes,
            },
            duplicate_key,
            owner,
            key: retry,
        };
        let (run_id, duplicate) = match self.store.insert_experiment(&new, spec.copy).await? {
            Stored::Created { run_id } | Stored::Repeated { run_id } => (run_id, false),
            Stored::Duplicate { run_id } => (run_id, true),
        };
        Ok((self.run(actor, &run_id).await?, duplicate))
    }

    /// Parses and analyses an upload without storing anything.
    ///
    /// # Errors
    /// The parser's refusal; storage errors.
    pub async fn preview(&self, actor: &Actor, upload: Upload) -> Result<Preview, ServiceError> {
        actor.home().map_err(ServiceError::denied("course"))?;
        let (upload, prepared) = self.prepare(upload, None).await?;
        let key = duplicate_key(
            &actor.owner_key(),
            &prepared.sha256,
            &upload.spec.reading_options(),
        );
        let duplicate_of = self.store.find_duplicate(&key).await?;
        Ok(Preview {
            upload,
            prepared,
            duplicate_of,
        })
    }

    /// Gives every experiment stored before duplicate keys existed its key, as the local
    /// owner's (the only owner such a database had). Returns how many were keyed.
    ///
    /// # Errors
    /// Database errors; a stored metadata document that cannot be read.
    pub async fn key_earlier_uploads(&self) -> Result<usize, ServiceError> {
        let owner = Actor::LocalOwner;
        let unkeyed = self.store.unkeyed_experiments().await?;
        for e in &unkeyed {
            let options = ReadingOptions::deserialize(&e.metadata)
                .map(|read| ReadingOptions {
                    params: e.params,
                    ..read
                })
                .map_err(|err| ServiceError::Internal(format!("run {}: {err}", e.run_seq)))?;
            let key = duplicate_key(&owner.owner_key(), &e.sha256, &options);
            self.store.set_duplicate_key(e.run_seq, &key).await?;
        }
        Ok(unkeyed.len())
    }
}
