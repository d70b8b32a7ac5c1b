//! Output channels of a run: names, units, and the channels derived from the states.
//!
//! A simulated run stores only the four states; `t` follows from the sample rate, `z_r`
//! from the excitation, and accelerations, suspension travel and dynamic tire force are
//! computed from the states and the road when they are read:
//!
//! - `a_u`, `a_s`: rows 2 and 4 of `A·q + B·z_r + B_dot·ż_r` [m/s²];
//! - `travel = z_s − z_u` [m] (positive when the suspension extends);
//! - `tire_force = k_t·(z_r − z_u) + c_t·(ż_r − v_u)` [N], the dynamic part, positive in
//!   compression.
//!
//! - `contact`: 1 while the tire touches the road, 0 in flight (always 1 unless the run
//!   models lift-off).
//!
//! Runs with nonlinear terms ([`Terms`]) compute the accelerations, the tire force and
//! `contact` with the same force law the integrator used ([`ForceLaw`]); with
//! every term off it is the linear model's.
//!
//! `ż_r` is the road velocity the engine integrated: for the held input, the slope over
//! the step that starts at sample k (the last step's at the last sample); for a smooth
//! road the adaptive integrator evaluated ([`super::smooth_road`]), its exact velocity.

use super::force::ForceLaw;
use super::params::Params;
use super::terms::Terms;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// One named output channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Time [s].
    T,
    /// Road displacement [m].
    ZR,
    /// Unsprung displacement [m].
    ZU,
    /// Sprung displacement [m].
    ZS,
    /// Unsprung velocity [m/s].
    VU,
    /// Sprung velocity [m/s].
    VS,
    /// Unsprung acceleration [m/s²].
    AU,
    /// Sprung acceleration [m/s²].
    AS,
    /// Suspension travel z_s − z_u [m].
    Travel,
    /// Dynamic tire force [N].
    TireForce,
    /// Tire on the road (1) or in flight (0) [-].
    Contact,
}

impl Channel {
    /// Every channel of a linear simulated run, in output order.
    pub const ALL: [Self; 10] = [
        Self::T,
        Self::ZR,
        Self::ZU,
        Self::ZS,
        Self::VU,
        Self::VS,
        Self::AU,
        Self::AS,
        Self::Travel,
        Self::TireForce,
    ];

    /// Every channel there is: [`Self::ALL`] and `contact`.
    pub const EVERY: [Self; 11] = {
        let mut every = [Self::Contact; 11];
        let mut i = 0;
        while i < Self::ALL.len() {
            every[i] = Self::ALL[i];
            i += 1;
        }
        every
    };

    /// The channels a run offers: [`Self::ALL`], plus `contact` when it models lift-off.
    #[must_use]
    pub fn of_run(terms: &Terms) -> &'static [Self] {
        if terms.lift_off {
            &Self::EVERY
        } else {
            &Self::ALL
        }
    }

    /// The wire name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::T => "t",
            Self::ZR => "z_r",
            Self::ZU => "z_u",
            Self::ZS => "z_s",
            Self::VU => "v_u",
            Self::VS => "v_s",
            Self::AU => "a_u",
            Self::AS => "a_s",
            Self::Travel => "travel",
            Self::TireForce => "tire_force",
            Self::Contact => "contact",
        }
    }

    /// What the channel measures, in words, for axis labels.
    #[must_use]
    pub fn quantity(self) -> &'static str {
        match self {
            Self::T => "time",
            Self::ZR => "road displacement",
            Self::ZU => "unsprung displacement",
            Self::ZS => "sprung displacement",
            Self::VU => "unsprung velocity",
            Self::VS => "sprung velocity",
            Self::AU => "unsprung acceleration",
            Self::AS => "sprung acceleration",
            Self::Travel => "suspension travel",
            Self::TireForce => "dynamic tire force",
            Self::Contact => "tire contact",
        }
    }

    /// An axis label: quantity, symbol and unit, e.g. `sprung displacement z_s [m]`.
    #[must_use]
    pub fn axis_label(self) -> String {
        format!("{} {} [{}]", self.quantity(), self.name(), self.unit())
    }

    /// SI unit of the channel.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::T => "s",
            Self::ZR | Self::ZU | Self::ZS | Self::Travel => "m",
            Self::VU | Self::VS => "m/s",
            Self::AU | Self::AS => "m/s^2",
            Self::TireForce => "N",
            Self::Contact => "1",
        }
    }

    /// The channel with this wire name.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        Self::EVERY.into_iter().find(|c| c.name() == name)
    }

    /// The sampled channels (states and road) this channel is computed from.
    #[must_use]
    pub fn dependencies(self) -> &'static [Self] {
        match self {
            Self::T => &[],
            Self::ZR => &[Self::ZR],
            Self::ZU => &[Self::ZU],
            Self::ZS => &[Self::ZS],
            Self::VU => &[Self::VU],
            Self::VS => &[Self::VS],
            Self::Travel => &[Self::ZS, Self::ZU],
            Self::AS => &[Self::ZU, Self::ZS, Self::VU, Self::VS],
            Self::AU | Self::TireForce | Self::Contact => {
                &[Self::ZR, Self::ZU, Self::ZS, Self::VU, Self::VS]
            }
        }
    }

    /// Whether `offset_m` applies: an absolute displacement of a mass or of the road.
    #[must_use]
    pub fn is_position(self) -> bool {
        matches!(self, Self::ZR | Self::ZU | Self::ZS)
    }
}

/// The stored part of a simulated run: the road input and the states on the run's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedSeries {
    pub z_r: Vec<f64>,
    pub z_u: Vec<f64>,
    pub v_u: Vec<f64>,
    pub z_s: Vec<f64>,
    pub v_s: Vec<f64>,
    /// Road velocity the engine integrated, when it is not the slope of the held `z_r`
    /// (the smooth roads of the adaptive integrator); empty otherwise [m/s].
    pub z_r_dot: Vec<f64>,
    pub params: Params,
    /// The nonlinear terms the run was simulated with ([`Terms::NONE`] for linear runs).
    pub terms: Terms,
    pub sample_rate_hz: f64,
    /// Samples per channel.
    pub n_samples: usize,
    /// The index in its run of the first sample held: 0 for a whole run, the window's
    /// start for part of one (sample k is at t = (first_sample + k) / sample_rate_hz).
    pub first_sample: usize,
}

impl SimulatedSeries {
    /// Channels kept in storage: the states. (`z_r` is regenerated from the excitation.)
    pub const STORED: [Channel; 4] = [Channel::ZU, Channel::VU, Channel::ZS, Channel::VS];

    /// Sample buffers an engine allocates for one run: the road, its velocity and the four
    /// states (what a [`super::budget::Meter`] is charged before a simulation).
    pub const BUFFERS: usize = 6;

    /// A series for `z_r` with all states zero.
    #[must_use]
    pub fn zeroed(z_r: Vec<f64>, params: Params, sample_rate_hz: f64) -> Self {
        let n = z_r.len();
        Self {
            z_r,
            z_u: vec![0.0; n],
            v_u: vec![0.0; n],
            z_s: vec![0.0; n],
            v_s: vec![0.0; n],
            z_r_dot: Vec::new(),
            params,
            terms: Terms::NONE,
            sample_rate_hz,
            n_samples: n,
            first_sample: 0,
        }
    }

    /// Rebuilds a series from stored channels. Channels not given are left empty, so only
    /// channels whose [`Channel::dependencies`] were given may be read from it
    /// ([`Self::can_read`]).
    ///
    /// # Errors
    /// When a given channel does not hold `n_samples` values (storage that does not
    /// match its run): the series is refused rather than read out of bounds.
    pub fn from_stored(
        mut stored: std::collections::BTreeMap<String, Vec<f64>>,
        n_samples: usize,
        params: Params,
        sample_rate_hz: f64,
    ) -> Result<Self, InconsistentSeries> {
        check_lengths(&stored, n_samples)?;
        let mut take = |c: Channel| stored.remove(c.name()).unwrap_or_default();
        Ok(Self {
            z_r: take(Channel::ZR),
            z_u: take(Channel::ZU),
            v_u: take(Channel::VU),
            z_s: take(Channel::ZS),
            v_s: take(Channel::VS),
            z_r_dot: Vec::new(),
            params,
            terms: Terms::NONE,
            sample_rate_hz,
            n_samples,
            first_sample: 0,
        })
    }

    /// Whether `channel` can be read: every channel it is computed from holds
    /// [`Self::len`] values (a series rebuilt from part of storage lacks the others).
    #[must_use]
    pub fn can_read(&self, channel: Channel) -> bool {
        channel
            .dependencies()
            .iter()
            .all(|d| self.stored(*d).is_some_and(|v| v.len() == self.n_samples))
    }

    /// The same series, read with the force law of `terms`.
    #[must_use]
    pub fn with_terms(self, terms: Terms) -> Self {
        Self { terms, ..self }
    }

    /// The same series with the road velocity its engine integrated (see
    /// [`SimulatedSeries::z_r_dot`]).
    #[must_use]
    pub fn with_road_velocity(self, z_r_dot: Vec<f64>) -> Self {
        Self { z_r_dot, ..self }
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.n_samples
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.n_samples == 0
    }

    /// The slice of a channel held as samples (the states and the road).
    #[must_use]
    pub fn stored(&self, channel: Channel) -> Option<&[f64]> {
        Some(match channel {
            Channel::ZR => &self.z_r,
            Channel::ZU => &self.z_u,
            Channel::VU => &self.v_u,
            Channel::ZS => &self.z_s,
            Channel::VS => &self.v_s,
            _ => return None,
        })
    }

    fn road_velocity(&self) -> Vec<f64> {
        let n = self.len();
        if self.z_r_dot.len() == n {
            return self.z_r_dot.clone();
        }
        if self.z_r.len() != n {
            // Not loaded: only channels that do not depend on the road are being read.
            return vec![0.0; n];
        }
        held_road_slope(&self.z_r, self.sample_rate_hz)
    }

    /// The same series, as the part of its run from the run's sample `first_sample` on
    /// (its road velocity, if derived, given with [`Self::with_road_velocity`]: the last
    /// sample's slope needs the sample after it).
    #[must_use]
    pub fn starting_at(self, first_sample: usize) -> Self {
        Self {
            first_sample,
            ..self
        }
    }

    /// Any channel, computed from the stored ones when it is not stored.
    #[must_use]
    pub fn channel(&self, channel: Channel) -> Cow<'_, [f64]> {
        if let Some(s) = self.stored(channel) {
            return Cow::Borrowed(s);
        }
        let p = self.params;
        let n = self.len();
        let derived: Vec<f64> = match channel {
            Channel::T => {
                let first = self.first_sample;
                (first..first + n)
                    .map(|k| k as f64 / self.sample_rate_hz)
                    .collect()
            }
            Channel::Travel => self.z_s.iter().zip(&self.z_u).map(|(s, u)| s - u).collect(),
            Channel::AS | Channel::AU | Channel::TireForce | Channel::Contact => {
                let zr_dot = self.road_velocity();
                let z_r = |k: usize| self.z_r.get(k).copied().unwrap_or(0.0);
                let zr_dot = |k: usize| zr_dot.get(k).copied().unwrap_or(0.0);
                let law = ForceLaw::new(&p, &self.terms);
                // Zipped, never indexed: a series missing a state yields fewer values
                // (callers check `can_read` first), never a panic.
                let states = self.z_u.iter().zip(&self.v_u).zip(&self.z_s).zip(&self.v_s);
                states
                    .take(n)
                    .enumerate()
                    .map(|(k, (((z_u, v_u), z_s), v_s))| {
                        let q = [*z_u, *v_u, *z_s, *v_s];
                        let e = law.evaluate(&q, z_r(k), zr_dot(k));
                        match channel {
                            Channel::AS => e.a_s,
                            Channel::AU => e.a_u,
                            Channel::TireForce => e.tire_force,
                            _ => f64::from(u8::from(e.contact)),
                        }
                    })
                    .collect()
            }
            Channel::ZR | Channel::ZU | Channel::VU | Channel::ZS | Channel::VS => {
                unreachable!("stored channels returned above")
            }
        };
        Cow::Owned(derived)
    }
}

/// Stored channels whose lengths do not match their run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("channel {channel} holds {found} values, its run {expected}")]
pub struct InconsistentSeries {
    pub channel: String,
    pub expected: usize,
    pub found: usize,
}

/// Checks that every channel of `stored` holds `n_samples` values.
///
/// # Errors
/// The first channel that does not.
pub fn check_lengths(
    stored: &std::collections::BTreeMap<String, Vec<f64>>,
    n_samples: usize,
) -> Result<(), InconsistentSeries> {
    match stored.iter().find(|(_, v)| v.len() != n_samples) {
        Some((name, v)) => Err(InconsistentSeries {
            channel: name.clone(),
            expected: n_samples,
            found: v.len(),
        }),
        None => Ok(()),
    }
}

/// The road velocity a held road sampled at `fs` [Hz] implies [m/s]: each sample the
/// slope to the next, the last the slope from the one before (what the exact engine
/// integrates between samples).
#[must_use]
pub fn held_road_slope(z_r: &[f64], fs: f64) -> Vec<f64> {
    let n = z_r.len();
    (0..n)
        .map(|k| match n {
            0 | 1 => 0.0,
            _ if k + 1 < n => (z_r[k + 1] - z_r[k]) * fs,
            _ => (z_r[k] - z_r[k - 1]) * fs,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_channel_of_another_length_than_its_run_is_refused() {
        let stored = std::collections::BTreeMap::from([
            ("z_u".to_string(), vec![0.0; 5]),
            ("z_s".to_string(), vec![0.0; 3]),
        ]);
        let err = SimulatedSeries::from_stored(stored, 5, Params::TABLE1, 10.0).unwrap_err();
        assert_eq!(
            (err.channel.as_str(), err.expected, err.found),
            ("z_s", 5, 3)
        );
    }

    #[test]
    fn a_partial_series_reads_only_what_it_has_and_never_panics() {
        let stored = std::collections::BTreeMap::from([("z_s".to_string(), vec![0.1; 4])]);
        let s = SimulatedSeries::from_stored(stored, 4, Params::TABLE1, 10.0).unwrap();
        assert!(s.can_read(Channel::ZS) && s.can_read(Channel::T));
        assert!(!s.can_read(Channel::AS) && !s.can_read(Channel::Travel));
        // Read anyway, a channel whose inputs are missing is short, not a panic.
        assert!(s.channel(Channel::AS).len() < 4);
    }

    #[test]
    fn every_channel_name_round_trips() {
        for c in Channel::EVERY {
            assert_eq!(Channel::parse(c.name()), Some(c));
        }
        assert_eq!(Channel::parse("y"), None);
    }

    #[test]
    fn every_channel_can_be_read_from_its_dependencies_alone() {
        let n = 5;
        let full = SimulatedSeries {
            z_r: vec![0.1; n],
            z_u: vec![0.2; n],
            v_u: vec![0.3; n],
            z_s: vec![0.4; n],
            v_s: vec![0.5; n],
            z_r_dot: Vec::new(),
            params: Params {
                c_t: 1.0,
                ..Params::TABLE1
            },
            terms: Terms {
                f_c_s: 0.5,
                lift_off: true,
                ..Terms::NONE
            },
            sample_rate_hz: 10.0,
            n_samples: n,
            first_sample: 0,
        };
        for c in Channel::EVERY {
            let stored = c
                .dependencies()
                .iter()
                .map(|d| (d.name().to_string(), full.stored(*d).unwrap().to_vec()))
                .collect();
            let partial = SimulatedSeries::from_stored(stored, n, full.params, 10.0)
                .unwrap()
                .with_terms(full.terms);
            assert!(partial.can_read(c), "{}", c.name());
            assert_eq!(partial.channel(c), full.channel(c), "{}", c.name());
        }
    }
}
