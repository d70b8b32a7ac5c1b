//! A stored run as the rest of the server sees it: decoded once, here, from its row.
//!
//! A run is a simulation (its source is the validated spec the engine ran: parameters,
//! excitation, grid, initial state) or an experiment (its source is the upload: the file's
//! facts, the metadata and the parser's diagnostics). Both carry their metadata (name,
//! tags, notes), their status and the analysis computed when they were stored. Nothing
//! outside the store sees the row's text columns.

use super::StoreError;
use super::ids::{CourseId, PersonId, TeamId};
use super::ids::{JobId, RunId};
use super::kinds::{JobStatus, RunKind, RunStatus};
use super::owner::{Owner, OwnerNames};
use super::profiles::{self, StoredExcitation};
use crate::analysis::TestKind;
use crate::model::channels::Channel;
use crate::model::excitation::Initial;
use crate::model::params::ParamSet;
use crate::model::series::MeasuredSeries;
use crate::model::spec::{RunMeta, SimSpec};
use crate::model::terms::Terms;
use serde::Deserialize;
use serde::de::IgnoredAny;
use serde_json::Value;
use serde_json::value::RawValue;
use std::collections::BTreeMap;

/// A run, decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredRun {
    /// Internal order of runs (newest highest); never served.
    pub(crate) seq: i64,
    pub id: RunId,
    pub meta: RunMeta,
    pub status: RunStatus,
    pub error: Option<String>,
    /// RFC 3339 UTC with milliseconds.
    pub created_at: String,
    pub finished_at: Option<String>,
    pub source: RunSource,
    /// The analysis computed when the run was stored; `None` until then.
    pub analysis: Option<StoredAnalysis>,
    /// The job that computes a simulation (absent for experiments).
    pub job: Option<JobRef>,
    /// The course, team and author the run belongs to (none in a personal database).
    pub owner: Owner,
    pub owner_names: OwnerNames,
}

/// Where a run's samples come from.
#[derive(Debug, Clone, PartialEq)]
pub enum RunSource {
    Simulation(SimulationSource),
    Experiment(ExperimentSource),
}

/// What the engine runs (or ran) for a simulated run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSource {
    /// Whole when the run was read alone; a list leaves a profile's samples out.
    pub spec: SimSpec<StoredExcitation>,
    /// The nonlinear terms ([`Terms::NONE`] for the exact linear engine).
    pub terms: Terms,
    /// The initial state as given (`None` when the excitation sets it).
    pub initial_input: Option<Initial>,
}

/// What an upload stored.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentSource {
    /// The bench's parameters as the students gave them.
    pub params: Option<ParamSet>,
    /// From the first to the last sample [s].
    pub duration_s: f64,
    /// Mean frame rate [Hz].
    pub sample_rate_hz: Option<f64>,
    pub n_samples: usize,
    /// The channels the upload stored (`t`, `z_s` and, with a wheel track, `z_u`).
    pub channels: Vec<Channel>,
    /// The upload's metadata as validated (test, rpm, lobes, load_kg, units, fps, tracks).
    pub metadata: Value,
    /// How the parser read the file, as stored and served.
    pub diagnostics: StoredJson,
    pub original: OriginalInfo,
}

/// The facts of an uploaded file (its bytes are read separately).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OriginalInfo {
    pub filename: String,
    pub media_type: String,
    pub size_bytes: i64,
    /// Lower-case hex SHA-256 of the bytes.
    pub sha256: String,
}

/// The job of a simulated run, as its run shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRef {
    pub id: JobId,
    pub status: JobStatus,
    /// Fraction done, 0–1.
    pub progress: f64,
}

/// A JSON document the server wrote, kept as its text and served as it is: nothing
/// parses it into a tree that nothing reads, and it is checked once, when served.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredJson(String);

/// A run's stored analysis: the document served as it is (its JSON text, not a parsed
/// tree: listing hundreds of runs reads only the facts), and the facts of each
/// displacement channel the server itself uses (comparisons, summaries).
#[derive(Debug, Clone, PartialEq)]
pub struct StoredAnalysis {
    pub(super) document: StoredJson,
    /// The displacement channels whose analysis succeeded.
    pub(super) channels: Vec<(Channel, ChannelFacts)>,
}

/// What the analysis of one displacement channel found, where it succeeded.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelFacts {
    pub test: Option<TestKind>,
    /// Where the record settled [m], in the channel's own reference.
    pub rest_value_m: Option<f64>,
    /// Free tests: the instant of release [s].
    pub release_time_s: Option<f64>,
    /// Free: natural frequency; forced: excitation frequency [Hz].
    pub frequency_hz: Option<f64>,
    /// Free tests.
    pub damping_ratio: Option<f64>,
    /// Free: the damped-sine fit's amplitude; forced: the response amplitude [m].
    pub amplitude_m: Option<f64>,
    /// Forced tests: phase of the response [deg].
    pub phase_deg: Option<f64>,
}

/// The channels of an analysis document that [`ChannelFacts`] reads.
#[derive(Deserialize)]
pub(super) struct AnalysisDoc {
    pub(super) z_s: Option<ChannelDoc>,
    pub(super) z_u: Option<ChannelDoc>,
}

/// The parts of a channel analysis document that [`ChannelFacts`] reads.
#[derive(Deserialize)]
pub(super) struct ChannelDoc {
    pub(super) error: Option<IgnoredAny>,
    pub(super) test: Option<TestKind>,
    pub(super) rest_value_m: Option<f64>,
    pub(super) free: Option<FreeDoc>,
    pub(super) forced: Option<ForcedDoc>,
}

#[derive(Deserialize)]
pub(super) struct FreeDoc {
    pub(super) release_time_s: Option<f64>,
    pub(super) natural_frequency_hz: Option<f64>,
    pub(super) damping_ratio: Option<f64>,
    pub(super) damped_sine_fit: Option<AmplitudeDoc>,
}

#[derive(Deserialize)]
pub(super) struct AmplitudeDoc {
    pub(super) amplitude_m: Option<f64>,
}

#[derive(Deserialize)]
pub(super) struct ForcedDoc {
    pub(super) frequency_hz: Option<f64>,
    pub(super) amplitude_m: Option<f64>,
    pub(super) phase_deg: Option<f64>,
}

impl ChannelFacts {
    fn of(doc: ChannelDoc) -> Self {
        let mut facts = Self {
            test: doc.test,
            rest_value_m: doc.rest_value_m,
            ..Self::default()
        };
        if let Some(free) = doc.free {
            facts.release_time_s = free.release_time_s;
            facts.frequency_hz = free.natural_frequency_hz;
            facts.damping_ratio = free.damping_ratio;
            facts.amplitude_m = free.damped_sine_fit.and_then(|f| f.amplitude_m);
        }
        if let Some(forced) = doc.forced {
            facts.frequency_hz = forced.frequency_hz.or(facts.frequency_hz);
            facts.amplitude_m = forced.amplitude_m.or(facts.amplitude_m);
            facts.phase_deg = forced.phase_deg;
        }
        facts
    }
}

/// A run's row as the query reads it (text documents still encoded).
#[derive(Debug)]
pub(super) struct RunRow {
    pub(super) seq: i64,
    pub(super) id: RunId,
    pub(super) kind: RunKind,
    pub(super) name: String,
    pub(super) status: RunStatus,
    pub(super) error: Option<String>,
    pub(super) created_at: String,
    pub(super) finished_at: Option<String>,
    pub(super) params: Option<String>,
    pub(super) excitation: Option<String>,
    /// The `profiles` row of a profile kept apart (see [`super::profiles`]).
    pub(super) profile_digest: Option<String>,
    /// Its times and heights, when the query joined them (a run read alone): `None` when
    /// it did not (a list), `Some(None)` when it found no row.
    pub(super) profile_samples: Option<Option<profiles::SampleBlobs>>,
    pub(super) initial: Option<String>,
    pub(super) duration_s: Option<f64>,
    pub(super) sample_rate_hz: Option<f64>,
    pub(super) n_samples: Option<i64>,
    pub(super) notes: Option<String>,
    pub(super) analysis: Option<String>,
    pub(super) job_id: Option<JobId>,
    pub(super) job_status: Option<JobStatus>,
    pub(super) job_progress: Option<f64>,
    /// Names of the stored channels, comma-separated.
    pub(super) stored_channels: Option<String>,
    pub(super) experiment: Option<String>,
    pub(super) diagnostics: Option<String>,
    pub(super) original_filename: Option<String>,
    pub(super) original_media_type: Option<String>,
    pub(super) original_size_bytes: Option<i64>,
    pub(super) original_sha256: Option<String>,
    /// A JSON object.
    pub(super) tags: BTreeMap<String, String>,
    pub(super) course_id: Option<CourseId>,
    pub(super) course_code: Option<String>,
    pub(super) team_id: Option<TeamId>,
    pub(super) team_name: Option<String>,
    pub(super) author_id: Option<PersonId>,
    pub(super) author_name: Option<String>,
}

fn document<T: serde::de::DeserializeOwned>(
    text: Option<&str>,
    what: &str,
    id: &RunId,
) -> Result<Option<T>, StoreError> {
    text.map(|t| {
        serde_json::from_str(t).map_err(|e| StoreError::Corrupt(format!("{what} of run {id}: {e}")))
    })
    .transpose()
}

fn corrupt(what: &str, id: &RunId) -> StoreError {
    StoreError::Corrupt(format!("{what} of run {id}"))
}

impl RunRow {
    /// Decodes the row, checking every stored document.
    pub(super) fn decode(self) -> Result<StoredRun, StoreError> {
        let id = self.id;
        let params: Option<ParamSet> = document(self.params.as_deref(), "params", &id)?;
        let source = match self.kind {
            RunKind::Simulation => {
                let params = params.ok_or_else(|| corrupt("params", &id))?;
                let column = self
                    .excitation
                    .as_deref()
                    .ok_or_else(|| corrupt("excitation", &id))?;
                let samples = self
                    .profile_samples
                    .as_ref()
                    .map(|joined| joined.as_ref().map(|(t, z)| (t.as_slice(), z.as_slice())));
                let excitation =
                    profiles::decode(column, self.profile_digest.is_some(), samples)
                        .map_err(|e| StoreError::Corrupt(format!("excitation of run {id}: {e}")))?;
                let initial_input: Option<Initial> =
                    document(self.initial.as_deref(), "initial", &id)?;
                let linear = params.validate("").map_err(|_| corrupt("params", &id))?;
                let initial = excitation
                    .whole()
                    .and_then(|e| e.initial_state(&linear))
                    .unwrap_or_else(|| initial_input.unwrap_or_default().state());
                let n_samples = self
                    .n_samples
                    .and_then(|n| usize::try_from(n).ok())
                    .ok_or_else(|| corrupt("n_samples", &id))?;
                let (Some(duration_s), Some(sample_rate_hz)) =
                    (self.duration_s, self.sample_rate_hz)
                else {
                    return Err(corrupt("grid", &id));
                };
                RunSource::Simulation(SimulationSource {
                    spec: SimSpec {
                        params: linear,
                        excitation,
                        initial,
                        duration_s,
                        sample_rate_hz,
                        n_samples,
                    },
                    terms: params.terms(),
                    initial_input,
                })
            }
            RunKind::Experiment => {
                let stored = self.stored_channels.unwrap_or_default();
                let stored: Vec<&str> = stored.split(',').collect();
                RunSource::Experiment(ExperimentSource {
                    params,
                    duration_s: self.duration_s.unwrap_or(0.0),
                    sample_rate_hz: self.sample_rate_hz,
                    n_samples: self
                        .n_samples
                        .and_then(|n| usize::try_from(n).ok())
                        .unwrap_or(0),
                    channels: MeasuredSeries::STORED
                        .into_iter()
                        .filter(|c| stored.contains(&c.name()))
                        .collect(),
                    metadata: document(self.experiment.as_deref(), "metadata", &id)?
                        .ok_or_else(|| corrupt("metadata", &id))?,
                    diagnostics: StoredJson(
                        self.diagnostics
                            .ok_or_else(|| corrupt("diagnostics", &id))?,
                    ),
                    original: OriginalInfo {
                        filename: self.original_filename.unwrap_or_default(),
                        media_type: self.original_media_type.unwrap_or_default(),
                        size_bytes: self.original_size_bytes.unwrap_or(0),
                        sha256: self.original_sha256.unwrap_or_default(),
                    },
                })
            }
        };
        let job = match (self.job_id, self.job_status) {
            (Some(id), Some(status)) => Some(JobRef {
                id,
                status,
                progress: self.job_progress.unwrap_or(0.0),
            }),
            _ => None,
        };
        Ok(StoredRun {
            seq: self.seq,
            meta: RunMeta {
                name: self.name,
                tags: self.tags,
                notes: self.notes,
            },
            status: self.status,
            error: self.error,
            created_at: self.created_at,
            finished_at: self.finished_at,
            source,
            analysis: self
                .analysis
                .as_deref()
                .map(StoredAnalysis::decode)
                .transpose()?,
            job,
            id,
            owner: Owner {
                course: self.course_id,
                team: self.team_id,
                author: self.author_id,
            },
            owner_names: OwnerNames {
                course: self.course_code,
                team: self.team_name,
                author: self.author_name,
            },
        })
    }
}

impl StoredJson {
    /// The document as served; `None` (and an error logged) when the stored text is not
    /// JSON.
    #[must_use]
    pub fn to_raw(&self) -> Option<Box<RawValue>> {
        RawValue::from_string(self.0.clone())
            .map_err(|e| tracing::error!(error = %e, "a stored JSON document is damaged"))
            .ok()
    }
}

impl StoredAnalysis {
    /// Decodes a stored analysis document.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when it is not JSON.
    pub(crate) fn decode(text: &str) -> Result<Self, StoreError> {
        let corrupt = |e: serde_json::Error| StoreError::Corrupt(format!("analysis: {e}"));
        // Reading the facts checks the whole text.
        let doc: AnalysisDoc = serde_json::from_str(text).map_err(corrupt)?;
        let document = StoredJson(text.to_owned());
        let channels = [(Channel::ZS, doc.z_s), (Channel::ZU, doc.z_u)]
            .into_iter()
            .filter_map(|(c, doc)| {
                let doc = doc?;
                doc.error.is_none().then(|| (c, ChannelFacts::of(doc)))
            })
            .collect();
        Ok(Self { document, channels })
    }

    /// The whole document, as stored and served.
    #[must_use]
    pub fn document(&self) -> Option<Box<RawValue>> {
        self.document.to_raw()
    }

    /// The facts of a displacement channel whose analysis succeeded.
    #[must_use]
    pub fn channel(&self, channel: Channel) -> Option<&ChannelFacts> {
        self.channels
            .iter()
            .find_map(|(c, facts)| (*c == channel).then_some(facts))
    }
}

impl StoredRun {
    /// The run's place in the order of runs (newest highest), for pagination cursors.
    #[must_use]
    pub fn seq(&self) -> i64 {
        self.seq
    }

    #[must_use]
    pub fn kind(&self) -> RunKind {
        match self.source {
            RunSource::Simulation(_) => RunKind::Simulation,
            RunSource::Experiment(_) => RunKind::Experiment,
        }
    }

    /// The channels the run offers: every channel of a simulation (with `contact` when it
    /// models lift-off); what an experiment stored.
    #[must_use]
    pub fn channels(&self) -> Vec<Channel> {
        match &self.source {
            RunSource::Simulation(s) => Channel::of_run(&s.terms).to_vec(),
            RunSource::Experiment(e) => e.channels.clone(),
        }
    }

    /// The height to add to a simulation's displacements for absolute heights (a
    /// release's rest height) [m].
    #[must_use]
    pub fn offset_m(&self) -> Option<f64> {
        match &self.source {
            RunSource::Simulation(s) => s.spec.excitation.offset_m(),
            RunSource::Experiment(_) => None,
        }
    }

    /// The parameter set of the run, as given: a simulation's, or the bench's that an
    /// experiment's uploader stated.
    #[must_use]
    pub fn params(&self) -> Option<ParamSet> {
        match &self.source {
            RunSource::Simulation(s) => Some(ParamSet::from_parts(s.spec.params, s.terms)),
            RunSource::Experiment(e) => e.params,
        }
    }

    /// Samples per channel (0 for a simulation not run yet).
    #[must_use]
    pub fn n_samples(&self) -> usize {
        match &self.source {
            RunSource::Simulation(s) => s.spec.n_samples,
            RunSource::Experiment(e) => e.n_samples,
        }
    }
}
