//! Linear least squares with a few basis functions (normal equations, Cholesky).
//!
//! The models here have two or three coefficients, so forming XᵀX is cheap and, with the
//! abscissa centred by the callers, well conditioned. The coefficient covariance is
//! s²·(XᵀX)⁻¹ with s² = SSR/(n − K), the usual estimate when the noise level is unknown.

use nalgebra::{Cholesky, Const, SMatrix, SVector};

/// Result of a linear least-squares fit with `K` coefficients.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinearFit<const K: usize> {
    pub coefficients: [f64; K],
    /// Standard error of each coefficient; `None` with no degrees of freedom left.
    pub standard_errors: Option<[f64; K]>,
    /// Covariance of the coefficients, same availability as `standard_errors`.
    pub covariance: Option<SMatrix<f64, K, K>>,
    /// √(SSR/n) of the (weighted) residuals.
    pub residual_rms: f64,
}

/// The normal equations XᵀX·c = Xᵀy of y ≈ Σ_k c_k·x_k over `n` rows, factored (Cholesky),
/// and their solution; `None` when XᵀX is singular.
fn solve_normal_equations<const K: usize>(
    n: usize,
    row: &impl Fn(usize) -> ([f64; K], f64),
) -> Option<(Cholesky<f64, Const<K>>, SVector<f64, K>)> {
    // XᵀX is symmetric: only its upper triangle is summed, on plain arrays.
    let mut upper = [[0.0; K]; K];
    let mut rhs = SVector::<f64, K>::zeros();
    for i in 0..n {
        let (x, y) = row(i);
        for a in 0..K {
            for b in a..K {
                upper[a][b] += x[a] * x[b];
            }
            rhs[a] += x[a] * y;
        }
    }
    let normal = SMatrix::<f64, K, K>::from_fn(|a, b| upper[a.min(b)][a.max(b)]);
    let cholesky = normal.cholesky()?;
    let beta = cholesky.solve(&rhs);
    Some((cholesky, beta))
}

/// The coefficients of [`fit_linear`] alone, in one pass over the rows (no residuals, no
/// covariance); `None` when the normal matrix is singular or the result is not finite.
pub(crate) fn solve_linear<const K: usize>(
    n: usize,
    row: impl Fn(usize) -> ([f64; K], f64),
) -> Option<[f64; K]> {
    let (_, beta) = solve_normal_equations(n, &row)?;
    beta.iter()
        .all(|b| b.is_finite())
        .then(|| std::array::from_fn(|k| beta[k]))
}

/// Fits y ≈ Σ_k c_k·x_k over `n` rows; `row(i)` gives the basis values and y of row i.
///
/// `row` is called twice per row (normal equations, then residuals). `None` when the
/// normal matrix is singular or the result is not finite.
pub(crate) fn fit_linear<const K: usize>(
    n: usize,
    row: impl Fn(usize) -> ([f64; K], f64),
) -> Option<LinearFit<K>> {
    let (cholesky, beta) = solve_normal_equations(n, &row)?;
    let ssr: f64 = (0..n)
        .map(|i| {
            let (x, y) = row(i);
            let r = y - SVector::<f64, K>::from(x).dot(&beta);
            r * r
        })
        .sum();
    if !beta.iter().all(|b| b.is_finite()) || !ssr.is_finite() || n == 0 {
        return None;
    }
    let covariance = (n > K).then(|| cholesky.inverse() * (ssr / (n - K) as f64));
    let standard_errors = covariance.map(|c| std::array::from_fn(|k| c[(k, k)].max(0.0).sqrt()));
    Some(LinearFit {
        coefficients: std::array::from_fn(|k| beta[k]),
        standard_errors,
        covariance,
        residual_rms: (ssr / n as f64).sqrt(),
    })
}

/// A straight line y ≈ intercept + slope·x.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineFit {
    pub intercept: f64,
    pub slope: f64,
    /// `None` with only two points.
    pub slope_se: Option<f64>,
    /// Largest |residual| (unweighted).
    pub max_abs_residual: f64,
    /// √(Σr²/n) of the unweighted residuals.
    pub residual_rms: f64,
}

/// Weighted straight-line fit; `weights` (inverse variances up to a common factor) default
/// to 1. Needs at least two points with distinct x.
pub(crate) fn fit_line(x: &[f64], y: &[f64], weights: Option<&[f64]>) -> Option<LineFit> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let w = |i: usize| weights.map_or(1.0, |w| w[i]);
    let sum_w: f64 = (0..n).map(w).sum();
    let x_mean = (0..n).map(|i| w(i) * x[i]).sum::<f64>() / sum_w;
    let fit = fit_linear::<2>(n, |i| {
        let s = w(i).sqrt();
        ([s, s * (x[i] - x_mean)], s * y[i])
    })?;
    let [b0, slope] = fit.coefficients;
    let intercept = b0 - slope * x_mean;
    let residuals = (0..n).map(|i| y[i] - intercept - slope * x[i]);
    let max_abs_residual = residuals.clone().fold(0.0, |m: f64, r| m.max(r.abs()));
    let residual_rms = (residuals.map(|r| r * r).sum::<f64>() / n as f64).sqrt();
    Some(LineFit {
        intercept,
        slope,
        slope_se: fit.standard_errors.map(|se| se[1]),
        max_abs_residual,
        residual_rms,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_through_exact_points_has_zero_residual() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 3.0, 5.0, 7.0];
        let fit = fit_line(&x, &y, None).unwrap();
        assert!((fit.slope - 2.0).abs() < 1e-12);
        assert!((fit.intercept - 1.0).abs() < 1e-12);
        assert!(fit.max_abs_residual < 1e-12);
        assert!(fit.slope_se.unwrap() < 1e-12);
    }

    #[test]
    fn singular_design_gives_none() {
        assert!(fit_line(&[1.0, 1.0, 1.0], &[0.0, 1.0, 2.0], None).is_none());
    }
}
