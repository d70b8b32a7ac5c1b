//! A checked sweep, [`SweepSpec`]: the base simulation, each axis with its values (every
//! value checked as the parameter it sets), the grid-size caps and the trace indices.
//!
//! Errors carry JSON pointers relative to the request body (`/base/…`, `/vary/k_s/1`);
//! a grid above [`MAX_POINTS`] points or [`MAX_WORK`] point-samples is refused at `/vary`.

use super::axis::{Spacing, Vary};
use super::metric::Metric;
use super::points::set;
use crate::model::params::ParamSet;
use crate::model::similitude::Factors;
use crate::model::spec::Simulation;
use crate::model::validation::Checker;

/// Most grid points of one sweep.
pub const MAX_POINTS: usize = 100_000;
/// Most point-samples (points × samples per run) of one sweep.
pub const MAX_WORK: f64 = 2e9;
/// Most points whose traces a sweep may store as runs.
pub const MAX_TRACES: usize = 20;

/// Parameters a sweep may vary.
pub const VARIABLE: [&str; 8] = ["m_s", "m_u", "k_s", "c_s", "k_t", "c_t", "f_c_s", "f_c_u"];

/// A validated sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub base: Simulation,
    /// Varied parameters and their values, in the order given: the grid's nesting (the
    /// last changes fastest) and the table's first columns.
    pub axes: Vec<(String, Vec<f64>)>,
    /// The metrics asked for, in the order of [`Metric::ALL`].
    pub metrics: Vec<Metric>,
    pub factors: Option<Factors>,
    pub traces: Vec<usize>,
    pub points: usize,
}

/// The number of values an axis declares (its list's length, or its range's steps when
/// those are usable), known before any value is made.
fn declared_len(vary: &Vary) -> usize {
    match vary {
        Vary::List(v) => v.len(),
        Vary::Range { steps, .. } if (1..=MAX_POINTS).contains(steps) => *steps,
        Vary::Range { .. } => 0,
    }
}

/// Checks the shape of an axis and, unless `make` is false (a grid above the cap), makes
/// its values.
fn values_of(vary: &Vary, pointer: &str, make: bool, check: &mut Checker) -> Vec<f64> {
    match vary {
        Vary::List(v) => {
            if v.is_empty() || v.len() > MAX_POINTS {
                check.push(pointer, format!("list 1 to {MAX_POINTS} values"));
            }
            if make { v.clone() } else { Vec::new() }
        }
        Vary::Range {
            from,
            to,
            steps,
            scale,
        } => {
            if *steps < 1 || *steps > MAX_POINTS {
                check.push(
                    format!("{pointer}/steps"),
                    format!("must be 1 to {MAX_POINTS}"),
                );
                return Vec::new();
            }
            check.finite(&format!("{pointer}/from"), *from);
            check.finite(&format!("{pointer}/to"), *to);
            if *scale == Spacing::Log && !(*from > 0.0 && *to > 0.0) {
                check.push(pointer.to_string(), "a log range needs from > 0 and to > 0");
                return Vec::new();
            }
            if !make {
                return Vec::new();
            }
            let n = *steps;
            (0..n)
                .map(|i| {
                    // Both ends exactly as given.
                    if i == 0 {
                        return *from;
                    }
                    if i == n - 1 {
                        return *to;
                    }
                    let s = i as f64 / (n - 1) as f64;
                    match scale {
                        Spacing::Linear => from + (to - from) * s,
                        Spacing::Log => (from.ln() + (to.ln() - from.ln()) * s).exp(),
                    }
                })
                .collect()
        }
    }
}

impl SweepSpec {
    /// The sweep of `base` (whose parameters as given are `base_params`; `None` when the
    /// base itself was invalid) over `vary` (in the order given): the grid's size from
    /// the axes' declared lengths first (a grid above [`MAX_POINTS`] is refused at `/vary`
    /// before any value is made), then every axis value checked as the parameter it sets,
    /// the work cap and the trace indices.
    /// Errors go to `check` with pointers relative to a sweep body (`/vary/k_s/1`,
    /// `/store_traces/0`, `/metrics`).
    pub fn check<'a>(
        base: Option<Simulation>,
        base_params: &ParamSet,
        vary: impl Iterator<Item = (&'a str, &'a Vary)>,
        metrics: Option<Vec<Metric>>,
        factors: Option<Factors>,
        store_traces: Vec<usize>,
        check: &mut Checker,
    ) -> Option<Self> {
        let vary: Vec<(&str, &Vary)> = vary.collect();
        if vary.is_empty() {
            check.push("/vary", "vary at least one parameter");
        }
        // The grid's size from what the axes declare, before any value is made: a grid
        // above the cap is refused without making (or checking) its values.
        let points = vary
            .iter()
            .filter(|(name, _)| VARIABLE.contains(name))
            .try_fold(1usize, |acc, (_, v)| {
                acc.checked_mul(declared_len(v).max(1))
            })
            .unwrap_or(usize::MAX);
        let make = points <= MAX_POINTS;
        let mut axes = Vec::new();
        for (name, vary) in vary {
            let pointer = format!("/vary/{}", name.replace('~', "~0").replace('/', "~1"));
            if !VARIABLE.contains(&name) {
                check.push(
                    pointer,
                    format!("parameters that can vary: {}", VARIABLE.join(", ")),
                );
                continue;
            }
            let values = values_of(vary, &pointer, make, check);
            for (i, v) in values.iter().enumerate() {
                let mut p = *base_params;
                set(&mut p, name, *v);
                let mut one = Checker::new();
                p.check_into("", &mut one);
                if let Err(e) = one.finish(())
                    && let Some(f) = e
                        .errors
                        .into_iter()
                        .find(|f| f.pointer == format!("/{name}"))
                {
                    check.push(format!("{pointer}/{i}"), f.message);
                }
            }
            axes.push((name.to_string(), values));
        }
        if !make {
            check.push(
                "/vary",
                format!("the grid has {points} points; at most {MAX_POINTS} are allowed"),
            );
        } else if let Some(b) = &base
            && points as f64 * b.spec.n_samples as f64 > MAX_WORK
        {
            check.push(
                "/vary",
                format!(
                    "{points} points × {} samples is above the {MAX_WORK:e} point-samples allowed: shorten the run or the grid",
                    b.spec.n_samples
                ),
            );
        }
        if store_traces.len() > MAX_TRACES {
            check.push("/store_traces", format!("at most {MAX_TRACES} traces"));
        }
        for (i, t) in store_traces.iter().enumerate() {
            if *t >= points {
                check.push(
                    format!("/store_traces/{i}"),
                    format!("the grid has {points} points"),
                );
            }
        }
        let metrics: Vec<Metric> = match metrics {
            Some(asked) => Metric::ALL
                .into_iter()
                .filter(|m| asked.contains(m))
                .collect(),
            None => Metric::ALL.to_vec(),
        };
        if metrics.is_empty() {
            check.push("/metrics", "ask for at least one metric");
        }
        Some(Self {
            base: base?,
            axes,
            metrics,
            factors,
            traces: store_traces,
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::model::sweep::test_support::spec;
    use serde_json::json;

    #[test]
    fn a_grid_above_the_cap_is_refused_before_its_values_are_made() {
        // Found by fuzzing: a 100-byte `vary` of two masses and a 100 000-step range made
        // (and checked one by one) every value of the range, some 7 MB of allocations, only
        // to refuse the 200 000-point grid they span; with masses out of range it also
        // answered 100 000 field errors. Now the size comes from the declared lengths, and
        // a grid above the cap is refused before any value is made.
        use super::super::axis::Vary;
        use crate::model::validation::Checker;
        let base = crate::model::params::ParamSet::from(crate::model::params::Params::TABLE1);
        let list = Vary::List(vec![0.1, 0.1]);
        let range = Vary::Range {
            from: -0.1,
            to: -0.1,
            steps: 100_000,
            scale: super::Spacing::Linear,
        };
        let mut check = Checker::new();
        let spec = super::SweepSpec::check(
            None,
            &base,
            [("m_s", &list), ("m_u", &range)].into_iter(),
            None,
            None,
            Vec::new(),
            &mut check,
        );
        assert!(spec.is_none());
        let err = check.finish(()).unwrap_err();
        assert_eq!(err.errors.len(), 1, "first: {:?}", err.errors.first());
        assert_eq!(err.pointer(), "/vary");
        assert!(err.errors[0].message.contains("200000 points"), "{err}");
    }

    #[test]
    fn the_grid_size_is_the_product_of_the_axes() {
        let s = spec(json!({"k_s": [100, 200, 300], "c_s": {"from": 1, "to": 10, "steps": 4}}));
        assert_eq!(s.points, 12);
        // `json!` writes an object's names in order: c_s first here.
        assert_eq!(s.axes[0].0, "c_s");
    }
}
