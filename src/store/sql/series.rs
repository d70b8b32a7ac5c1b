//! Reading a run's samples back: the stored channels, and for a simulation the road
//! regenerated from its excitation (it is never stored) with the velocity its engine
//! integrated, for a window only on the window's rows.

use super::Backend;
use super::runs::get_run_channels;
use crate::model::channels::{Channel, SimulatedSeries};
use crate::model::grid::TimeWindow;
use crate::model::nonlinear::road_in_rows;
use crate::model::series::{MeasuredSeries, RunSeries};
use crate::store::StoreError;
use crate::store::run::{RunSource, StoredRun};

impl Backend {
    pub async fn load_series(
        &self,
        run: &StoredRun,
        channels: &[Channel],
        window: Option<TimeWindow>,
    ) -> Result<RunSeries, StoreError> {
        let simulated = match &run.source {
            RunSource::Simulation(source) => Some(source.spec.grid()),
            RunSource::Experiment(_) => None,
        };
        let needed = RunSeries::needed_for(simulated.is_some(), channels);
        // A simulation's window is found on its grid, so only its rows are read.
        let rows = simulated
            .zip(window)
            .map(|(grid, window)| grid.window(window));
        let mut stored = get_run_channels(&self.read, (run.seq, &run.id), &needed, rows.clone())
            .await?
            .ok_or(StoreError::NotFound)?;
        let corrupt = |e: crate::model::channels::InconsistentSeries| {
            StoreError::Corrupt(format!("run {}: {e}", run.id))
        };
        let source = match &run.source {
            RunSource::Experiment(e) => {
                // `z_u` is the one channel an experiment may lack.
                if let Some(missing) = needed
                    .iter()
                    .find(|n| **n != Channel::ZU.name() && !stored.contains_key(**n))
                {
                    return Err(StoreError::Corrupt(format!(
                        "experiment {} has no channel {missing}",
                        run.id
                    )));
                }
                let series = MeasuredSeries::from_stored(stored, e.n_samples).map_err(corrupt)?;
                return Ok(RunSeries::Measured(series));
            }
            RunSource::Simulation(source) => source,
        };
        let rows = rows.unwrap_or(0..source.spec.n_samples);
        let n = rows.len();
        if let Some(missing) = needed
            .iter()
            .find(|n| **n != Channel::ZR.name() && !stored.contains_key(**n))
        {
            return Err(StoreError::Corrupt(format!(
                "simulation {} has no channel {missing}",
                run.id
            )));
        }
        let mut road_velocity = Vec::new();
        if needed.contains(&Channel::ZR.name()) {
            let excitation = source.spec.excitation.whole().cloned().ok_or_else(|| {
                StoreError::Corrupt(format!("simulation {} was read without its profile", run.id))
            })?;
            let (grid, terms) = (source.spec.grid(), source.terms);
            let part = rows.clone();
            // Only the window's rows of the road are regenerated.
            let (z_r, velocity) = tokio::task::spawn_blocking(move || {
                road_in_rows(&excitation, &grid, part, &terms)
            })
            .await
            .map_err(|e| StoreError::Corrupt(format!("road regeneration failed: {e}")))?;
            stored.insert(Channel::ZR.name().to_string(), z_r);
            road_velocity = velocity;
        }
        if !road_velocity.is_empty() && road_velocity.len() != n {
            return Err(StoreError::Corrupt(format!(
                "simulation {}: the road velocity has {} values, the run {n}",
                run.id,
                road_velocity.len()
            )));
        }
        let series =
            SimulatedSeries::from_stored(stored, n, source.spec.params, source.spec.sample_rate_hz)
                .map_err(corrupt)?;
        Ok(RunSeries::Simulated(
            series
                .with_terms(source.terms)
                .with_road_velocity(road_velocity)
                .starting_at(rows.start),
        ))
    }

    pub async fn load_track(&self, run: &StoredRun) -> Result<MeasuredSeries, StoreError> {
        match self.load_series(run, &MeasuredSeries::STORED, None).await? {
            RunSeries::Measured(m) => Ok(m),
            RunSeries::Simulated(_) => Err(StoreError::NotFound),
        }
    }
}
