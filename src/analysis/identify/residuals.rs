//! The model as the fit sees it: a parameter vector in, residuals out.
//!
//! A candidate model is simulated (exact linear engine, or the nonlinear integrator when
//! a term is on) from its release of `z0` above equilibrium, or under the spec's road
//! excitation from rest, on a grid of [`simulation_rate_hz`] (1 kHz, or 4× the track's
//! rate). It is read at `t_i − t0` by cubic Hermite interpolation on positions and
//! velocities and shifted by the marker's `offset`; a residual is `ẑ − z` [m], the sprung
//! track first, then the unsprung one when the track has it. A gap of the unsprung track
//! (NaN where its marker was missing) gives no residual.

use super::parameter::FittedModel;
use super::spec::{FitSpec, Track};
use super::transform::Transform;
use crate::model::STATES;
use crate::model::budget::{Exceeded, Meter};
use crate::model::channels::SimulatedSeries;
use crate::model::engine;
use crate::model::excitation::{Excitation, Release};
use crate::model::nonlinear::NonlinearError;
use crate::model::spec::{SimSpec, sample_count};
use std::ops::ControlFlow;

/// Residual sum of squares and the fitted model of a parameter vector.
pub(super) struct Model<'a> {
    pub(super) track: Track<'a>,
    pub(super) spec: &'a FitSpec,
    pub(super) transforms: Vec<Transform>,
    pub(super) rate_hz: f64,
    /// The job's budget, charged by every simulation.
    pub(super) meter: &'a Meter,
}

impl Model<'_> {
    pub(super) fn apply(&self, theta: &[f64]) -> FittedModel {
        let mut m = self.spec.start();
        for (p, v) in self.spec.free.iter().zip(theta) {
            *m.slot(*p) = *v;
        }
        m
    }

    /// Residuals `ẑ − z` [m] of the model `m`, or `None` when it cannot be simulated.
    ///
    /// # Errors
    /// [`Exceeded`] when its simulation does not fit the job's budget.
    pub(super) fn residuals(&self, m: &FittedModel) -> Result<Option<Vec<f64>>, Exceeded> {
        let Some(series) = simulate_fitted(self.spec, m, self.track.t, self.rate_hz, self.meter)?
        else {
            return Ok(None);
        };
        let read = |states: (&[f64], &[f64]), tau: f64| hermite(states, self.rate_hz, tau);
        let mut out = Vec::with_capacity(self.track.t.len() * 2);
        for (t, z) in self.track.t.iter().zip(self.track.z_s) {
            out.push(m.offset_m + read((&series.z_s, &series.v_s), t - m.t0_s) - z);
        }
        if let Some(z_u) = self.track.z_u {
            for (t, z) in self.track.t.iter().zip(z_u).filter(|(_, z)| !z.is_nan()) {
                out.push(m.offset_u_m + read((&series.z_u, &series.v_u), t - m.t0_s) - z);
            }
        }
        Ok(out.iter().all(|r| r.is_finite()).then_some(out))
    }
}

/// Simulates a fitted model from its release (or its excitation) up to the end of `t`
/// (`None` when it cannot be). The horizon grows as `t0` moves back, so the meter is
/// asked before anything is allocated.
fn simulate_fitted(
    spec: &FitSpec,
    m: &FittedModel,
    t: &[f64],
    rate_hz: f64,
    meter: &Meter,
) -> Result<Option<SimulatedSeries>, Exceeded> {
    let Some(last) = t.last() else {
        return Ok(None);
    };
    let duration_s = (last - m.t0_s).max(1.0 / rate_hz);
    let Some(n_samples) = sample_count(duration_s, rate_hz) else {
        return Ok(None);
    };
    let n_samples = n_samples + 1;
    let (excitation, initial) = match &spec.excitation {
        Some(e) => (e.clone(), [0.0; STATES]),
        None => {
            let e = Excitation::Release(Release {
                from_height_m: None,
                rest_height_m: None,
                displacement_m: Some(m.z0_m),
                lift: spec.lift,
            });
            let Some(q0) = e.initial_state(&m.params) else {
                return Ok(None);
            };
            (e, q0)
        }
    };
    let sim = SimSpec {
        params: m.params,
        excitation,
        initial,
        duration_s,
        sample_rate_hz: rate_hz,
        n_samples,
    };
    match engine::simulate(&sim, &m.terms, meter, &mut |_| ControlFlow::Continue(())) {
        Ok(series) => Ok(Some(series)),
        Err(NonlinearError::OverBudget(e)) => Err(e),
        Err(_) => Ok(None),
    }
}

/// Cubic Hermite interpolation of a sampled position with its velocity at time `tau` [s]
/// (held at the first sample before 0 and at the last after the end).
fn hermite((z, v): (&[f64], &[f64]), rate_hz: f64, tau: f64) -> f64 {
    let x = tau * rate_hz;
    if x <= 0.0 {
        return z[0];
    }
    let k = x.floor() as usize;
    if k + 1 >= z.len() {
        return z[z.len() - 1];
    }
    let s = x - k as f64;
    let h = 1.0 / rate_hz;
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * z[k]
        + (s3 - 2.0 * s2 + s) * h * v[k]
        + (-2.0 * s3 + 3.0 * s2) * z[k + 1]
        + (s3 - s2) * h * v[k + 1]
}

/// Sample rate of the simulation behind a fit: 1 kHz, or 4× the track's rate [Hz].
pub(super) fn simulation_rate_hz(t: &[f64]) -> f64 {
    let span = t[t.len() - 1] - t[0];
    let track_rate = (t.len() - 1) as f64 / span;
    (4.0 * track_rate).max(1000.0)
}

/// Root mean square of `r` [m].
pub(super) fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::super::test_support::start;
    use super::*;
    use crate::model::terms::Terms;

    #[test]
    fn a_gap_in_the_unsprung_track_gives_no_residual() {
        let t: Vec<f64> = (0..=120).map(|k| f64::from(k) / 60.0).collect();
        let z_s = vec![0.37; t.len()];
        let mut z_u = vec![0.2; t.len()];
        for z in &mut z_u[..20] {
            *z = f64::NAN;
        }
        let spec = start(&[], Terms::NONE);
        let model = Model {
            track: Track {
                t: &t,
                z_s: &z_s,
                z_u: Some(&z_u),
            },
            spec: &spec,
            transforms: Vec::new(),
            rate_hz: simulation_rate_hz(&t),
            meter: &Meter::unlimited(),
        };
        let r = model.residuals(&model.apply(&[])).unwrap().unwrap();
        assert_eq!(r.len(), 2 * t.len() - 20);
        assert!(r.iter().all(|v| v.is_finite()));
    }
}
