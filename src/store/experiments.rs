//! Queries on experiments: storing an upload whole (run, channels, tags, original bytes,
//! metadata, diagnostics, analysis) in one transaction, once per `Idempotency-Key`, finding a previous upload by its
//! duplicate key (the same bytes read the same way by the same owner), giving the rows
//! stored before there were such keys theirs, and reading the original back.

use super::ids::RunId;
use super::jobs::SubmissionKey;
use super::owner::Owner;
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
    /// The caller's scoped `Idempotency-Key` and the upload's fingerprint, when sent.
    pub key: Option<SubmissionKey>,
}

/// What storing an upload did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Stored {
    /// A new run.
    Created { run_id: RunId },
    /// A run with the same duplicate key exists and no copy was asked for: nothing was
    /// written.
    Duplicate { run_id: RunId },
    /// The upload's `Idempotency-Key` stored this run before, for the same request:
    /// nothing was written.
    Repeated { run_id: RunId },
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
