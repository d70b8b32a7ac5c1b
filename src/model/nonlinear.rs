//! The nonlinear bench model integrated in time: the force law of [`super::force`] (the
//! linear 2-DOF model plus the [`Terms`] that are on) under the road, on the run's grid.
//!
//! Positions stay deviations from static equilibrium [m], velocities m/s. With every term
//! off the equations are exactly the linear model's, and [`simulate`] is only used when
//! some term is on ([`super::engine::simulate`] runs the exact FOH engine otherwise).
//! Integration is Dormand–Prince 5(4) ([`super::dopri`]) with the default tolerances
//! (rtol 1e-8, atol 1e-8 in m and m/s).
//!
//! The road: the harmonic, cam and chirp drives are evaluated as the continuous functions
//! they are ([`SmoothRoad`]), so steps span as many samples as the tolerances allow and
//! the samples come from the integrator's dense output. Every other excitation enters as
//! the same first-order hold on the samples as in the linear engine; samples where its
//! slope changes are segment boundaries the integrator lands on exactly. (For a smooth
//! road the two differ by the hold's interpolation error, `A·ω²/(8·fs²)`: 4e-7 m for
//! 1 cm at 2.9 Hz sampled at 1 kHz.) The derived channels of a run read the road velocity
//! it was integrated with ([`integrated_road_velocity`]).

use super::budget::{Exceeded, Meter, Resource};
use super::channels::{SimulatedSeries, held_road_slope};
use super::dopri::{Dopri5, DopriError, SampleCursor, System, Tolerances};
use super::excitation::Excitation;
use super::force::ForceLaw;
use super::grid::Grid;
use super::smooth_road::SmoothRoad;
use super::spec::SimSpec;
use super::terms::Terms;
use super::{STATES, V_S, V_U};
use std::ops::{ControlFlow, Range};

/// Samples between two calls of the progress callback.
const PROGRESS_EVERY: usize = 1 << 14;

/// Why a nonlinear run did not finish.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum NonlinearError {
    #[error("simulation cancelled")]
    Cancelled,
    #[error(transparent)]
    Integrator(DopriError),
    #[error(transparent)]
    OverBudget(Exceeded),
}

/// The road over one integration segment: `(z_r, ż_r)` at `t` [m, m/s].
trait SegmentRoad {
    fn at(&self, t: f64) -> (f64, f64);
}

impl SegmentRoad for SmoothRoad {
    #[inline(always)]
    fn at(&self, t: f64) -> (f64, f64) {
        SmoothRoad::at(self, t)
    }
}

/// The first-order hold between two samples where its slope changes.
struct HeldSegment {
    t0: f64,
    z0: f64,
    slope: f64,
}

impl SegmentRoad for HeldSegment {
    #[inline(always)]
    fn at(&self, t: f64) -> (f64, f64) {
        (self.z0 + self.slope * (t - self.t0), self.slope)
    }
}

/// The bench as the integrator sees it: the force law under a road.
struct Bench<R> {
    law: ForceLaw,
    road: R,
}

impl<R: SegmentRoad> System<STATES> for Bench<R> {
    type Input = (f64, f64);

    #[inline(always)]
    fn input(&self, t: f64) -> (f64, f64) {
        self.road.at(t)
    }

    #[inline(always)]
    fn derivative(&self, (z_r, z_r_dot): (f64, f64), q: &[f64; STATES]) -> [f64; STATES] {
        let e = self.law.evaluate(q, z_r, z_r_dot);
        [q[V_U], e.a_u, q[V_S], e.a_s]
    }
}

/// The road velocity [m/s] on the samples `rows` of `grid` that the engine chosen for
/// `terms` integrates, when it is not the slope of the held samples: the smooth roads of
/// the adaptive integrator. Empty otherwise. (For [`SimulatedSeries::z_r_dot`] of a run,
/// or a part of one, rebuilt from storage.)
#[must_use]
pub fn integrated_road_velocity(
    excitation: &Excitation,
    grid: &Grid,
    rows: Range<usize>,
    terms: &Terms,
) -> Vec<f64> {
    if terms.is_linear() {
        return Vec::new();
    }
    SmoothRoad::of(excitation, grid).map_or_else(Vec::new, |road| road.velocity_samples(grid, rows))
}

/// The road `z_r` [m] on the samples `rows` of `grid`, and its velocity [m/s] when a part
/// of the run is asked for: the same, bit for bit, as those rows of the whole run. The
/// velocity is [`integrated_road_velocity`], or for a held road the slope
/// [`held_road_slope`] gives, read from the samples either side of the rows. For the
/// whole run a held road's velocity is left empty (the series takes the slope itself).
#[must_use]
pub fn road_in_rows(
    excitation: &Excitation,
    grid: &Grid,
    rows: Range<usize>,
    terms: &Terms,
) -> (Vec<f64>, Vec<f64>) {
    let velocity = integrated_road_velocity(excitation, grid, rows.clone(), terms);
    let whole = rows.start == 0 && rows.end == grid.n_samples;
    if !velocity.is_empty() || whole || rows.is_empty() {
        return (excitation.sample_rows(grid, rows), velocity);
    }
    let around = rows.start.saturating_sub(1)..(rows.end + 1).min(grid.n_samples);
    let z_r = excitation.sample_rows(grid, around.clone());
    let slope = held_road_slope(&z_r, grid.sample_rate_hz);
    let part = rows.start - around.start..rows.end - around.start;
    (z_r[part.clone()].to_vec(), slope[part].to_vec())
}

/// Simulates `spec` with `terms` by adaptive integration on the spec's grid. `control` is
/// called with the fraction done every few thousand samples and may stop the run.
///
/// # Errors
/// [`NonlinearError::Cancelled`] when `control` breaks; the integrator's error when the
/// run is too stiff or leaves double precision; [`NonlinearError::OverBudget`] when its
/// buffers or its steps do not fit what is left of `meter`.
pub fn simulate(
    spec: &SimSpec,
    terms: &Terms,
    meter: &Meter,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SimulatedSeries, NonlinearError> {
    let n = spec.n_samples;
    let _buffers = meter
        .hold(SimulatedSeries::BUFFERS, n)
        .map_err(NonlinearError::OverBudget)?;
    let fs = spec.sample_rate_hz;
    let grid = spec.grid();
    let z_r = spec.excitation.sample(&grid);
    let smooth = SmoothRoad::of(&spec.excitation, &grid);
    let law = ForceLaw::new(&spec.params, terms);
    let mut states: [Vec<f64>; STATES] = std::array::from_fn(|i| {
        let mut v = Vec::with_capacity(n);
        v.push(spec.initial[i]);
        v
    });
    let h0 = (1.0 / fs).min(1e-3);
    let own_limit = 2_000u64.saturating_mul(n as u64).saturating_add(100_000);
    let left = meter.steps_left();
    let max_steps = own_limit.min(left);
    let mut solver = Dopri5::new(0.0, spec.initial, h0, Tolerances::default(), max_steps);
    let mut cursor = SampleCursor {
        next: 1,
        n,
        sample_rate_hz: fs,
    };
    let mut emit = |j: usize, y: &[f64; STATES]| {
        for (s, v) in states.iter_mut().zip(y) {
            s.push(*v);
        }
        if j.is_multiple_of(PROGRESS_EVERY) {
            control(j as f64 / n as f64)
        } else {
            ControlFlow::Continue(())
        }
    };
    let t_end = n.saturating_sub(1) as f64 / fs;
    let integrated = (|| -> Result<(), DopriError> {
        if let Some(road) = &smooth {
            // One smooth segment: steps span as many samples as the tolerances allow.
            let system = Bench { law, road: *road };
            return solver.advance_to(&system, t_end, &mut cursor, false, &mut emit);
        }
        let slope = |k: usize| (z_r[k + 1] - z_r[k]) * fs;
        let mut start = 0;
        while start + 1 < n {
            // The segment runs to the next sample where the held road's slope changes.
            let s = slope(start);
            let mut end = start + 1;
            while end + 1 < n && slope(end) == s {
                end += 1;
            }
            let (t0, z0) = (start as f64 / fs, z_r[start]);
            let system = Bench {
                law,
                road: HeldSegment { t0, z0, slope: s },
            };
            // The road enters through z_r (continuous under the hold) and, with tire
            // damping, through ż_r, which jumps at segment ends.
            let continuous = spec.params.c_t == 0.0;
            solver.advance_to(&system, end as f64 / fs, &mut cursor, continuous, &mut emit)?;
            start = end;
        }
        Ok(())
    })();
    let charged = meter.charge_steps(solver.stats.accepted + solver.stats.rejected);
    match integrated {
        // The job's budget, not the integrator's own limit, stopped the run.
        Err(DopriError::TooManySteps { .. }) if max_steps < own_limit => {
            let limit = meter.budget().steps;
            return Err(NonlinearError::OverBudget(Exceeded {
                resource: Resource::Steps,
                limit,
                needed: limit.saturating_add(1),
            }));
        }
        Err(DopriError::Stopped) => return Err(NonlinearError::Cancelled),
        Err(other) => return Err(NonlinearError::Integrator(other)),
        Ok(()) => charged.map_err(NonlinearError::OverBudget)?,
    }
    let _ = control(1.0);
    let [z_u, v_u, z_s, v_s] = states;
    Ok(SimulatedSeries {
        z_r,
        z_u,
        v_u,
        z_s,
        v_s,
        z_r_dot: smooth.map_or_else(Vec::new, |road| road.velocity_samples(&grid, 0..n)),
        params: spec.params,
        terms: *terms,
        sample_rate_hz: fs,
        n_samples: n,
        first_sample: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::excitation::{Chirp, Excitation, Harmonic, Release, Sweep};
    use crate::model::force::{FRICTION_V_EPS_M_S, energy};
    use crate::model::linear::simulate_all;
    use crate::model::params::Params;
    use crate::model::road::{Road, RoadClass};
    use crate::model::spec::sample_count;
    use crate::model::terms::BumpStop;

    fn spec(
        params: Params,
        excitation: Excitation,
        initial: [f64; 4],
        rate: f64,
        t: f64,
    ) -> SimSpec {
        SimSpec {
            params,
            excitation,
            initial,
            duration_s: t,
            sample_rate_hz: rate,
            n_samples: sample_count(t, rate).unwrap(),
        }
    }

    fn run(spec: &SimSpec, terms: &Terms) -> SimulatedSeries {
        simulate(spec, terms, &Meter::unlimited(), &mut |_| {
            ControlFlow::Continue(())
        })
        .unwrap()
    }

    fn worst_difference(a: &SimulatedSeries, b: &SimulatedSeries) -> f64 {
        [(&a.z_s, &b.z_s), (&a.z_u, &b.z_u)]
            .iter()
            .flat_map(|(x, y)| x.iter().zip(y.iter()).map(|(p, q)| (p - q).abs()))
            .fold(0.0, f64::max)
    }

    #[test]
    fn with_every_term_off_it_reproduces_the_exact_linear_engine_to_1e_7_m() {
        // Free response: no road at all.
        let release = spec(
            Params::TABLE1,
            Excitation::None,
            [0.0, 0.0, 0.05, 0.0],
            60.0,
            10.0,
        );
        let d = worst_difference(&run(&release, &Terms::NONE), &simulate_all(&release));
        assert!(d < 1e-7, "free response differs by {d} m");
        // A held road (ISO 8608 class C on the bench): both engines see the same
        // first-order hold of the samples, so they must agree on the same grid.
        let rough = spec(
            Params {
                c_t: 2.0,
                ..Params::TABLE1
            },
            Excitation::Road(Road {
                class: RoadClass::C,
                speed_m_s: 1.0,
                seed: 3,
                length_scale: 0.1,
            }),
            [0.0; 4],
            500.0,
            4.0,
        );
        let d = worst_difference(&run(&rough, &Terms::NONE), &simulate_all(&rough));
        assert!(d < 1e-7, "held-road response differs by {d} m");
    }

    #[test]
    fn a_smooth_road_is_integrated_as_the_continuous_function_to_1e_7_m() {
        // The adaptive engine evaluates the harmonic and chirp roads between samples; the
        // exact linear engine holds samples first-order, which is within 2e-10 m of the
        // continuous road at 50 kHz. Compare on the 1 kHz grid (every 50th fine sample).
        let params = Params {
            c_t: 2.0,
            ..Params::TABLE1
        };
        let roads = [
            Excitation::Harmonic(Harmonic {
                amplitude_m: 0.01,
                frequency_hz: 3.9,
                phase_deg: 20.0,
            }),
            Excitation::Chirp(Chirp {
                amplitude_m: 0.005,
                f_start_hz: 0.5,
                f_end_hz: 25.0,
                sweep: Sweep::Log,
            }),
        ];
        for road in roads {
            let coarse = run(
                &spec(params, road.clone(), [0.0; 4], 1000.0, 3.0),
                &Terms::NONE,
            );
            let fine = simulate_all(&spec(params, road.clone(), [0.0; 4], 50_000.0, 3.0));
            let worst = (0..coarse.len())
                .map(|k| {
                    let j = 50 * k;
                    (coarse.z_s[k] - fine.z_s[j])
                        .abs()
                        .max((coarse.z_u[k] - fine.z_u[j]).abs())
                })
                .fold(0.0, f64::max);
            assert!(worst < 1e-7, "{road:?}: differs by {worst} m");
            // The derived channels use the road velocity that was integrated.
            let exact = SmoothRoad::of(&road, &coarse_grid(&coarse)).unwrap();
            assert_eq!(
                coarse.z_r_dot,
                exact.velocity_samples(&coarse_grid(&coarse), 0..coarse.n_samples)
            );
        }
    }

    fn coarse_grid(series: &SimulatedSeries) -> Grid {
        Grid {
            n_samples: series.len(),
            sample_rate_hz: series.sample_rate_hz,
        }
    }

    /// Peaks of `x` (strict local maxima above `floor`).
    fn maxima(x: &[f64], floor: f64) -> Vec<f64> {
        x.windows(3)
            .filter(|w| w[1] > w[0] && w[1] >= w[2] && w[1] > floor)
            .map(|w| w[1])
            .collect()
    }

    #[test]
    fn coulomb_friction_alone_decays_linearly_by_4_fc_over_k_per_cycle_and_stops_in_the_dead_band()
    {
        // 1-DOF reduction: a very stiff tire pins the wheel, so the body sees k_s in series
        // with k_t, no viscous damping, friction on the body only.
        let p = Params {
            c_s: 0.0,
            k_t: 1e6,
            ..Params::TABLE1
        };
        let k = p.k_s * p.k_t / (p.k_s + p.k_t);
        let f_c = 0.2;
        let terms = Terms {
            f_c_s: f_c,
            ..Terms::NONE
        };
        let run = run(
            &spec(p, Excitation::None, [0.0, 0.0, 0.05, 0.0], 2000.0, 10.0),
            &terms,
        );
        let peaks = maxima(&run.z_s, 2.0 * f_c / k);
        assert!(peaks.len() >= 8, "{peaks:?}");
        let expected = 4.0 * f_c / k;
        for w in peaks.windows(2) {
            let drop = w[0] - w[1];
            assert!(
                (drop / expected - 1.0).abs() < 0.01,
                "drop {drop} vs {expected}"
            );
        }
        let band = f_c / k;
        let last = run.z_s[run.len() - 1];
        assert!(last.abs() <= band, "rests at {last}, band {band}");
        let tail = &run.v_s[run.len() - 2000..];
        assert!(tail.iter().all(|v| v.abs() <= FRICTION_V_EPS_M_S));
    }

    #[test]
    fn a_big_release_lifts_the_tire_and_contact_reports_it() {
        let mut s = spec(Params::TABLE1, Excitation::None, [0.0; 4], 1000.0, 2.0);
        s.excitation = Excitation::Release(Release {
            from_height_m: None,
            rest_height_m: None,
            displacement_m: Some(0.18),
            lift: crate::model::excitation::Lift::Bench,
        });
        s.initial = s.excitation.initial_state(&s.params).unwrap();
        let terms = Terms {
            lift_off: true,
            ..Terms::NONE
        };
        let series = run(&s, &terms);
        let contact = series.channel(crate::model::channels::Channel::Contact);
        let flying = contact.iter().filter(|c| **c == 0.0).count();
        assert!(flying > 10, "{flying}");
        let weight = Params::TABLE1.static_tire_load_n();
        let force = series.channel(crate::model::channels::Channel::TireForce);
        assert!(force.iter().all(|f| *f >= -weight - 1e-9));
    }

    #[test]
    fn bump_stops_limit_travel_near_their_clearance() {
        let stop = BumpStop {
            compression_m: 0.01,
            extension_m: 0.01,
            k_n_m: 1e5,
        };
        let terms = Terms {
            bump_stop: Some(stop),
            ..Terms::NONE
        };
        // Thrown upwards at 1 m/s from equilibrium: free, the travel would reach ~9 cm; the
        // stop's spring takes the 0.8 J of kinetic energy within sqrt(2·0.8/1e5) = 4 mm.
        let s = spec(
            Params::TABLE1,
            Excitation::None,
            [0.0, 0.0, 0.0, 1.0],
            1000.0,
            1.0,
        );
        let free = simulate_all(&s);
        let stopped = run(&s, &terms);
        let max_travel = |r: &SimulatedSeries| {
            r.z_s
                .iter()
                .zip(&r.z_u)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        assert!(max_travel(&free) > 0.05);
        assert!(max_travel(&stopped) < 0.0145, "{}", max_travel(&stopped));
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(24))]

            #[test]
            fn energy_never_grows_without_input(
                k_s in 50.0f64..2000.0,
                c_s in 0.0f64..20.0,
                f_c_s in 0.0f64..2.0,
                f_c_u in 0.0f64..2.0,
                lift_off in any::<bool>(),
                stops in any::<bool>(),
                z_s in -0.2f64..0.2,
                v_u in -1.0f64..1.0,
            ) {
                let p = Params { k_s, c_s, ..Params::TABLE1 };
                let terms = Terms {
                    f_c_s,
                    f_c_u,
                    lift_off,
                    bump_stop: stops.then_some(BumpStop { compression_m: 0.03, extension_m: 0.05, k_n_m: 2e4 }),
                };
                let s = spec(p, Excitation::None, [0.0, v_u, z_s, 0.0], 500.0, 2.0);
                let r = run(&s, &terms);
                let mut previous = f64::INFINITY;
                for k in 0..r.len() {
                    let e = energy(&p, &terms, &[r.z_u[k], r.v_u[k], r.z_s[k], r.v_s[k]]);
                    prop_assert!(e.is_finite());
                    prop_assert!(e <= previous * (1.0 + 1e-7) + 1e-12, "energy rose at {}: {} -> {}", k, previous, e);
                    previous = e;
                }
            }
        }
    }

    #[test]
    fn a_window_of_the_road_is_its_rows_of_the_whole_run_bit_for_bit() {
        let grid = Grid {
            n_samples: 1_003,
            sample_rate_hz: 100.0,
        };
        let t_s: Vec<f64> = (0..40).map(|k| f64::from(k) * 0.27).collect();
        let z_r_m: Vec<f64> = (0..40).map(|k| 0.01 * f64::from(k % 7) - 0.02).collect();
        let kinds = [
            serde_json::json!({"kind": "none"}),
            serde_json::json!({"kind": "release", "displacement_m": 0.01}),
            serde_json::json!({"kind": "step", "amplitude_m": 0.01, "t0_s": 2.345}),
            serde_json::json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9,
                "phase_deg": 30}),
            serde_json::json!({"kind": "cam", "rpm": 150, "lift_m": 0.02, "lobes": 2}),
            serde_json::json!({"kind": "chirp", "amplitude_m": 0.004, "f_start_hz": 0.5,
                "f_end_hz": 12, "sweep": "log"}),
            serde_json::json!({"kind": "bump", "height_m": 0.02, "length_m": 0.3,
                "speed_m_s": 1.5, "t0_s": 3.0}),
            serde_json::json!({"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 7,
                "length_scale": 0.1}),
            serde_json::json!({"kind": "profile", "t_s": t_s, "z_r_m": z_r_m}),
        ];
        let friction = Terms {
            f_c_s: 0.4,
            ..Terms::NONE
        };
        let windows = [
            0..1,
            0..256,
            3..300,
            255..257,
            256..512,
            511..1_003,
            700..701,
            1_002..1_003,
            1_003..1_003,
        ];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for kind in kinds {
            let e: Excitation = serde_json::from_value(kind.clone()).expect("an excitation");
            for terms in [Terms::NONE, friction] {
                let z_r = e.sample(&grid);
                let mut velocity = integrated_road_velocity(&e, &grid, 0..grid.n_samples, &terms);
                if velocity.is_empty() {
                    velocity = held_road_slope(&z_r, grid.sample_rate_hz);
                }
                for rows in windows.clone() {
                    let (part, part_velocity) = road_in_rows(&e, &grid, rows.clone(), &terms);
                    let what = format!("{kind} {rows:?} linear {}", terms.is_linear());
                    assert_eq!(bits(&part), bits(&z_r[rows.clone()]), "z_r of {what}");
                    assert_eq!(
                        bits(&part_velocity),
                        bits(&velocity[rows]),
                        "velocity of {what}"
                    );
                }
            }
        }
    }
}
