//! Uncertainties of the estimates from the Jacobian at the optimum.
//!
//! The solver's Jacobian (in its unconstrained variables) is brought back to the physical
//! parameters by the slope `dp/du` of each transform. Then `cov = s²·(JᵀJ)⁻¹` with
//! `s² = RSS/(m − n)` for `m` residuals and `n` free parameters; the standard error is
//! `√cov_ii` in the parameter's own unit, the correlation `cov_ij/(σ_i·σ_j)`, clamped to
//! [−1, 1]. Everything is `None` when `JᵀJ` is singular or a slope vanishes: a parameter
//! the data do not determine.

use super::solver::Problem;
use levenberg_marquardt::LeastSquaresProblem;

/// Standard errors and the correlation matrix, in the order of the free parameters.
type Uncertainties = (Vec<Option<f64>>, Vec<Vec<Option<f64>>>);

/// Standard errors and correlations from the Jacobian at the optimum, in physical units.
pub(super) fn uncertainties(problem: &Problem<'_, '_>, theta: &[f64], rss: f64) -> Uncertainties {
    let n = theta.len();
    let none = || (vec![None; n], vec![vec![None; n]; n]);
    let Some(mut j) = problem.jacobian() else {
        return none();
    };
    let m = j.nrows();
    for (c, (t, p)) in problem.model.transforms.iter().zip(theta).enumerate() {
        let slope = t.slope(*p);
        if slope == 0.0 || !slope.is_finite() {
            return none();
        }
        j.column_mut(c).unscale_mut(slope);
    }
    let jtj = j.transpose() * &j;
    let Some(inv) = jtj.try_inverse() else {
        return none();
    };
    let s2 = rss / (m - n) as f64;
    let cov = inv * s2;
    let se: Vec<Option<f64>> = (0..n)
        .map(|i| {
            let v = cov[(i, i)];
            (v.is_finite() && v >= 0.0).then(|| v.sqrt())
        })
        .collect();
    let corr = (0..n)
        .map(|i| {
            (0..n)
                .map(|k| match (se[i], se[k]) {
                    (Some(a), Some(_)) if i == k && a > 0.0 => Some(1.0),
                    (Some(a), Some(b)) if a > 0.0 && b > 0.0 => {
                        let r = cov[(i, k)] / (a * b);
                        r.is_finite().then_some(r.clamp(-1.0, 1.0))
                    }
                    _ => None,
                })
                .collect()
        })
        .collect();
    (se, corr)
}
