//! Road excitations `z_r(t)` and the free-vibration release, with their validation.
//!
//! Every excitation is sampled on the run's grid `t_k = k / sample_rate_hz`; the engine holds
//! the samples linearly in between (first-order hold). Displacements are in metres, positive
//! up, deviations from the static equilibrium of the bench.

use super::oscillator::add_sine;
use super::params::Params;
use super::road::{RoadClass, road_profile};
use super::validation::{Checker, ValidationError};
use super::{STATES, V_S, V_U, Z_S, Z_U};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest displacement any excitation may ask for [m].
pub const MAX_DISPLACEMENT_M: f64 = 10.0;
/// Most points a tabulated `profile` may carry.
pub const MAX_PROFILE_POINTS: usize = 1_000_000;

/// How the bench is raised before a `release`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Lift {
    /// Both masses raised by the same amount: the paper's "step excitation of 0.55 m to
    /// 0.37 m", i.e. the ground drops by that amount at t = 0.
    #[default]
    Bench,
    /// The sprung mass raised with the wheel in static balance under the spring force.
    Body,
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

/// Initial state of the model, deviations from equilibrium [m, m/s]. Absent fields are 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Sprung displacement z_s [m].
    pub z_s: f64,
    /// Unsprung displacement z_u [m].
    pub z_u: f64,
    /// Sprung velocity v_s [m/s].
    pub v_s: f64,
    /// Unsprung velocity v_u [m/s].
    pub v_u: f64,
}

impl Initial {
    /// The state vector `[z_u, v_u, z_s, v_s]`.
    #[must_use]
    pub fn state(&self) -> [f64; STATES] {
        let mut q = [0.0; STATES];
        q[Z_U] = self.z_u;
        q[V_U] = self.v_u;
        q[Z_S] = self.z_s;
        q[V_S] = self.v_s;
        q
    }

    pub(crate) fn check_into(&self, prefix: &str, check: &mut Checker) {
        for (name, value) in [("z_s", self.z_s), ("z_u", self.z_u)] {
            check.within(
                &format!("{prefix}/{name}"),
                value,
                -MAX_DISPLACEMENT_M,
                MAX_DISPLACEMENT_M,
            );
        }
        for (name, value) in [("v_s", self.v_s), ("v_u", self.v_u)] {
            check.within(&format!("{prefix}/{name}"), value, -1e3, 1e3);
        }
    }
}

/// An excitation, tagged by `kind` on the wire.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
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
    /// `bench` (default): both masses raised; `body`: the wheel in static balance.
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

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// ISO 8608 class, `A` (very good) to `H` (very poor).
    pub class: RoadClass,
    /// Travel speed over the (scaled) road [m/s].
    pub speed_m_s: f64,
    /// Seed of the random phases; the same seed gives the same road.
    pub seed: u64,
    /// Geometric scale of the road: 1 for a full-size road, 0.1 for the 1:10 bench
    /// (lengths and heights scaled alike). Default 1.
    #[serde(default = "unit_scale")]
    pub length_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Strictly increasing times [s].
    pub t_s: Vec<f64>,
    /// Road heights at those times [m].
    pub z_r_m: Vec<f64>,
}

/// What an excitation needs to know about the run it drives.
#[derive(Debug, Clone, Copy)]
pub struct Grid {
    /// Number of samples, t_k = k / sample_rate_hz for k = 0..n.
    pub n_samples: usize,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
}

impl Grid {
    /// Duration from the first to the last sample [s].
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        (self.n_samples.saturating_sub(1)) as f64 / self.sample_rate_hz
    }

    fn nyquist_hz(&self) -> f64 {
        self.sample_rate_hz / 2.0
    }
}

fn parse_variant<T: DeserializeOwned>(
    value: serde_json::Value,
    pointer: &str,
) -> Result<T, ValidationError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let inner = crate::wire::pointer_of(e.path());
        ValidationError::single(format!("{pointer}{inner}"), e.into_inner().to_string())
    })
}

impl Excitation {
    /// Reads an excitation object, reporting errors with pointers under `pointer`.
    ///
    /// # Errors
    /// Unknown `kind`, unknown or mistyped fields.
    pub fn from_json(value: serde_json::Value, pointer: &str) -> Result<Self, ValidationError> {
        let serde_json::Value::Object(mut map) = value else {
            return Err(ValidationError::single(
                pointer,
                "must be an object with a `kind`",
            ));
        };
        let kind = match map.remove("kind") {
            Some(serde_json::Value::String(kind)) => kind,
            Some(_) => {
                return Err(ValidationError::single(
                    format!("{pointer}/kind"),
                    "must be a string",
                ));
            }
            None => {
                return Err(ValidationError::single(
                    format!("{pointer}/kind"),
                    format!("is required, one of: {}", Self::KINDS.join(", ")),
                ));
            }
        };
        let rest = serde_json::Value::Object(map);
        Ok(match kind.as_str() {
            "none" => {
                let _: Empty = parse_variant(rest, pointer)?;
                Self::None
            }
            "release" => Self::Release(parse_variant(rest, pointer)?),
            "step" => Self::Step(parse_variant(rest, pointer)?),
            "harmonic" => Self::Harmonic(parse_variant(rest, pointer)?),
            "cam" => Self::Cam(parse_variant(rest, pointer)?),
            "chirp" => Self::Chirp(parse_variant(rest, pointer)?),
            "bump" => Self::Bump(parse_variant(rest, pointer)?),
            "road" => Self::Road(parse_variant(rest, pointer)?),
            "profile" => Self::Profile(parse_variant(rest, pointer)?),
            other => {
                return Err(ValidationError::single(
                    format!("{pointer}/kind"),
                    format!(
                        "unknown kind `{other}`, expected one of: {}",
                        Self::KINDS.join(", ")
                    ),
                ));
            }
        })
    }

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

    /// Adds this excitation's field errors for a run on `grid` to an ongoing check.
    pub fn check_into(&self, pointer: &str, grid: &Grid, check: &mut Checker) {
        let at = |field: &str| format!("{pointer}/{field}");
        let displacement = |check: &mut Checker, field: &str, v: f64| {
            check.within(&at(field), v, -MAX_DISPLACEMENT_M, MAX_DISPLACEMENT_M);
        };
        let below_nyquist = |check: &mut Checker, field: &str, f: f64| {
            if f.is_finite() && f > 0.0 && f >= grid.nyquist_hz() {
                check.push(
                    at(field),
                    format!(
                        "{f} Hz is at or above the Nyquist frequency {} Hz of the run: raise sample_rate_hz",
                        grid.nyquist_hz()
                    ),
                );
            } else {
                check.positive(&at(field), f);
            }
        };
        match self {
            Self::None => {}
            Self::Release(r) => match (r.from_height_m, r.rest_height_m, r.displacement_m) {
                (Some(from), Some(rest), None) => {
                    displacement(check, "from_height_m", from);
                    displacement(check, "rest_height_m", rest);
                }
                (None, None, Some(d)) => displacement(check, "displacement_m", d),
                (_, _, Some(_)) => check.push(
                    at("displacement_m"),
                    "give either displacement_m or both from_height_m and rest_height_m, not both",
                ),
                (Some(_), None, None) => {
                    check.push(at("rest_height_m"), "is required with from_height_m")
                }
                (None, Some(_), None) => {
                    check.push(at("from_height_m"), "is required with rest_height_m")
                }
                (None, None, None) => check.push(
                    at("from_height_m"),
                    "give from_height_m and rest_height_m (e.g. 0.55 and 0.37), or displacement_m",
                ),
            },
            Self::Step(s) => {
                displacement(check, "amplitude_m", s.amplitude_m);
                check.within(&at("t0_s"), s.t0_s, 0.0, f64::MAX);
            }
            Self::Harmonic(h) => {
                displacement(check, "amplitude_m", h.amplitude_m);
                below_nyquist(check, "frequency_hz", h.frequency_hz);
                check.finite(&at("phase_deg"), h.phase_deg);
            }
            Self::Cam(c) => {
                check.within(&at("rpm"), c.rpm, f64::MIN_POSITIVE, 1e5);
                displacement(check, "lift_m", c.lift_m);
                if !(1..=64).contains(&c.lobes) {
                    check.push(at("lobes"), format!("must be 1 to 64, got {}", c.lobes));
                } else if c.rpm.is_finite() {
                    below_nyquist(check, "rpm", c.rpm / 60.0 * f64::from(c.lobes));
                }
            }
            Self::Chirp(c) => {
                displacement(check, "amplitude_m", c.amplitude_m);
                below_nyquist(check, "f_start_hz", c.f_start_hz);
                below_nyquist(check, "f_end_hz", c.f_end_hz);
            }
            Self::Bump(b) => {
                displacement(check, "height_m", b.height_m);
                check.within(&at("length_m"), b.length_m, 1e-6, 1e6);
                check.within(&at("speed_m_s"), b.speed_m_s, 1e-6, 1e4);
                check.within(&at("t0_s"), b.t0_s, 0.0, f64::MAX);
            }
            Self::Road(r) => {
                check.within(&at("speed_m_s"), r.speed_m_s, 1e-3, 1e3);
                check.within(&at("length_scale"), r.length_scale, 1e-3, 1e3);
            }
            Self::Profile(p) => check_profile(p, pointer, check),
        }
    }

    /// Static rest height to add to displacement channels for absolute plots [m], if any.
    #[must_use]
    pub fn offset_m(&self) -> Option<f64> {
        match self {
            Self::Release(r) => r.rest_height_m,
            _ => None,
        }
    }

    /// The initial state this excitation imposes, or `None` to use the request's `initial`.
    #[must_use]
    pub fn initial_state(&self, p: &Params) -> Option<[f64; STATES]> {
        let Self::Release(r) = self else {
            return None;
        };
        let d = r
            .displacement_m
            .or_else(|| Some(r.from_height_m? - r.rest_height_m?))?;
        let mut q = [0.0; STATES];
        q[Z_S] = d;
        q[Z_U] = match r.lift {
            Lift::Bench => d,
            // Wheel balance: k_t·z_u = k_s·(z_s − z_u).
            Lift::Body => p.k_s * d / (p.k_s + p.k_t),
        };
        Some(q)
    }

    /// Samples z_r on `grid` [m].
    #[must_use]
    pub fn sample(&self, grid: &Grid) -> Vec<f64> {
        let n = grid.n_samples;
        let fs = grid.sample_rate_hz;
        let time = |k: usize| k as f64 / fs;
        match self {
            Self::None | Self::Release(_) => vec![0.0; n],
            Self::Step(s) => (0..n)
                .map(|k| {
                    if time(k) >= s.t0_s {
                        s.amplitude_m
                    } else {
                        0.0
                    }
                })
                .collect(),
            Self::Harmonic(h) => {
                let mut out = vec![0.0; n];
                add_sine(
                    &mut out,
                    h.amplitude_m,
                    2.0 * PI * h.frequency_hz / fs,
                    h.phase_deg.to_radians(),
                );
                out
            }
            Self::Cam(c) => {
                let half = c.lift_m / 2.0;
                let mut out = vec![half; n];
                let omega = 2.0 * PI * c.rpm / 60.0 * f64::from(c.lobes);
                // −cos(x) = sin(x − π/2).
                add_sine(&mut out, half, omega / fs, -PI / 2.0);
                out
            }
            Self::Chirp(c) => {
                let span = grid.duration_s().max(f64::MIN_POSITIVE);
                (0..n)
                    .map(|k| c.amplitude_m * c.phase(time(k), span).0.sin())
                    .collect()
            }
            Self::Bump(b) => (0..n)
                .map(|k| {
                    let x = (time(k) - b.t0_s) * b.speed_m_s;
                    if (0.0..=b.length_m).contains(&x) {
                        b.height_m / 2.0 * (1.0 - (2.0 * PI * x / b.length_m).cos())
                    } else {
                        0.0
                    }
                })
                .collect(),
            Self::Road(r) => road_profile(r, grid),
            Self::Profile(p) => interpolate_profile(p, grid),
        }
    }
}

/// An object that must carry no fields (the `none` kind).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Empty {}

impl Chirp {
    /// Phase [rad] and its rate, the angular frequency [rad/s], at `t` [s] of a sweep
    /// lasting `span` [s].
    #[must_use]
    pub fn phase(&self, t: f64, span: f64) -> (f64, f64) {
        let (f0, f1) = (self.f_start_hz, self.f_end_hz);
        match self.sweep {
            Sweep::Linear => {
                let rate = (f1 - f0) / span;
                (
                    2.0 * PI * t * (f0 + rate * t / 2.0),
                    2.0 * PI * (f0 + rate * t),
                )
            }
            Sweep::Log => {
                let ratio_ln = (f1 / f0).ln();
                if ratio_ln.abs() < 1e-12 {
                    (2.0 * PI * f0 * t, 2.0 * PI * f0)
                } else {
                    let growth = (t / span * ratio_ln).exp();
                    (
                        2.0 * PI * f0 * span / ratio_ln * (growth - 1.0),
                        2.0 * PI * f0 * growth,
                    )
                }
            }
        }
    }
}

fn check_profile(p: &Profile, pointer: &str, check: &mut Checker) {
    if p.t_s.len() != p.z_r_m.len() {
        check.push(
            format!("{pointer}/z_r_m"),
            format!(
                "has {} values but t_s has {}: they must pair up",
                p.z_r_m.len(),
                p.t_s.len()
            ),
        );
        return;
    }
    if p.t_s.len() < 2 || p.t_s.len() > MAX_PROFILE_POINTS {
        check.push(
            format!("{pointer}/t_s"),
            format!(
                "must have 2 to {MAX_PROFILE_POINTS} points, got {}",
                p.t_s.len()
            ),
        );
        return;
    }
    for (i, (&t, &z)) in p.t_s.iter().zip(&p.z_r_m).enumerate() {
        if !t.is_finite() || (i > 0 && t <= p.t_s[i - 1]) {
            check.push(
                format!("{pointer}/t_s/{i}"),
                "times must be finite and strictly increasing",
            );
            return;
        }
        if !(z.is_finite() && z.abs() <= MAX_DISPLACEMENT_M) {
            check.push(
                format!("{pointer}/z_r_m/{i}"),
                format!("must be a finite height within ±{MAX_DISPLACEMENT_M} m, got {z}"),
            );
            return;
        }
    }
}

fn interpolate_profile(p: &Profile, grid: &Grid) -> Vec<f64> {
    let mut seg = 0;
    (0..grid.n_samples)
        .map(|k| {
            let t = k as f64 / grid.sample_rate_hz;
            let last = p.t_s.len() - 1;
            if t <= p.t_s[0] {
                return p.z_r_m[0];
            }
            if t >= p.t_s[last] {
                return p.z_r_m[last];
            }
            while p.t_s[seg + 1] < t {
                seg += 1;
            }
            let (t0, t1) = (p.t_s[seg], p.t_s[seg + 1]);
            let w = (t - t0) / (t1 - t0);
            p.z_r_m[seg] + w * (p.z_r_m[seg + 1] - p.z_r_m[seg])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn grid() -> Grid {
        Grid {
            n_samples: 1001,
            sample_rate_hz: 100.0,
        }
    }

    #[test]
    fn unknown_field_inside_excitation_points_at_it() {
        let err = Excitation::from_json(
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.0, "freq": 3}),
            "/excitation",
        )
        .unwrap_err();
        assert!(err.errors[0].message.contains("freq"), "{err}");
        assert_eq!(err.pointer(), "/excitation/freq");
    }

    #[test]
    fn mistyped_field_inside_excitation_points_at_the_field() {
        let err = Excitation::from_json(
            json!({"kind": "harmonic", "amplitude_m": "big", "frequency_hz": 2.0}),
            "/excitation",
        )
        .unwrap_err();
        assert_eq!(err.pointer(), "/excitation/amplitude_m");
    }

    #[test]
    fn unknown_kind_is_rejected_at_kind() {
        let err = Excitation::from_json(json!({"kind": "earthquake"}), "/excitation").unwrap_err();
        assert_eq!(err.pointer(), "/excitation/kind");
    }

    #[test]
    fn harmonic_at_nyquist_is_rejected() {
        let e = Excitation::Harmonic(Harmonic {
            amplitude_m: 0.01,
            frequency_hz: 50.0,
            phase_deg: 0.0,
        });
        let mut check = Checker::new();
        e.check_into("/excitation", &grid(), &mut check);
        let err = check.finish(()).unwrap_err();
        assert_eq!(err.pointer(), "/excitation/frequency_hz");
    }

    #[test]
    fn release_heights_give_the_paper_displacement_for_both_lifts() {
        let bench = Excitation::from_json(
            json!({"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37}),
            "",
        )
        .unwrap();
        let q = bench.initial_state(&Params::TABLE1).unwrap();
        assert!((q[Z_S] - 0.18).abs() < 1e-12 && (q[Z_U] - 0.18).abs() < 1e-12);
        assert_eq!(bench.offset_m(), Some(0.37));
        let body = Excitation::from_json(
            json!({"kind": "release", "displacement_m": 0.18, "lift": "body"}),
            "",
        )
        .unwrap();
        let q = body.initial_state(&Params::TABLE1).unwrap();
        // z_u(0) = k_s·0.18/(k_s + k_t) = 3.53 mm for Table 1.
        assert!((q[Z_U] - 0.003_529_411_764_705_883).abs() < 1e-15);
        assert_eq!(body.offset_m(), None);
    }

    #[test]
    fn cam_starts_at_rest_and_reaches_full_lift_half_a_cycle_later() {
        let e = Excitation::Cam(Cam {
            rpm: 60.0,
            lift_m: 0.02,
            lobes: 2,
        });
        let z = e.sample(&grid());
        assert!(z[0].abs() < 1e-15);
        // 2 Hz: half a cycle is 0.25 s = sample 25.
        assert!((z[25] - 0.02).abs() < 1e-15);
    }

    #[test]
    fn log_chirp_ends_at_its_end_frequency() {
        let c = Chirp {
            amplitude_m: 1.0,
            f_start_hz: 1.0,
            f_end_hz: 8.0,
            sweep: Sweep::Log,
        };
        let span = 10.0;
        let dt = 1e-6;
        let f_end = (c.phase(span, span).0 - c.phase(span - dt, span).0) / dt / 2.0 / PI;
        assert!((f_end - 8.0).abs() < 1e-3, "{f_end}");
    }

    #[test]
    fn profile_interpolates_and_holds_its_ends() {
        let e = Excitation::Profile(Profile {
            t_s: vec![1.0, 2.0],
            z_r_m: vec![0.0, 0.1],
        });
        let z = e.sample(&grid());
        assert_eq!(z[0], 0.0);
        assert!((z[150] - 0.05).abs() < 1e-15);
        assert_eq!(z[1000], 0.1);
    }

    #[test]
    fn bump_is_zero_outside_and_peaks_at_its_middle() {
        let e = Excitation::Bump(Bump {
            height_m: 0.05,
            length_m: 1.0,
            speed_m_s: 2.0,
            t0_s: 1.0,
        });
        let z = e.sample(&grid());
        assert_eq!(z[99], 0.0);
        assert!((z[125] - 0.05).abs() < 1e-15);
        assert_eq!(z[151], 0.0);
    }
}
