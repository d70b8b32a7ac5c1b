//! The closed vocabularies of stored rows: what a run is, what a job computes, and where
//! either stands. Each is stored as its lower-case name (the `check` constraints of the
//! migrations list the same names) and served under that name.

use super::column::name_column;
use serde::{Deserialize, Serialize};

/// What a run holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// Computed by the engine from a parameter set and an excitation.
    Simulation,
    /// Measured: a Tracker upload.
    Experiment,
}

impl RunKind {
    /// The stored and served name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Simulation => "simulation",
            Self::Experiment => "experiment",
        }
    }

    /// The kind of that name.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        [Self::Simulation, Self::Experiment]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

name_column!(RunKind);

/// What a job computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// The samples of one simulation run.
    Simulation,
    /// A parameter identification against an experiment.
    Fit,
    /// A parameter sweep.
    Sweep,
}

impl JobKind {
    /// The stored and served name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Simulation => "simulation",
            Self::Fit => "fit",
            Self::Sweep => "sweep",
        }
    }

    /// The collection of `/api/v1` a study of this kind lives in; `None` for simulations,
    /// which live in their run.
    #[must_use]
    pub fn collection(self) -> Option<&'static str> {
        match self {
            Self::Simulation => None,
            Self::Fit => Some("fits"),
            Self::Sweep => Some("sweeps"),
        }
    }

    /// The kind of that name.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        [Self::Simulation, Self::Fit, Self::Sweep]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

name_column!(JobKind);

/// Where a job stands. A simulation run's status is its job's; an experiment is
/// `succeeded` from the moment it is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

/// A run's status: the status of the job that computes it.
pub type RunStatus = JobStatus;

impl JobStatus {
    /// The stored and served name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Queued => "queued",
            Self::Running => "running",
            Self::Succeeded => "succeeded",
            Self::Failed => "failed",
            Self::Cancelled => "cancelled",
        }
    }

    /// Every status, in the order a job goes through them.
    pub const ALL: [Self; 5] = [
        Self::Queued,
        Self::Running,
        Self::Succeeded,
        Self::Failed,
        Self::Cancelled,
    ];

    /// The status of that name.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the job will not change any more.
    #[must_use]
    pub fn is_final(self) -> bool {
        matches!(self, Self::Succeeded | Self::Failed | Self::Cancelled)
    }
}

name_column!(JobStatus);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_serde() {
        for status in [
            JobStatus::Queued,
            JobStatus::Running,
            JobStatus::Succeeded,
            JobStatus::Failed,
            JobStatus::Cancelled,
        ] {
            let json = serde_json::to_string(&status).unwrap();
            assert_eq!(json, format!("\"{}\"", status.name()));
        }
        assert_eq!(RunKind::parse("experiment"), Some(RunKind::Experiment));
        assert_eq!(JobStatus::parse("cancelled"), Some(JobStatus::Cancelled));
        assert_eq!(JobStatus::parse("done"), None);
        assert_eq!(RunKind::parse("fit"), None);
        assert_eq!(JobKind::parse("sweep"), Some(JobKind::Sweep));
        assert_eq!(JobKind::parse("experiment"), None);
    }
}
