//! The choice of engine for a run: the exact linear engine ([`super::linear`], the
//! first-order-hold discretisation) when every nonlinear term is off, the adaptive
//! integrator of the nonlinear model ([`super::nonlinear`]) otherwise.
//!
//! Both take the same [`SimSpec`] (SI units, states `[z_u, v_u, z_s, v_s]` as deviations
//! from static equilibrium) and give the same [`SimulatedSeries`]; the progress callback
//! receives the fraction of the run done, in [0, 1], and may stop it. Both are charged to
//! the job's [`Meter`]: the sample buffers before they are allocated (held until the engine
//! returns), the steps as taken.

use super::budget::Meter;
use super::channels::SimulatedSeries;
use super::nonlinear::NonlinearError;
use super::spec::SimSpec;
use super::terms::Terms;
use std::ops::ControlFlow;

/// Simulates `spec` with the right engine: the exact linear one when every term is off,
/// the adaptive integrator otherwise.
///
/// # Errors
/// As [`super::nonlinear::simulate`]; a linear run can only be cancelled or exceed the
/// budget (its buffers, or one step per sample).
pub fn simulate(
    spec: &SimSpec,
    terms: &Terms,
    meter: &Meter,
    control: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SimulatedSeries, NonlinearError> {
    if terms.is_linear() {
        let _buffers = meter
            .hold(SimulatedSeries::BUFFERS, spec.n_samples)
            .map_err(NonlinearError::OverBudget)?;
        meter
            .charge_steps(spec.n_samples as u64)
            .map_err(NonlinearError::OverBudget)?;
        super::linear::simulate(spec, control).map_err(|_| NonlinearError::Cancelled)
    } else {
        super::nonlinear::simulate(spec, terms, meter, control)
    }
}
