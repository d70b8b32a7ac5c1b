//! The samples of a stored run, whichever kind it is.
//!
//! A simulated run stores the four states and derives every other channel (the road from
//! its excitation) ([`SimulatedSeries`]); an experiment stores what Tracker gave, `t`, `z_s` and
//! (with a wheel track) `z_u`, as absolute heights in metres, and derives nothing
//! ([`MeasuredSeries`]). [`RunSeries`] serves either through one interface.

use super::channels::{Channel, InconsistentSeries, SimulatedSeries, check_lengths};
use std::borrow::Cow;
use std::collections::BTreeMap;

/// The stored channels of an experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredSeries {
    /// Times [s], strictly increasing (not necessarily uniform).
    pub t: Vec<f64>,
    /// Sprung-mass height [m], absolute as tracked.
    pub z_s: Vec<f64>,
    /// Unsprung-mass height [m], when the file had that track.
    pub z_u: Option<Vec<f64>>,
}

impl MeasuredSeries {
    /// The channels an experiment can store, in output order.
    pub const STORED: [Channel; 3] = [Channel::T, Channel::ZS, Channel::ZU];

    /// Rebuilds the series from stored channels; absent ones stay empty (`z_u`: `None`).
    ///
    /// # Errors
    /// When a given channel does not hold `n_samples` values (storage that does not
    /// match its run).
    pub fn from_stored(
        mut stored: BTreeMap<String, Vec<f64>>,
        n_samples: usize,
    ) -> Result<Self, InconsistentSeries> {
        check_lengths(&stored, n_samples)?;
        Ok(Self {
            t: stored.remove(Channel::T.name()).unwrap_or_default(),
            z_s: stored.remove(Channel::ZS.name()).unwrap_or_default(),
            z_u: stored.remove(Channel::ZU.name()),
        })
    }

    /// A stored channel, or `None` when the experiment does not have it.
    #[must_use]
    pub fn channel(&self, channel: Channel) -> Option<&[f64]> {
        match channel {
            Channel::T => Some(&self.t),
            Channel::ZS => Some(&self.z_s),
            Channel::ZU => self.z_u.as_deref(),
            _ => None,
        }
    }
}

/// The samples of a simulated or an experimental run.
#[derive(Debug, Clone, PartialEq)]
pub enum RunSeries {
    Simulated(SimulatedSeries),
    Measured(MeasuredSeries),
}

impl RunSeries {
    /// The stored channels that reading `channels` needs, by name, sorted and unique.
    #[must_use]
    pub fn needed_for(simulated: bool, channels: &[Channel]) -> Vec<&'static str> {
        let mut names: Vec<&str> = if simulated {
            channels
                .iter()
                .flat_map(|c| c.dependencies())
                .map(|c| c.name())
                .collect()
        } else {
            channels.iter().map(|c| c.name()).collect()
        };
        names.sort_unstable();
        names.dedup();
        names
    }

    /// A channel's samples, computed for a simulation; `None` when the run lacks it (or,
    /// for a series rebuilt from part of storage, when its inputs were not loaded).
    #[must_use]
    pub fn channel(&self, channel: Channel) -> Option<Cow<'_, [f64]>> {
        match self {
            Self::Simulated(s) => s.can_read(channel).then(|| s.channel(channel)),
            Self::Measured(m) => m.channel(channel).map(Cow::Borrowed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_experiment_without_a_wheel_track_has_no_z_u() {
        let stored = BTreeMap::from([
            ("t".to_string(), vec![0.0, 0.1]),
            ("z_s".to_string(), vec![0.5, 0.4]),
        ]);
        let series = RunSeries::Measured(MeasuredSeries::from_stored(stored, 2).unwrap());
        assert_eq!(
            series.channel(Channel::ZS).as_deref(),
            Some(&[0.5, 0.4][..])
        );
        assert!(series.channel(Channel::ZU).is_none());
        assert!(series.channel(Channel::AS).is_none());
    }

    #[test]
    fn an_experiment_whose_channels_disagree_on_length_is_refused() {
        let stored = BTreeMap::from([
            ("t".to_string(), vec![0.0, 0.1, 0.2]),
            ("z_s".to_string(), vec![0.5, 0.4]),
        ]);
        assert!(MeasuredSeries::from_stored(stored, 3).is_err());
    }

    #[test]
    fn an_experiment_loads_exactly_the_channels_asked_for() {
        assert_eq!(
            RunSeries::needed_for(false, &[Channel::ZS, Channel::T]),
            ["t", "z_s"]
        );
        assert_eq!(
            RunSeries::needed_for(true, &[Channel::T]),
            Vec::<&str>::new()
        );
    }
}
