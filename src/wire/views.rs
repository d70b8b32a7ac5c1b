//! What the API returns for stored runs and jobs: decoded rows turned into the documents
//! clients read, with links to related resources.

use super::excitation::excitation_summary;
use super::job_problem::JobProblem;
use crate::export::{Cell, CsvFormat, records_csv};
use crate::i18n::Language;
use crate::model::channels::Channel;
use crate::model::params::ParamSet;
use crate::store::{
    CourseId, JobKind, JobStatus, PersonId, RunId, RunKind, RunSource, RunStatus, StoredJob,
    StoredRun, TeamId,
};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// One channel of a run.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ChannelView {
    pub name: &'static str,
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
pub struct JobRefView {
    pub id: String,
    pub status: JobStatus,
    pub progress: f64,
}

/// A run as returned by `GET /api/v1/runs/{id}`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RunView {
    /// Opaque identifier.
    pub id: RunId,
    pub kind: RunKind,
    pub name: String,
    pub status: RunStatus,
    /// Why the run did not succeed, in words.
    pub error: Option<String>,
    /// The same as a problem document (`budget_exceeded`, `job_failed`, `job_cancelled`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<JobProblem>,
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
    pub n_samples: Option<usize>,
    pub channels: Vec<ChannelView>,
    pub tags: BTreeMap<String, String>,
    pub notes: Option<String>,
    /// Computed results: `z_s` and `z_u` (displacement analyses, or `{"error": …}`), and
    /// `modal` for a simulation.
    #[schema(value_type = Option<Object>)]
    pub analysis: Option<Box<serde_json::value::RawValue>>,
    /// Experiments only: the upload's metadata and its original file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub experiment: Option<ExperimentView>,
    /// Experiments only: how the Tracker file was read.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>)]
    pub diagnostics: Option<Box<serde_json::value::RawValue>>,
    pub job: Option<JobRefView>,
    /// In a class: the course, team and author the run belongs to (absent in a personal
    /// database, and team and author absent for another team's run in a course that hides
    /// team names).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub owner: Option<OwnerView>,
    /// Related resources.
    pub links: BTreeMap<&'static str, String>,
}

/// The course, team and author of a run.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct OwnerView {
    pub course_id: CourseId,
    /// The course's code.
    pub course: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub team_id: Option<TeamId>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub team: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub author_id: Option<PersonId>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
}

impl OwnerView {
    fn of(run: &StoredRun) -> Option<Self> {
        let (owner, names) = (&run.owner, &run.owner_names);
        Some(Self {
            course_id: owner.course.clone()?,
            course: names.course.clone(),
            team_id: owner.team.clone(),
            team: names.team.clone(),
            author_id: owner.author.clone(),
            author: names.author.clone(),
        })
    }
}

fn json<T: Serialize>(value: &T) -> Option<Value> {
    serde_json::to_value(value).ok()
}

impl RunView {
    /// A run as its resource shows it, its error in `language` where the catalogue has it.
    #[must_use]
    pub fn of(run: &StoredRun, language: Language) -> Self {
        Self::build(run, false, language)
    }

    /// A run as a list shows it: its excitation summarised ([`excitation_summary`]), so
    /// a run with a long road profile costs the list a few bytes; the run resource has it
    /// whole.
    #[must_use]
    pub fn listed(run: &StoredRun, language: Language) -> Self {
        Self::build(run, true, language)
    }

    fn build(run: &StoredRun, summary: bool, language: Language) -> Self {
        let base = format!("/api/v1/runs/{}", run.id);
        let mut links = BTreeMap::from([("self", base.clone())]);
        links.insert("samples", format!("{base}/samples"));
        links.insert("spectrum", format!("{base}/spectrum"));
        let offset_m = run.offset_m();
        let channels = run
            .channels()
            .into_iter()
            .map(|c| ChannelView {
                name: c.name(),
                unit: c.unit(),
                offset_m: offset_m.filter(|_| matches!(c, Channel::ZS | Channel::ZU)),
            })
            .collect();
        let (mut excitation, mut initial, mut experiment, mut diagnostics) =
            (None, None, None, None);
        let (duration_s, sample_rate_hz) = match &run.source {
            RunSource::Simulation(s) => {
                excitation = match s.spec.excitation.whole() {
                    Some(whole) if !summary => json(whole),
                    _ => Some(excitation_summary(&s.spec.excitation)),
                };
                initial = s.initial_input.as_ref().and_then(json);
                (Some(s.spec.duration_s), Some(s.spec.sample_rate_hz))
            }
            RunSource::Experiment(e) => {
                links.insert("original", format!("{base}/original"));
                experiment = Some(ExperimentView {
                    metadata: e.metadata.clone(),
                    original: OriginalView {
                        filename: e.original.filename.clone(),
                        media_type: e.original.media_type.clone(),
                        size_bytes: e.original.size_bytes,
                        sha256: e.original.sha256.clone(),
                    },
                });
                diagnostics = e.diagnostics.to_raw();
                (Some(e.duration_s), e.sample_rate_hz)
            }
        };
        let problem = problem_of(run.error.as_deref(), run.status, language);
        let job = run.job.as_ref().map(|j| {
            links.insert("job", format!("/api/v1/jobs/{}", j.id));
            JobRefView {
                id: j.id.to_string(),
                status: j.status,
                progress: j.progress,
            }
        });
        Self {
            id: run.id.clone(),
            kind: run.kind(),
            name: run.meta.name.clone(),
            status: run.status,
            error: detail(problem.as_ref(), run.error.as_deref()),
            problem,
            created_at: run.created_at.clone(),
            finished_at: run.finished_at.clone(),
            params: run.params().as_ref().and_then(json),
            excitation,
            initial,
            duration_s,
            sample_rate_hz,
            n_samples: Some(run.n_samples()),
            channels,
            tags: run.meta.tags.clone(),
            notes: run.meta.notes.clone(),
            analysis: run
                .analysis
                .as_ref()
                .and_then(crate::store::StoredAnalysis::document),
            experiment,
            diagnostics,
            job,
            owner: OwnerView::of(run),
            links,
        }
    }
}

/// One page of runs, newest first. Each run's `excitation` is a summary: a `profile`'s
/// samples are left out (`{"kind": "profile", "summary": true, "points": N,
/// "duration_s": …}`), every other kind is whole; `GET /api/v1/runs/{id}` has it all.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RunPage {
    pub runs: Vec<RunView>,
    /// Pass as `cursor` for the next page; absent on the last page.
    pub next_cursor: Option<String>,
}

/// The columns of the runs list as CSV: what the list page shows, with the six
/// parameters, the tags as `key=value;…`, and the analysed frequency [Hz] and damping
/// ratio of `z_s`.
pub const RUNS_CSV_COLUMNS: [&str; 14] = [
    "id",
    "name",
    "kind",
    "status",
    "created_at",
    "m_s",
    "m_u",
    "k_s",
    "c_s",
    "k_t",
    "c_t",
    "tags",
    "f_hz",
    "zeta",
];

/// The runs as CSV, one row per run in the given order, every text cell defused for
/// spreadsheets.
#[must_use]
pub fn runs_csv(runs: &[StoredRun], format: CsvFormat) -> String {
    let rows = runs.iter().map(|run| {
        let params = run.params();
        let param = |f: fn(&ParamSet) -> f64| Cell::Number(params.as_ref().map(f));
        let z_s = run.analysis.as_ref().and_then(|a| a.channel(Channel::ZS));
        let tags: Vec<String> = run
            .meta
            .tags
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        vec![
            Cell::Text(run.id.as_str().into()),
            Cell::Text(run.meta.name.as_str().into()),
            Cell::Text(run.kind().name().into()),
            Cell::Text(run.status.name().into()),
            Cell::Text(run.created_at.as_str().into()),
            param(|p| p.m_s),
            param(|p| p.m_u),
            param(|p| p.k_s),
            param(|p| p.c_s),
            param(|p| p.k_t),
            param(|p| p.c_t),
            Cell::Text(tags.join(";").into()),
            Cell::Number(z_s.and_then(|f| f.frequency_hz)),
            Cell::Number(z_s.and_then(|f| f.damping_ratio)),
        ]
    });
    records_csv(&RUNS_CSV_COLUMNS, rows, format)
}

/// The problem document of a stored error, its detail in `language` where the catalogue
/// has it.
fn problem_of(error: Option<&str>, status: JobStatus, language: Language) -> Option<JobProblem> {
    error.map(|e| JobProblem::decode(e, status == JobStatus::Cancelled).in_language(language))
}

/// The human detail of a stored error: the problem's detail when it was stored as one.
fn detail(problem: Option<&JobProblem>, error: Option<&str>) -> Option<String> {
    problem
        .map(|p| p.detail.clone())
        .or(error.map(str::to_string))
}

/// A job as returned by `GET /api/v1/jobs/{id}`.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobView {
    pub id: String,
    pub kind: JobKind,
    /// The run a simulation job computes (absent for fits and sweeps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_id: Option<RunId>,
    pub status: JobStatus,
    /// Fraction done, 0–1.
    pub progress: f64,
    pub attempts: i64,
    pub cancel_requested: bool,
    /// Why the job did not succeed, in words.
    pub error: Option<String>,
    /// The same as a problem document (`budget_exceeded`, `job_failed`, `job_cancelled`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<JobProblem>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    pub links: BTreeMap<&'static str, String>,
}

impl JobView {
    /// A job, its error in `language` where the catalogue has it.
    #[must_use]
    pub fn of(j: &StoredJob, language: Language) -> Self {
        let problem = problem_of(j.error.as_deref(), j.status, language);
        let mut links = BTreeMap::from([("self", format!("/api/v1/jobs/{}", j.id))]);
        if let Some(run) = &j.run_id {
            links.insert("run", format!("/api/v1/runs/{run}"));
        }
        if let Some(collection) = j.kind.collection() {
            links.insert(j.kind.name(), format!("/api/v1/{collection}/{}", j.id));
        }
        Self {
            id: j.id.to_string(),
            kind: j.kind,
            run_id: j.run_id.clone(),
            status: j.status,
            progress: j.progress,
            attempts: j.attempts,
            cancel_requested: j.cancel_requested,
            error: detail(problem.as_ref(), j.error.as_deref()),
            problem,
            created_at: j.created_at.clone(),
            started_at: j.started_at.clone(),
            finished_at: j.finished_at.clone(),
            links,
        }
    }
}

/// A fit or sweep: its job's status and progress and, once succeeded, its result.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StudyView {
    pub id: String,
    pub kind: JobKind,
    pub status: JobStatus,
    /// Fraction done, 0–1.
    pub progress: f64,
    /// Why the job did not succeed, in words.
    pub error: Option<String>,
    /// The same as a problem document (`budget_exceeded`, `job_failed`, `job_cancelled`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem: Option<JobProblem>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// The outcome, once succeeded.
    #[schema(value_type = Option<Object>)]
    pub result: Option<Value>,
    pub links: BTreeMap<&'static str, String>,
}

impl StudyView {
    /// A fit or sweep, its error in `language` where the catalogue has it.
    #[must_use]
    pub fn of(j: &StoredJob, language: Language) -> Self {
        let problem = problem_of(j.error.as_deref(), j.status, language);
        let collection = j.kind.collection().unwrap_or("jobs");
        let mut links = BTreeMap::from([
            ("self", format!("/api/v1/{collection}/{}", j.id)),
            ("job", format!("/api/v1/jobs/{}", j.id)),
        ]);
        if let Some(run) = j
            .result
            .as_ref()
            .and_then(|r| r.get("fitted_run"))
            .and_then(Value::as_str)
        {
            links.insert("fitted_run", format!("/api/v1/runs/{run}"));
        }
        if j.kind == JobKind::Sweep {
            links.insert("csv", format!("/api/v1/sweeps/{}?format=csv", j.id));
        }
        Self {
            id: j.id.to_string(),
            kind: j.kind,
            status: j.status,
            progress: j.progress,
            error: detail(problem.as_ref(), j.error.as_deref()),
            problem,
            created_at: j.created_at.clone(),
            started_at: j.started_at.clone(),
            finished_at: j.finished_at.clone(),
            result: j.result.clone(),
            links,
        }
    }
}

/// One page of fits or sweeps, newest first. A sweep's `result` is left out here (its
/// table can be large); `GET /api/v1/sweeps/{id}` has it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StudyPage {
    pub studies: Vec<StudyView>,
    /// Pass as `cursor` for the next page; absent on the last page.
    pub next_cursor: Option<String>,
}
