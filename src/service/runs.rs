//! Reading and deleting runs, and their samples.

use super::{Actor, Service, ServiceError};
use crate::access::{Scope, Sight};
use crate::model::channels::Channel;
use crate::model::grid::TimeWindow;
use crate::model::series::RunSeries;
use crate::store::{Original, RunFilter, RunId, RunStatus, StoreError, StoredRun};

impl Service {
    /// One run.
    ///
    /// # Errors
    /// `not_found`; storage errors.
    pub async fn run(&self, actor: &Actor, id: &RunId) -> Result<StoredRun, ServiceError> {
        let run = self
            .store
            .get_run(id)
            .await
            .map_err(ServiceError::not_found("run"))?;
        let sight = actor
            .read(&run.owner)
            .map_err(ServiceError::denied("run"))?;
        Ok(as_seen(run, sight))
    }

    /// The runs matching `filter`.
    ///
    /// # Errors
    /// Storage errors.
    pub async fn runs(
        &self,
        actor: &Actor,
        filter: &RunFilter,
    ) -> Result<Vec<StoredRun>, ServiceError> {
        actor
            .require(Scope::RunsRead)
            .map_err(ServiceError::denied("run"))?;
        let filter = RunFilter {
            visibility: actor.visibility(),
            ..filter.clone()
        };
        let runs = self.store.list_runs(&filter).await?;
        Ok(runs
            .into_iter()
            .filter_map(|run| {
                let sight = actor.read(&run.owner).ok()?;
                Some(as_seen(run, sight))
            })
            .collect())
    }

    /// Deletes a run with its samples and job.
    ///
    /// # Errors
    /// `not_found`; storage errors.
    pub async fn delete_run(&self, actor: &Actor, id: &RunId) -> Result<(), ServiceError> {
        let run = self
            .store
            .get_run(id)
            .await
            .map_err(ServiceError::not_found("run"))?;
        actor
            .change(&run.owner)
            .map_err(ServiceError::denied("run"))?;
        self.store
            .delete_run(id)
            .await
            .map_err(ServiceError::not_found("run"))?;
        if let Some(course) = &run.owner.course {
            let name = Some(run.meta.name.as_str());
            self.course_audit_entry(actor, course, "run_deleted", Some(id.as_str()), name)
                .await;
        }
        Ok(())
    }

    /// The samples of `channels` of a run that has succeeded (of a simulation, with a
    /// `window`, only the part within it). Every channel must be one the run offers.
    ///
    /// # Errors
    /// `not_ready` before the run succeeded; `not_found` when it is deleted meanwhile.
    pub async fn series(
        &self,
        run: &StoredRun,
        channels: &[Channel],
        window: Option<TimeWindow>,
    ) -> Result<RunSeries, ServiceError> {
        if run.status != RunStatus::Succeeded {
            return Err(ServiceError::NotReady { status: run.status });
        }
        self.store
            .load_series(run, channels, window)
            .await
            .map_err(ServiceError::not_found("run"))
    }

    /// The file an experiment was made from.
    ///
    /// # Errors
    /// `not_found` for no run or a run that is not an experiment.
    pub async fn original(&self, actor: &Actor, id: &RunId) -> Result<Original, ServiceError> {
        self.run(actor, id).await.map_err(|e| match e {
            ServiceError::NotFound { .. } => ServiceError::NotFound {
                what: "experiment",
                id: None,
            },
            other => other,
        })?;
        self.store.get_original(id).await.map_err(|e| match e {
            StoreError::NotFound => ServiceError::NotFound {
                what: "experiment",
                id: None,
            },
            other => other.into(),
        })
    }
}

/// A run as `sight` shows it: another team's run without its team and author when the
/// course hides names.
fn as_seen(mut run: StoredRun, sight: Sight) -> StoredRun {
    if sight == Sight::Anonymised {
        run.owner.team = None;
        run.owner.author = None;
        run.owner_names.team = None;
        run.owner_names.author = None;
    }
    run
}

/// The channels named by `list` (comma-separated; empty means every channel the run
/// offers), each one the run offers, without repeats.
///
/// # Errors
/// A bad `channels` parameter naming the channel the run lacks.
pub fn pick_channels(run: &StoredRun, list: Option<&str>) -> Result<Vec<Channel>, ServiceError> {
    let available = run.channels();
    let Some(list) = list.filter(|l| !l.trim().is_empty()) else {
        return Ok(available);
    };
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let channel = Channel::parse(name)
            .filter(|c| available.contains(c))
            .ok_or_else(|| {
                let known: Vec<&str> = available.iter().map(|c| c.name()).collect();
                ServiceError::parameter(
                    "channels",
                    format!(
                        "unknown channel `{name}`; this run has: {}",
                        known.join(", ")
                    ),
                )
            })?;
        if !out.contains(&channel) {
            out.push(channel);
        }
    }
    Ok(out)
}

/// One signal channel (not `t`) the run offers: `name`, or `z_s` when absent.
///
/// # Errors
/// A bad `channel` parameter listing the channels the run has.
pub fn pick_channel(run: &StoredRun, name: Option<&str>) -> Result<Channel, ServiceError> {
    let available = run.channels();
    let name = name.unwrap_or("z_s");
    Channel::parse(name)
        .filter(|c| *c != Channel::T && available.contains(c))
        .ok_or_else(|| {
            let known: Vec<&str> = available
                .iter()
                .filter(|c| **c != Channel::T)
                .map(|c| c.name())
                .collect();
            ServiceError::parameter(
                "channel",
                format!(
                    "this run has no channel `{name}`; it has: {}",
                    known.join(", ")
                ),
            )
        })
}
