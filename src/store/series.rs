//! Reading a run's samples back: the stored channels, and for a simulation the road
//! regenerated from its excitation (it is never stored) with the velocity its engine
//! integrated.

use super::run::{RunSource, StoredRun};
use super::{Store, StoreError};
use crate::model::channels::{Channel, SimulatedSeries};
use crate::model::nonlinear::integrated_road_velocity;
use crate::model::series::{MeasuredSeries, RunSeries};

impl Store {
    /// Loads from storage what reading `channels` of `run` needs, as the run's kind of
    /// series. Regenerating a road (an ISO profile over many samples) is CPU work, so it
    /// runs on a blocking thread.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the run was deleted meanwhile; corrupt or missing
    /// channels; database errors.
    pub async fn load_series(
        &self,
        run: &StoredRun,
        channels: &[Channel],
    ) -> Result<RunSeries, StoreError> {
        let simulated = matches!(run.source, RunSource::Simulation(_));
        let needed = RunSeries::needed_for(simulated, channels);
        let mut stored = self.get_channels(run.seq, &needed).await?;
        let source = match &run.source {
            RunSource::Experiment(_) => {
                return Ok(RunSeries::Measured(MeasuredSeries::from_stored(stored)));
            }
            RunSource::Simulation(source) => source,
        };
        let n = source.spec.n_samples;
        let states_present = needed
            .iter()
            .filter(|name| **name != Channel::ZR.name())
            .all(|name| stored.get(*name).is_some_and(|v| v.len() == n));
        if !states_present {
            // A run deleted (or never completed) between reading its row and its channels.
            return Err(StoreError::NotFound);
        }
        let mut road_velocity = Vec::new();
        if needed.contains(&Channel::ZR.name()) {
            let (excitation, grid, terms) = (
                source.spec.excitation.clone(),
                source.spec.grid(),
                source.terms,
            );
            let (z_r, velocity) = tokio::task::spawn_blocking(move || {
                let z_r = excitation.sample(&grid);
                (z_r, integrated_road_velocity(&excitation, &grid, &terms))
            })
            .await
            .map_err(|e| StoreError::Corrupt(format!("road regeneration failed: {e}")))?;
            stored.insert(Channel::ZR.name().to_string(), z_r);
            road_velocity = velocity;
        }
        Ok(RunSeries::Simulated(
            SimulatedSeries::from_stored(stored, n, source.spec.params, source.spec.sample_rate_hz)
                .with_terms(source.terms)
                .with_road_velocity(road_velocity),
        ))
    }

    /// The measured track of an experiment: `t`, `z_s` and, when stored, `z_u`.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] for a run that is not an experiment; database errors.
    pub async fn load_track(&self, run: &StoredRun) -> Result<MeasuredSeries, StoreError> {
        match self.load_series(run, &MeasuredSeries::STORED).await? {
            RunSeries::Measured(m) => Ok(m),
            RunSeries::Simulated(_) => Err(StoreError::NotFound),
        }
    }
}
