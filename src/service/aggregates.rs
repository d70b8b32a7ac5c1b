//! Aggregates of repeated runs for any caller, over the runs they may read: every analysed
//! quantity of `z_s` as mean, SD and 95 % interval, and the mean release-aligned track with
//! its band (see [`crate::class::aggregate`]). The runs are named one by one or chosen by
//! their tags.

use super::class::class_runs;
use super::{Actor, Service, ServiceError, blocking};
use crate::access::Scope;
use crate::class::{MeanTrace, RunsAggregate, aggregate_quantities, mean_trace};
use crate::model::channels::Channel;
use crate::store::{RunFilter, RunId, RunStatus};

/// Most runs one aggregate reads.
pub const MAX_AGGREGATED_RUNS: usize = 200;

/// Most points of the mean trace answered: a longer one keeps every k-th point.
pub const MAX_TRACE_POINTS: usize = 2000;

/// Which runs to aggregate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Selection {
    /// These runs (each must be readable by the caller, or the request is `not_found`).
    Runs(Vec<RunId>),
    /// Every run the caller may read that carries all these `(key, value)` tags.
    Tags(Vec<(String, String)>),
}

/// The aggregate of the selected runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregated {
    pub runs: Vec<RunId>,
    pub quantities: RunsAggregate,
    /// The mean of the released tracks among them; `None` when none has a release.
    pub mean_trace: Option<MeanTrace>,
}

impl Service {
    /// The aggregate of `selection`, as `actor` may read it.
    ///
    /// # Errors
    /// `not_found` for a named run the caller may not read; a bad parameter for no runs,
    /// more than [`MAX_AGGREGATED_RUNS`] or a run not succeeded; storage errors.
    pub async fn aggregate(
        &self,
        actor: &Actor,
        selection: &Selection,
    ) -> Result<Aggregated, ServiceError> {
        actor
            .require(Scope::RunsRead)
            .map_err(ServiceError::denied("run"))?;
        let runs = match selection {
            Selection::Runs(ids) => {
                let mut runs = Vec::with_capacity(ids.len());
                for id in ids {
                    runs.push(self.run(actor, id).await.map_err(|e| match e {
                        ServiceError::NotFound { what, .. } => ServiceError::NotFound {
                            what,
                            id: Some(id.to_string()),
                        },
                        other => other,
                    })?);
                }
                runs
            }
            Selection::Tags(tags) => {
                let filter = RunFilter {
                    tags: tags.clone(),
                    limit: i64::try_from(MAX_AGGREGATED_RUNS + 1).unwrap_or(i64::MAX),
                    ..RunFilter::default()
                };
                self.runs(actor, &filter)
                    .await?
                    .into_iter()
                    .filter(|r| r.status == RunStatus::Succeeded)
                    .collect()
            }
        };
        if runs.is_empty() {
            return Err(ServiceError::parameter(
                "tag",
                "no finished run the caller may read has these tags",
            ));
        }
        if runs.len() > MAX_AGGREGATED_RUNS {
            return Err(ServiceError::parameter(
                "runs",
                format!("at most {MAX_AGGREGATED_RUNS} runs are aggregated at once"),
            ));
        }
        if let Some(run) = runs.iter().find(|r| r.status != RunStatus::Succeeded) {
            return Err(ServiceError::NotReady { status: run.status });
        }
        let mut traces = Vec::new();
        for run in &runs {
            if !run.channels().contains(&Channel::ZS) {
                continue;
            }
            let loaded = self.load_compared(actor, &run.id, Channel::ZS).await?;
            if loaded.trace.release_s.is_some() {
                traces.push(loaded.trace);
            }
        }
        let ids = runs.iter().map(|r| r.id.clone()).collect();
        blocking(move || {
            let class = class_runs(&runs, &Default::default(), &[]);
            let quantities = aggregate_quantities(&class.iter().collect::<Vec<_>>());
            let mean_trace = mean_trace(&traces)
                .map_err(|e| ServiceError::NoOverlap(e.to_string()))?
                .map(thinned);
            Ok(Aggregated {
                runs: ids,
                quantities,
                mean_trace,
            })
        })
        .await?
    }
}

/// `trace` with at most [`MAX_TRACE_POINTS`] points, every k-th kept.
fn thinned(trace: MeanTrace) -> MeanTrace {
    let step = trace.t_s.len().div_ceil(MAX_TRACE_POINTS).max(1);
    let keep = |v: Vec<f64>| v.into_iter().step_by(step).collect::<Vec<_>>();
    MeanTrace {
        tracks: trace.tracks,
        t_s: keep(trace.t_s),
        mean_m: keep(trace.mean_m),
        sd_m: trace.sd_m.map(keep),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_trace_is_thinned_evenly_and_a_short_one_kept() {
        let n = 10_001;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let long = MeanTrace {
            tracks: 2,
            t_s: t.clone(),
            mean_m: t.clone(),
            sd_m: Some(t.clone()),
        };
        let thin = thinned(long);
        assert!(thin.t_s.len() <= MAX_TRACE_POINTS, "{}", thin.t_s.len());
        assert_eq!(thin.t_s.len(), thin.mean_m.len());
        assert_eq!(
            thin.t_s[1] - thin.t_s[0],
            6e-3,
            "every 6th of 10 001 points"
        );
        let short = MeanTrace {
            tracks: 1,
            t_s: t[..100].to_vec(),
            mean_m: t[..100].to_vec(),
            sd_m: None,
        };
        assert_eq!(thinned(short.clone()), short);
    }
}
