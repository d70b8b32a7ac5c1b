//! A simulation request: what the lab scripts and the web form send, and its validation.
//!
//! The time grid is `t_k = k / sample_rate_hz` for `k = 0 ..= round(duration_s·sample_rate_hz)`,
//! both ends included (10 s at 1 kHz is 10 001 samples).

use super::STATES;
use super::excitation::{Excitation, Initial};
use super::grid::Grid;
use super::params::Params;
use super::terms::Terms;
use super::validation::Checker;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Default cap on samples per run.
pub const DEFAULT_MAX_SAMPLES: usize = 2_000_000;
/// Longest run name, in characters.
pub const MAX_NAME_CHARS: usize = 200;
/// Longest notes, in characters.
pub const MAX_NOTES_CHARS: usize = 20_000;
/// Most tags per run.
pub const MAX_TAGS: usize = 32;
/// Longest tag key or value, in characters.
pub const MAX_TAG_CHARS: usize = 100;

/// Who a run is and how to find it: name, tags and notes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMeta {
    pub name: String,
    pub tags: BTreeMap<String, String>,
    pub notes: Option<String>,
}

impl RunMeta {
    /// Checks lengths and counts; `name` falls back to `default_name`.
    pub fn checked(
        name: Option<String>,
        default_name: &str,
        tags: BTreeMap<String, String>,
        notes: Option<String>,
        check: &mut Checker,
    ) -> Self {
        let name = name.unwrap_or_else(|| default_name.to_string());
        if name.trim().is_empty() || name.chars().count() > MAX_NAME_CHARS {
            check.push("/name", format!("must be 1 to {MAX_NAME_CHARS} characters"));
        }
        if let Some(notes) = &notes
            && notes.chars().count() > MAX_NOTES_CHARS
        {
            check.push(
                "/notes",
                format!("must be at most {MAX_NOTES_CHARS} characters"),
            );
        }
        if tags.len() > MAX_TAGS {
            check.push("/tags", format!("at most {MAX_TAGS} tags"));
        }
        for (key, value) in &tags {
            let pointer = format!("/tags/{}", key.replace('~', "~0").replace('/', "~1"));
            if key.is_empty() || key.chars().count() > MAX_TAG_CHARS || key.contains(':') {
                check.push(
                    pointer,
                    format!("tag keys must be 1 to {MAX_TAG_CHARS} characters without ':'"),
                );
            } else if value.chars().count() > MAX_TAG_CHARS {
                check.push(
                    pointer,
                    format!("tag values must be at most {MAX_TAG_CHARS} characters"),
                );
            }
        }
        Self { name, tags, notes }
    }
}

/// A validated simulation: everything the engine needs, nothing it must re-check.
///
/// `E` is how the excitation is held: whole ([`Excitation`], what the engine runs), or
/// as a reader of stored runs has it (a list leaves a long profile's samples in storage).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimSpec<E = Excitation> {
    pub params: Params,
    pub excitation: E,
    /// Initial state `[z_u, v_u, z_s, v_s]` [m, m/s].
    pub initial: [f64; STATES],
    pub duration_s: f64,
    pub sample_rate_hz: f64,
    pub n_samples: usize,
}

impl<E> SimSpec<E> {
    #[must_use]
    pub fn grid(&self) -> Grid {
        Grid {
            n_samples: self.n_samples,
            sample_rate_hz: self.sample_rate_hz,
        }
    }

    /// Step between samples [s].
    #[must_use]
    pub fn step_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// The same spec with its excitation changed by `f` (`None` when `f` gives none).
    pub fn try_map<F>(self, f: impl FnOnce(E) -> Option<F>) -> Option<SimSpec<F>> {
        Some(SimSpec {
            params: self.params,
            excitation: f(self.excitation)?,
            initial: self.initial,
            duration_s: self.duration_s,
            sample_rate_hz: self.sample_rate_hz,
            n_samples: self.n_samples,
        })
    }
}

/// A validated request: the run's metadata and its spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub meta: RunMeta,
    pub spec: SimSpec,
    /// The initial state as given (`None` when the excitation sets it).
    pub initial_input: Option<Initial>,
    /// The nonlinear terms ([`Terms::NONE`] for the exact linear engine).
    pub terms: Terms,
}

/// Number of samples of a grid, or `None` when it is not finite or too large.
#[must_use]
pub fn sample_count(duration_s: f64, sample_rate_hz: f64) -> Option<usize> {
    let n = (duration_s * sample_rate_hz).round() + 1.0;
    (n.is_finite() && n >= 2.0 && n <= usize::MAX as f64 / 2.0).then_some(n as usize)
}
