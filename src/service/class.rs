//! The instructor's class view over the runs a caller may see: stored runs (and fits of
//! them) turned into [`ClassRun`]s, then the summary, aggregates, tables and figures of
//! [`crate::class`] and [`crate::plot::class`]. Which runs a caller may see, and which
//! team and author each belongs to, the caller decides: these functions take the runs and
//! their labels as given and check nothing.
//!
//! How a stored run is read:
//! - the team and author from `names` (a run it does not label is in the team
//!   [`NO_TEAM`]);
//! - the test, load [kg] and rpm from an upload's metadata; a simulation's test from its
//!   excitation (as its analysis read it), its rpm from a cam, no load;
//! - k_s and the model's body mode from the run's parameters (with the load on the sprung
//!   mass); none when an upload states no parameters;
//! - the measured values from the analysis of `z_s` (natural frequency and damping ratio
//!   only for a free test);
//! - fitted k_s, c_s and f_c_s from the newest succeeded fit of the run that left them
//!   free.

use super::{Actor, Service, ServiceError, blocking};
use crate::analysis::{AnalysisContext, PROFILE_TEST, TestKind};
use crate::class::summary::{Condition, Fitted, Measured, ModelValues, Origin};
use crate::class::{ClassRun, ClassSummary, MeanTrace, mean_trace, summarise, summary_csv};
use crate::model::channels::Channel;
use crate::model::excitation::Excitation;
use crate::model::params::Params;
use crate::plot::Figure;
use crate::plot::class::overlay_figure;
use crate::store::{JobKind, JobStatus, RunId, RunSource, StoredJob, StoredRun};
use serde::Deserialize;
use std::collections::BTreeMap;

/// The team of a run that `names` does not label.
pub const NO_TEAM: &str = "(no team)";

/// Who a run belongs to, as the caller names them (user text).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunLabel {
    pub team: String,
    pub author: Option<String>,
}

/// The labels of runs, by run id.
pub type RunLabels = BTreeMap<RunId, RunLabel>;

#[derive(Deserialize)]
struct UploadFacts {
    test: Option<TestKind>,
    rpm: Option<f64>,
    load_kg: Option<f64>,
}

#[derive(Deserialize)]
struct FitDoc {
    experiment: String,
    fit: FitOutcomeDoc,
}

#[derive(Deserialize)]
struct FitOutcomeDoc {
    estimates: BTreeMap<String, EstimateDoc>,
}

#[derive(Deserialize)]
struct EstimateDoc {
    value: f64,
}

/// The fitted values of each experiment, from the newest succeeded fit of it.
fn fitted_by_run(fits: &[StoredJob]) -> BTreeMap<String, Fitted> {
    let mut newest: Vec<&StoredJob> = fits
        .iter()
        .filter(|j| j.kind == JobKind::Fit && j.status == JobStatus::Succeeded)
        .collect();
    newest.sort_by_key(|j| std::cmp::Reverse(j.seq));
    let mut out = BTreeMap::new();
    for job in newest {
        let Some(doc) = job
            .result
            .as_ref()
            .and_then(|r| FitDoc::deserialize(r).ok())
        else {
            continue;
        };
        let get = |name: &str| doc.fit.estimates.get(name).map(|e| e.value);
        out.entry(doc.experiment.clone()).or_insert(Fitted {
            k_s_n_m: get("k_s"),
            c_s_n_s_m: get("c_s"),
            f_c_s_n: get("f_c_s"),
        });
    }
    out
}

fn condition_of(run: &StoredRun, k_s_n_m: Option<f64>) -> Condition {
    let (test, load_kg, rpm) = match &run.source {
        RunSource::Experiment(e) => {
            let facts = UploadFacts::deserialize(&e.metadata).unwrap_or(UploadFacts {
                test: None,
                rpm: None,
                load_kg: None,
            });
            let test = facts.test.unwrap_or(if facts.rpm.is_some() {
                TestKind::Forced
            } else {
                TestKind::Free
            });
            (test, facts.load_kg, facts.rpm)
        }
        RunSource::Simulation(s) => {
            // A list reads a road profile without its samples.
            let test = s.spec.excitation.whole().map_or(PROFILE_TEST, |e| {
                AnalysisContext::for_excitation(e, &s.spec.params).test
            });
            let rpm = match s.spec.excitation.whole() {
                Some(Excitation::Cam(cam)) => Some(cam.rpm),
                _ => None,
            };
            (test, None, rpm)
        }
    };
    Condition {
        test,
        k_s_n_m,
        load_kg,
        rpm: rpm.filter(|_| test == TestKind::Forced),
    }
}

/// The model's values of each parameter set and load met so far: a class's runs share a
/// few benches, and a modal table per run would be most of the summary's time.
#[derive(Default)]
struct Models(std::collections::HashMap<[u64; 7], ModelValues>);

impl Models {
    fn of(&mut self, p: &Params, load_kg: Option<f64>) -> ModelValues {
        let key = [
            p.m_s,
            p.m_u,
            p.k_s,
            p.c_s,
            p.k_t,
            p.c_t,
            load_kg.unwrap_or(0.0),
        ]
        .map(f64::to_bits);
        *self
            .0
            .entry(key)
            .or_insert_with(|| ModelValues::of(p, load_kg))
    }
}

fn class_run(
    run: &StoredRun,
    names: &RunLabels,
    fitted: &BTreeMap<String, Fitted>,
    models: &mut Models,
) -> ClassRun {
    let label = names.get(&run.id);
    let params = run.params().and_then(|p| p.validate("").ok());
    let condition = condition_of(run, params.map(|p| p.k_s));
    let facts = run.analysis.as_ref().and_then(|a| a.channel(Channel::ZS));
    let free = condition.test == TestKind::Free;
    let measured = facts.map_or_else(Measured::default, |f| Measured {
        frequency_hz: f.frequency_hz.filter(|_| free),
        damping_ratio: f.damping_ratio.filter(|_| free),
        amplitude_m: f.amplitude_m,
        phase_deg: f.phase_deg,
        rest_value_m: f.rest_value_m,
    });
    ClassRun {
        id: run.id.to_string(),
        name: run.meta.name.clone(),
        team: label.map_or_else(|| NO_TEAM.to_string(), |l| l.team.clone()),
        author: label.and_then(|l| l.author.clone()),
        origin: match run.source {
            RunSource::Experiment(_) => Origin::Experiment,
            RunSource::Simulation(_) => Origin::Simulation,
        },
        condition,
        params,
        measured,
        model: params.map(|p| models.of(&p, condition.load_kg)),
        fitted: fitted.get(run.id.as_str()).copied(),
    }
}

/// The runs as the class view reads them (see the module documentation), with the fits
/// among `fits` (jobs of any kind; only succeeded fits count).
#[must_use]
pub fn class_runs(runs: &[StoredRun], names: &RunLabels, fits: &[StoredJob]) -> Vec<ClassRun> {
    let fitted = fitted_by_run(fits);
    let mut models = Models::default();
    runs.iter()
        .map(|r| class_run(r, names, &fitted, &mut models))
        .collect()
}

/// The summary table (CSV in `format`, one row per team and condition).
#[must_use]
pub fn summary_table(summary: &ClassSummary, format: crate::export::CsvFormat) -> String {
    summary_csv(summary, format)
}

impl Service {
    /// Each team's mean release-aligned `z_s` track over its free-test experiments among
    /// `runs`, in team order; a team whose tracks share no time span is left out.
    ///
    /// # Errors
    /// Storage errors.
    pub async fn class_traces(
        &self,
        actor: &Actor,
        runs: &[StoredRun],
        names: &RunLabels,
    ) -> Result<Vec<(String, MeanTrace)>, ServiceError> {
        let mut by_team: BTreeMap<String, Vec<crate::compare::Trace>> = BTreeMap::new();
        for run in runs {
            let class = class_run(run, names, &BTreeMap::new(), &mut Models::default());
            if class.origin != Origin::Experiment || class.condition.test != TestKind::Free {
                continue;
            }
            match self.load_compared(actor, &run.id, Channel::ZS).await {
                Ok(loaded) if loaded.trace.release_s.is_some() => {
                    by_team.entry(class.team).or_default().push(loaded.trace);
                }
                Ok(_) | Err(ServiceError::NotReady { .. } | ServiceError::NotFound { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        blocking(move || {
            by_team
                .into_iter()
                .filter_map(|(team, traces)| Some((team, mean_trace(&traces).ok()??)))
                .collect()
        })
        .await
    }

    /// The overlay figure of [`Service::class_traces`].
    ///
    /// # Errors
    /// As [`Service::class_traces`].
    pub async fn class_overlay(
        &self,
        actor: &Actor,
        runs: &[StoredRun],
        names: &RunLabels,
        size: (u32, u32),
    ) -> Result<Figure, ServiceError> {
        Ok(overlay_figure(
            &self.class_traces(actor, runs, names).await?,
            size,
        ))
    }
}

/// Most runs of one course the class view reads.
const MAX_COURSE_RUNS: i64 = 20_000;

/// What the class view of a course reads: the runs the caller may read, their labels
/// (another team's name hidden behind `another team N` where the course hides names), and
/// the fits among them.
pub struct CourseRuns {
    pub runs: Vec<StoredRun>,
    pub labels: RunLabels,
    pub fits: Vec<StoredJob>,
}

impl Service {
    /// The runs of `course` that `actor` may read, labelled for the class view.
    ///
    /// # Errors
    /// `not_found` for a course the caller is not in; storage errors.
    pub async fn course_runs(
        &self,
        actor: &Actor,
        course: &crate::store::CourseId,
    ) -> Result<CourseRuns, ServiceError> {
        self.course(actor, course).await?;
        actor
            .require(crate::access::Scope::RunsRead)
            .map_err(ServiceError::denied("course"))?;
        let filter = crate::store::RunFilter {
            visibility: actor.visibility(),
            course: Some(course.clone()),
            limit: MAX_COURSE_RUNS,
            ..crate::store::RunFilter::default()
        };
        let stored = self.store.list_runs(&filter).await?;
        let mut hidden_teams: Vec<crate::store::TeamId> = Vec::new();
        let (mut runs, mut labels) = (Vec::new(), RunLabels::new());
        for run in stored {
            let Ok(sight) = actor.read(&run.owner) else {
                continue;
            };
            let label = match (sight, &run.owner.team) {
                (crate::access::Sight::Full, _) | (_, None) => RunLabel {
                    team: run
                        .owner_names
                        .team
                        .clone()
                        .unwrap_or_else(|| NO_TEAM.to_string()),
                    author: run.owner_names.author.clone(),
                },
                (crate::access::Sight::Anonymised, Some(team)) => {
                    let k = hidden_teams
                        .iter()
                        .position(|t| t == team)
                        .unwrap_or_else(|| {
                            hidden_teams.push(team.clone());
                            hidden_teams.len() - 1
                        });
                    RunLabel {
                        team: format!("another team {}", k + 1),
                        author: None,
                    }
                }
            };
            labels.insert(run.id.clone(), label);
            runs.push(run);
        }
        let fits = self
            .store
            .list_studies(
                JobKind::Fit,
                &crate::store::StudyFilter {
                    visibility: actor.visibility(),
                    status: Some(JobStatus::Succeeded),
                    limit: MAX_COURSE_RUNS,
                    ..crate::store::StudyFilter::default()
                },
            )
            .await?;
        Ok(CourseRuns { runs, labels, fits })
    }
}

impl Service {
    /// The class view's runs of `course`, as `actor` may read them (see
    /// [`Service::course_runs`]), read off the async threads.
    ///
    /// # Errors
    /// As [`Service::course_runs`].
    pub async fn course_class_runs(
        &self,
        actor: &Actor,
        course: &crate::store::CourseId,
    ) -> Result<Vec<ClassRun>, ServiceError> {
        let read = self.course_runs(actor, course).await?;
        blocking(move || class_runs(&read.runs, &read.labels, &read.fits)).await
    }

    /// The class summary of `course` as `actor` may read it, computed off the async
    /// threads.
    ///
    /// # Errors
    /// As [`Service::course_runs`].
    pub async fn course_summary(
        &self,
        actor: &Actor,
        course: &crate::store::CourseId,
    ) -> Result<ClassSummary, ServiceError> {
        let read = self.course_runs(actor, course).await?;
        blocking(move || summarise(&class_runs(&read.runs, &read.labels, &read.fits))).await
    }
}
