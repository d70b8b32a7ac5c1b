//! Running a sweep: linear points in batches on the SIMD engine, nonlinear points each on
//! the adaptive integrator, spread over threads, into a table of named columns with one
//! value per point.
//!
//! Columns are the varied parameters (in their SI units) and then the metrics, each also as
//! `NAME_full` at full scale when the sweep is scaled. `control` receives the fraction of
//! points done, in [0, 1], and may stop the sweep; the steps of every point are charged to
//! the job's [`Meter`] (a linear batch before it runs).

use super::points::get;
use super::spec::SweepSpec;
use crate::model::batch::{RunSummary, simulate_batch_weighted};
use crate::model::budget::{Exceeded, Halted, Meter};
use crate::model::iso2631::WkFilter;
use crate::model::modal::{ModalTable, modal_table};
use crate::model::nonlinear::{NonlinearError, simulate};
use crate::model::params::{ParamSet, Params};
use crate::model::terms::Terms;
use std::ops::{ControlFlow, Range};

/// Most points per batch between two looks at `control`.
const CHUNK: usize = 2048;
/// Point-samples per batch of linear points between two looks at `control` (a fraction
/// of a second of the batch engine): a sweep of long runs stops promptly when told.
const WORK_PER_CHUNK: usize = 1 << 20;

/// A sweep's table: named columns, one value per point.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    pub columns: Vec<(String, Vec<f64>)>,
}

/// Runs the whole sweep on `threads` threads (see [`run_sweep_part`]).
///
/// # Errors
/// As [`run_sweep_part`].
pub fn run_sweep(
    spec: &SweepSpec,
    threads: usize,
    meter: &Meter,
    control: &(dyn Fn(f64) -> ControlFlow<()> + Sync),
) -> Result<SweepTable, Halted> {
    run_sweep_part(spec, 0..spec.points, threads, meter, control)
}

/// Runs the grid points `part` (indices in the grid's row-major order, within
/// `0..spec.points`) on `threads` threads: the table's rows are those points, in order.
/// Every point is computed by itself, so the tables of consecutive parts, joined, are the
/// table of the whole sweep, value for value. `control` is called with the fraction of
/// the part done between batches of points (each at most [`WORK_PER_CHUNK`] point-samples
/// of linear points), and within each nonlinear point's integration, and may stop it.
///
/// # Errors
/// [`Halted::Cancelled`] when `control` stops it, [`Halted::OverBudget`] when its points
/// need more than `meter` allows.
pub fn run_sweep_part(
    spec: &SweepSpec,
    part: Range<usize>,
    threads: usize,
    meter: &Meter,
    control: &(dyn Fn(f64) -> ControlFlow<()> + Sync),
) -> Result<SweepTable, Halted> {
    let inputs: Vec<ParamSet> = part.map(|i| spec.point(i)).collect();
    let points = inputs.len();
    let params: Vec<Params> = inputs
        .iter()
        .map(|p| p.validate("").unwrap_or(spec.base.spec.params))
        .collect();
    let need_sim = spec.metrics.iter().any(|m| m.needs_simulation());
    let need_modal = spec.metrics.iter().any(|m| m.is_modal());
    let wk = spec.weighting();
    let mut summaries: Vec<Option<RunSummary>> = vec![None; points];
    if need_sim {
        let sim = &spec.base.spec;
        // Decided for the whole grid, not the part: a part of linear points in a sweep
        // with nonlinear ones is integrated as the whole sweep would be.
        let linear = (0..spec.points).all(|i| spec.point(i).terms().is_linear());
        let _road = linear
            .then(|| meter.hold(1, sim.n_samples))
            .transpose()
            .map_err(Halted::OverBudget)?;
        let z_r = linear.then(|| sim.excitation.sample(&sim.grid()));
        let chunk = if linear {
            (WORK_PER_CHUNK / sim.n_samples.max(1)).clamp(threads.max(1), CHUNK)
        } else {
            CHUNK
        };
        for start in (0..points).step_by(chunk) {
            let done = start as f64 / points as f64;
            if control(done).is_break() {
                return Err(Halted::Cancelled);
            }
            let end = (start + chunk).min(points);
            let part: Vec<Option<RunSummary>> = match &z_r {
                Some(z_r) => {
                    let work = (end - start) as u64 * sim.n_samples as u64;
                    meter.charge_steps(work).map_err(Halted::OverBudget)?;
                    simulate_batch_weighted(
                        &params[start..end],
                        sim.step_s(),
                        sim.initial,
                        z_r,
                        threads,
                        &wk,
                    )
                    .into_iter()
                    .map(Some)
                    .collect()
                }
                None => {
                    let go_on = |_: f64| control(done);
                    let slices = (&params[start..end], &inputs[start..end]);
                    nonlinear_points(spec, slices, &wk, threads, (meter, &go_on))
                        .map_err(Halted::OverBudget)?
                }
            };
            summaries[start..end].copy_from_slice(&part);
        }
        // A point stopped within its integration left a gap: the sweep stops as a whole.
        if control(1.0).is_break() {
            return Err(Halted::Cancelled);
        }
    }
    let modal: Vec<Option<_>> = if need_modal {
        modal_tables(&params, threads)
    } else {
        vec![None; params.len()]
    };
    let mut columns: Vec<(String, Vec<f64>)> = spec
        .axes
        .iter()
        .map(|(name, _)| (name.clone(), inputs.iter().map(|p| get(p, name)).collect()))
        .collect();
    for m in &spec.metrics {
        let values: Vec<f64> = summaries
            .iter()
            .zip(&modal)
            .map(|(s, t)| m.of(s.as_ref(), t.as_ref()))
            .collect();
        if let Some(f) = spec.factors
            && let Some(factor) = f.metric(m.name())
        {
            let full = values.iter().map(|v| v * factor).collect();
            columns.push((m.name().to_string(), values));
            columns.push((format!("{}_full", m.name()), full));
        } else {
            columns.push((m.name().to_string(), values));
        }
    }
    let _ = control(1.0);
    Ok(SweepTable { columns })
}

/// The modal tables of `params`, spread over `threads` threads.
fn modal_tables(params: &[Params], threads: usize) -> Vec<Option<ModalTable>> {
    let per = params.len().div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = params
            .chunks(per)
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|p| Some(modal_table(p)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

/// Summaries of nonlinear points, spread over `threads` threads (`None` where the
/// integrator gave up, or `control` stopped it).
///
/// # Errors
/// [`Exceeded`] when a point ran out of the job's budget.
fn nonlinear_points(
    spec: &SweepSpec,
    (params, inputs): (&[Params], &[ParamSet]),
    wk: &WkFilter,
    threads: usize,
    (meter, control): (&Meter, &(dyn Fn(f64) -> ControlFlow<()> + Sync)),
) -> Result<Vec<Option<RunSummary>>, Exceeded> {
    let per = params.len().div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = params
            .chunks(per)
            .zip(inputs.chunks(per))
            .map(|(ps, is)| {
                scope.spawn(move || {
                    ps.iter()
                        .zip(is)
                        .map(|(p, i)| {
                            // Once told to stop, the points left are not started.
                            if control(0.0).is_break() {
                                return Ok(None);
                            }
                            let mut sim = spec.base.spec.clone();
                            sim.params = *p;
                            let terms: Terms = i.terms();
                            match simulate(&sim, &terms, meter, &mut |f| control(f)) {
                                Ok(series) => Ok(Some(RunSummary::of_series(&series, wk))),
                                Err(NonlinearError::OverBudget(e)) => Err(e),
                                Err(_) => Ok(None),
                            }
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::similitude::{Scale, TimeScaling};
    use crate::model::sweep::test_support::{spec_with, table1};
    use serde_json::json;

    fn go(_: f64) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    #[test]
    fn every_point_equals_its_own_single_run_and_its_modal_table() {
        let spec =
            crate::model::sweep::test_support::spec(json!({"k_s": [150, 300], "c_s": [3, 12]}));
        let table = run_sweep(&spec, 2, &Meter::unlimited(), &go).unwrap();
        let col = |n: &str| &table.columns.iter().find(|(c, _)| c == n).unwrap().1;
        for i in 0..spec.points {
            let sim = spec.point_simulation(i);
            let series = crate::model::linear::simulate_all(&sim.spec);
            let reference = RunSummary::of_series(&series, &spec.weighting());
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
            assert!(close(col("a_s_rms_m_s2")[i], reference.a_s_rms));
            assert!(close(col("a_s_wk_rms_m_s2")[i], reference.a_s_wk_rms));
            assert!(close(col("travel_max_m")[i], reference.travel_max_abs));
            let modal = modal_table(&sim.spec.params);
            assert_eq!(col("body_f_hz")[i], modal.body.f_natural_hz);
        }
    }

    #[test]
    fn a_sweep_looks_at_its_control_every_batch_of_bounded_work_and_stops_when_told() {
        // 3 000 points of 1 001 samples: batches of at most 2^20 point-samples.
        let spec = crate::model::sweep::test_support::spec(
            json!({"k_s": {"from": 100, "to": 400, "steps": 3000}}),
        );
        let looks = std::sync::atomic::AtomicUsize::new(0);
        let count = |_: f64| {
            looks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            ControlFlow::Continue(())
        };
        assert!(run_sweep(&spec, 2, &Meter::unlimited(), &count).is_ok());
        let batches = (3000 * 1001usize).div_ceil(WORK_PER_CHUNK);
        assert!(looks.into_inner() > batches, "fewer looks than batches");
        let stop_second = std::sync::atomic::AtomicUsize::new(0);
        let stop = |_: f64| {
            if stop_second.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= 1 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        assert!(run_sweep(&spec, 2, &Meter::unlimited(), &stop) == Err(Halted::Cancelled));
        assert_eq!(stop_second.into_inner(), 2, "it stopped at the second look");
    }

    #[test]
    fn a_nonlinear_sweep_told_to_stop_during_a_batch_gives_no_table() {
        let mut params = table1();
        params.lift_off = true;
        let spec = spec_with(json!({"f_c_s": [0.0, 0.5, 1.0, 1.5]}), params, None);
        // Only the first look (before the batch) lets it go on; any later one (within a
        // point's integration, or after the batch) says stop: no table with gaps.
        let first = std::sync::atomic::AtomicBool::new(true);
        let once = |_: f64| {
            if first.swap(false, std::sync::atomic::Ordering::Relaxed) {
                ControlFlow::Continue(())
            } else {
                ControlFlow::Break(())
            }
        };
        // Told to stop before its points start, it starts none of them: not one step is
        // taken (each used to run to its first look within the integration).
        let meter = Meter::unlimited();
        assert!(run_sweep(&spec, 2, &meter, &once) == Err(Halted::Cancelled));
        assert_eq!(
            meter.steps_left(),
            u64::MAX,
            "steps were taken after the stop"
        );
    }

    #[test]
    fn nonlinear_points_use_the_integrator_and_scaled_sweeps_add_full_scale_columns() {
        let mut params = table1();
        params.lift_off = true;
        let scale = Scale {
            length_scale: 10.0,
            time_scaling: TimeScaling::Froude,
            mass_scale: None,
        };
        let spec = spec_with(json!({"f_c_s": [0.0, 0.5]}), params, Some(scale.factors()));
        let table = run_sweep(&spec, 2, &Meter::unlimited(), &go).unwrap();
        let col = |n: &str| &table.columns.iter().find(|(c, _)| c == n).unwrap().1;
        // Friction lowers the body's RMS travel.
        assert!(col("travel_rms_m")[1] < col("travel_rms_m")[0]);
        let f = spec.factors.unwrap();
        assert!((col("body_f_hz_full")[0] - col("body_f_hz")[0] * f.frequency).abs() < 1e-12);
        assert!((col("travel_max_m_full")[0] - 10.0 * col("travel_max_m")[0]).abs() < 1e-12);
    }

    #[test]
    fn the_tables_of_consecutive_parts_joined_are_the_whole_table_value_for_value() {
        let mut nonlinear = table1();
        nonlinear.lift_off = true;
        // Linear (batched), and a grid whose first points are linear but not the others'.
        for spec in [
            crate::model::sweep::test_support::spec(
                json!({"k_s": {"from": 100, "to": 400, "steps": 7}, "c_s": [3, 12]}),
            ),
            spec_with(json!({"f_c_s": [0.0, 0.0, 0.5, 1.0, 1.5]}), table1(), None),
            spec_with(json!({"k_s": [150, 300, 450]}), nonlinear, None),
        ] {
            let whole = run_sweep(&spec, 2, &Meter::unlimited(), &go).unwrap();
            let parts = spec.parts(2 * spec.work_per_point());
            assert!(parts.len() > 1);
            let tables: Vec<SweepTable> = parts
                .into_iter()
                .map(|p| run_sweep_part(&spec, p, 3, &Meter::unlimited(), &go).unwrap())
                .collect();
            for (k, (name, values)) in whole.columns.iter().enumerate() {
                let joined: Vec<f64> = tables
                    .iter()
                    .flat_map(|t| {
                        assert_eq!(&t.columns[k].0, name);
                        t.columns[k].1.iter().copied()
                    })
                    .collect();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&joined), bits(values), "{name}");
            }
        }
    }
}
