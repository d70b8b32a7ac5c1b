//! What the API returns for runs and jobs: stored rows turned into JSON documents.

use crate::model::channels::Channel;
use crate::model::series::MeasuredSeries;
use crate::store::StoreError;
use crate::store::jobs::JobRow;
use crate::store::runs::RunRow;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// One channel of a run.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ChannelView {
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// Add to the values for absolute heights (e.g. the rest height of a release) [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset_m: Option<f64>,
}

/// The original file of an experiment.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct OriginalView {
    pub filename: String,
    pub media_type: String,
    pub size_bytes: i64,
    /// Lower-case hex SHA-256 of the bytes.
    pub sha256: String,
}

/// What an experiment's uploader said, and the file they sent.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ExperimentView {
    /// `test`, `rpm`, `lobes`, `load_kg`, `units`, `fps`, `tracks` as validated.
    #[schema(value_type = Object)]
    pub metadata: Value,
    pub original: OriginalView,
}

/// The job that computes a run.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobRef {
    pub id: String,
    pub status: String,
    pub progress: f64,
}

/// A run as returned by `GET /api/v1/runs/{id}`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RunView {
    /// Opaque identifier.
    pub id: String,
    /// `simulation` or `experiment`.
    pub kind: String,
    pub name: String,
    /// `queued`, `running`, `succeeded`, `failed` or `cancelled`.
    pub status: String,
    pub error: Option<String>,
    /// RFC 3339 UTC.
    pub created_at: String,
    pub finished_at: Option<String>,
    #[schema(value_type = Option<Object>)]
    pub params: Option<Value>,
    #[schema(value_type = Option<Object>)]
    pub excitation: Option<Value>,
    #[schema(value_type = Option<Object>)]
    pub initial: Option<Value>,
    pub duration_s: Option<f64>,
    pub sample_rate_hz: Option<f64>,
    pub n_samples: Option<i64>,
    pub channels: Vec<ChannelView>,
    pub tags: BTreeMap<String, String>,
    pub notes: Option<String>,
    /// Computed results: `z_s` and `z_u` (displacement analyses, or `{"error": …}`), and
    /// `modal` for a simulation.
    #[schema(value_type = Option<Object>)]
    pub analysis: Option<Value>,
    /// Experiments only: the upload's metadata and its original file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub experiment: Option<ExperimentView>,
    /// Experiments only: how the Tracker file was read.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>)]
    pub diagnostics: Option<Value>,
    pub job: Option<JobRef>,
    /// Related resources.
    pub links: BTreeMap<&'static str, String>,
}

fn parse_doc(text: Option<&str>, what: &str) -> Result<Option<Value>, StoreError> {
    text.map(|t| serde_json::from_str(t).map_err(|e| StoreError::Corrupt(format!("{what}: {e}"))))
        .transpose()
}

/// The channels a run offers: every channel of a simulation; what an experiment stored.
#[must_use]
pub fn run_channels(run: &RunRow) -> Vec<Channel> {
    if run.kind == "simulation" {
        // `contact` too when the run models lift-off.
        return super::samples::stored_params(run).map_or(Channel::ALL.to_vec(), |p| {
            Channel::of_run(&p.terms()).to_vec()
        });
    }
    let stored: Vec<&str> = run
        .stored_channels
        .as_deref()
        .unwrap_or("")
        .split(',')
        .collect();
    MeasuredSeries::STORED
        .into_iter()
        .filter(|c| stored.contains(&c.name()))
        .collect()
}

fn channels_of(run: &RunRow) -> Vec<ChannelView> {
    run_channels(run)
        .iter()
        .map(|c| ChannelView {
            name: c.name().to_string(),
            unit: c.unit(),
            offset_m: if run.kind == "simulation" && matches!(c, Channel::ZS | Channel::ZU) {
                run.offset_m
            } else {
                None
            },
        })
        .collect()
}

impl RunView {
    /// Builds the view of a stored run.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when a stored document is not JSON.
    pub fn from_row(run: RunRow) -> Result<Self, StoreError> {
        let base = format!("/api/v1/runs/{}", run.id);
        let mut links = BTreeMap::from([("self", base.clone())]);
        links.insert("samples", format!("{base}/samples"));
        links.insert("spectrum", format!("{base}/spectrum"));
        let experiment = match (
            parse_doc(run.experiment.as_deref(), "experiment")?,
            run.original_filename.clone(),
        ) {
            (Some(metadata), Some(filename)) => {
                links.insert("original", format!("{base}/original"));
                Some(ExperimentView {
                    metadata,
                    original: OriginalView {
                        filename,
                        media_type: run.original_media_type.clone().unwrap_or_default(),
                        size_bytes: run.original_size_bytes.unwrap_or(0),
                        sha256: run.original_sha256.clone().unwrap_or_default(),
                    },
                })
            }
            _ => None,
        };
        let job = run.job_id.clone().map(|id| {
            links.insert("job", format!("/api/v1/jobs/{id}"));
            JobRef {
                id,
                status: run.job_status.clone().unwrap_or_default(),
                progress: run.job_progress.unwrap_or(0.0),
            }
        });
        Ok(Self {
            channels: channels_of(&run),
            params: parse_doc(run.params.as_deref(), "params")?,
            excitation: parse_doc(run.excitation.as_deref(), "excitation")?,
            initial: parse_doc(run.initial.as_deref(), "initial")?,
            analysis: parse_doc(run.analysis.as_deref(), "analysis")?,
            diagnostics: parse_doc(run.diagnostics.as_deref(), "diagnostics")?,
            experiment,
            id: run.id,
            kind: run.kind,
            name: run.name,
            status: run.status,
            error: run.error,
            created_at: run.created_at,
            finished_at: run.finished_at,
            duration_s: run.duration_s,
            sample_rate_hz: run.sample_rate_hz,
            n_samples: run.n_samples,
            tags: run.tags,
            notes: run.notes,
            job,
            links,
        })
    }
}

/// A job as returned by `GET /api/v1/jobs/{id}`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobView {
    pub id: String,
    /// `simulation`, `fit` or `sweep`.
    pub kind: String,
    /// The run a simulation job computes (absent for fits and sweeps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_id: Option<String>,
    pub status: String,
    /// Fraction done, 0–1.
    pub progress: f64,
    pub attempts: i64,
    pub cancel_requested: bool,
    pub error: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    pub links: BTreeMap<&'static str, String>,
}

impl From<JobRow> for JobView {
    fn from(j: JobRow) -> Self {
        let mut links = BTreeMap::from([("self", format!("/api/v1/jobs/{}", j.id))]);
        match (&j.run_id, j.kind.as_str()) {
            (Some(run), _) => {
                links.insert("run", format!("/api/v1/runs/{run}"));
            }
            (None, "fit") => {
                links.insert("fit", format!("/api/v1/fits/{}", j.id));
            }
            (None, _) => {
                links.insert("sweep", format!("/api/v1/sweeps/{}", j.id));
            }
        }
        Self {
            id: j.id,
            kind: j.kind,
            run_id: j.run_id,
            status: j.status,
            progress: j.progress,
            attempts: j.attempts,
            cancel_requested: j.cancel_requested,
            error: j.error,
            created_at: j.created_at,
            started_at: j.started_at,
            finished_at: j.finished_at,
            links,
        }
    }
}
