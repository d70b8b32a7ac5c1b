//! What a job computes: a [`Submission`] as the use cases hand it over, and the
//! [`JobSpec`] its queue row keeps (JSON, tagged by `kind`).
//!
//! A simulation's spec is only its kind: the run row holds the whole simulation
//! (parameters, excitation, grid, initial state), so the fact is stored once. A fit keeps
//! its request (which names the experiment run) and a sweep its request; both are turned
//! into domain values by the same conversion the API uses when the job runs.

use crate::model::spec::Simulation;
use crate::store::{JobKind, StoreError};
use crate::wire::fit::FitRequest;
use crate::wire::sweep::SweepRequest;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A job to queue.
#[derive(Debug, Clone)]
pub enum Submission {
    /// A validated simulation; its run is created with the job.
    Simulation(Box<Simulation>),
    Fit(Box<FitJob>),
    Sweep(Box<SweepRequest>),
}

/// A fit: the request as validated against its experiment, and that run's name and tags
/// (which the fitted run takes over).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FitJob {
    pub request: FitRequest,
    pub experiment_name: String,
    #[serde(default)]
    pub experiment_tags: BTreeMap<String, String>,
}

/// The stored form of a job's spec.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum JobSpec {
    /// Computes the run the job belongs to.
    Simulation,
    Fit(Box<FitJob>),
    Sweep(Box<SweepRequest>),
    /// The grid points `from..to` of the chunked sweep the job is part of (whose spec is
    /// the sweep's request).
    SweepChunk {
        from: usize,
        to: usize,
    },
    /// Joins the parts of the chunked sweep the job is part of, computes its traces and
    /// stores its result.
    SweepAssembly,
}

impl JobSpec {
    /// The stored spec of a submission.
    #[must_use]
    pub fn of(submission: &Submission) -> Self {
        match submission {
            Submission::Simulation(_) => Self::Simulation,
            Submission::Fit(f) => Self::Fit(f.clone()),
            Submission::Sweep(s) => Self::Sweep(s.clone()),
        }
    }

    #[must_use]
    pub fn kind(&self) -> JobKind {
        match self {
            Self::Simulation => JobKind::Simulation,
            Self::Fit(_) => JobKind::Fit,
            Self::Sweep(_) | Self::SweepChunk { .. } | Self::SweepAssembly => JobKind::Sweep,
        }
    }

    /// The JSON the queue row keeps.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] if it cannot be written (never for valid requests).
    pub fn encode(&self) -> Result<String, StoreError> {
        serde_json::to_string(self).map_err(|e| StoreError::Corrupt(e.to_string()))
    }

    /// Reads a queue row's spec back.
    ///
    /// # Errors
    /// A message when the text is not a spec of this version.
    pub fn decode(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("stored job spec unreadable: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_simulation_spec_is_only_its_kind() {
        assert_eq!(
            JobSpec::Simulation.encode().unwrap(),
            r#"{"kind":"simulation"}"#
        );
        assert!(matches!(
            JobSpec::decode(r#"{"kind":"simulation"}"#),
            Ok(JobSpec::Simulation)
        ));
        assert!(JobSpec::decode(r#"{"kind":"dance"}"#).is_err());
    }

    #[test]
    fn a_chunk_spec_is_its_range_of_points_and_an_assembly_only_its_kind() {
        let chunk = JobSpec::SweepChunk { from: 5, to: 10 };
        assert_eq!(
            chunk.encode().unwrap(),
            r#"{"kind":"sweep_chunk","from":5,"to":10}"#
        );
        assert_eq!(
            JobSpec::SweepAssembly.encode().unwrap(),
            r#"{"kind":"sweep_assembly"}"#
        );
        assert!(matches!(
            JobSpec::decode(r#"{"kind":"sweep_chunk","from":5,"to":10}"#),
            Ok(JobSpec::SweepChunk { from: 5, to: 10 })
        ));
    }
}
