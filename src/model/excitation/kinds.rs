//! The excitation kinds and their fields, as validated types: what drives the road input
//! `z_r(t)` of a run, or how the bench is released for a free-vibration test.
//!
//! Displacements and heights are in metres (positive up, deviations from the static
//! equilibrium unless named a height), times in seconds, frequencies in Hz, shaft speeds
//! in rev/min, phases in degrees. Every kind has a wire name (`kind`, snake case).

use crate::model::road::Road;
use serde::{Deserialize, Serialize};

/// How the bench is raised before a `release`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Lift {
    /// The sprung mass raised by hand with the wheel in static balance under the spring
    /// force, then let go: what the paper's students do, and the default.
    #[default]
    Body,
    /// Both masses raised by the same amount: the literal reading of the paper's "step
    /// excitation of 0.55 m to 0.37 m", the ground dropping by that amount at t = 0. The
    /// tire then starts stretched by the whole lift; a linear tire would pull on the road,
    /// so beyond its static deflection this needs `lift_off` (see
    /// [`check_release_lift`](super::check_release_lift)).
    Bench,
}

/// Direction of frequency change of a chirp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// Frequency rises linearly with time.
    #[default]
    Linear,
    /// Frequency rises exponentially with time (equal time per octave).
    Log,
}

/// An excitation, tagged by `kind` on the wire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Excitation {
    /// No road input: the free response from `initial`.
    None,
    /// Release from rest above equilibrium (the paper's free-vibration test).
    Release(Release),
    /// A road step of `amplitude_m` at `t0_s`.
    Step(Step),
    /// `z_r = amplitude_m·sin(2π·frequency_hz·t + phase_deg)`.
    Harmonic(Harmonic),
    /// An eccentric cam: `z_r = lift_m/2·(1 − cos(2π·rpm/60·lobes·t))`, starting at its lowest point.
    Cam(Cam),
    /// A swept sine from `f_start_hz` at t = 0 to `f_end_hz` at the end of the run.
    Chirp(Chirp),
    /// A 1 − cos bump of `height_m` and `length_m`, crossed at `speed_m_s` from `t0_s`.
    Bump(Bump),
    /// An ISO 8608 random road of class A–H, reproducible for a given `seed`.
    Road(Road),
    /// A tabulated road `z_r_m` at times `t_s`, linearly interpolated, held at the ends.
    Profile(Profile),
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Release {
    /// Height of the sprung-mass marker when held before release [m] (with `rest_height_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_height_m: Option<f64>,
    /// Height at which the bench comes to rest [m]; reported as the channels' `offset_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_height_m: Option<f64>,
    /// Release displacement above equilibrium [m], when heights are not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacement_m: Option<f64>,
    /// `body` (default): the wheel in static balance; `bench`: both masses raised (with
    /// `lift_off` once the lift exceeds the tire's static deflection).
    #[serde(default)]
    pub lift: Lift,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// Step height [m].
    pub amplitude_m: f64,
    /// Step time [s], default 0.
    #[serde(default)]
    pub t0_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Amplitude [m].
    pub amplitude_m: f64,
    /// Frequency [Hz], below the Nyquist frequency of the run.
    pub frequency_hz: f64,
    /// Phase at t = 0 [degrees], default 0.
    #[serde(default)]
    pub phase_deg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Cam {
    /// Shaft speed [rev/min].
    pub rpm: f64,
    /// Peak-to-peak lift of the follower [m].
    pub lift_m: f64,
    /// Lobes per revolution (cycles of z_r per turn), default 1.
    #[serde(default = "one")]
    pub lobes: u32,
}

fn one() -> u32 {
    1
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Chirp {
    /// Amplitude [m].
    pub amplitude_m: f64,
    /// Frequency at t = 0 [Hz].
    pub f_start_hz: f64,
    /// Frequency at the end of the run [Hz].
    pub f_end_hz: f64,
    /// `linear` (default) or `log`.
    #[serde(default)]
    pub sweep: Sweep,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Bump {
    /// Bump height [m].
    pub height_m: f64,
    /// Bump length along the road [m].
    pub length_m: f64,
    /// Travel speed [m/s].
    pub speed_m_s: f64,
    /// Time the wheel reaches the bump [s], default 0.
    #[serde(default)]
    pub t0_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Strictly increasing times [s].
    pub t_s: Vec<f64>,
    /// Road heights at those times [m].
    pub z_r_m: Vec<f64>,
}

/// What a list shows of a road profile: its size and span, not its samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSummary {
    pub points: usize,
    /// From its first time to its last [s].
    pub duration_s: f64,
}

impl Profile {
    #[must_use]
    pub fn summary(&self) -> ProfileSummary {
        ProfileSummary {
            points: self.t_s.len(),
            duration_s: match (self.t_s.first(), self.t_s.last()) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            },
        }
    }
}

impl Excitation {
    /// The wire names of every kind.
    pub const KINDS: [&'static str; 9] = [
        "none", "release", "step", "harmonic", "cam", "chirp", "bump", "road", "profile",
    ];

    /// The wire name of this kind.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Release(_) => "release",
            Self::Step(_) => "step",
            Self::Harmonic(_) => "harmonic",
            Self::Cam(_) => "cam",
            Self::Chirp(_) => "chirp",
            Self::Bump(_) => "bump",
            Self::Road(_) => "road",
            Self::Profile(_) => "profile",
        }
    }
}
