//! Errors of a run against the reference on the common grid.

use serde::Serialize;

/// Error metrics of one run [in the channel's unit, except the ratios].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ErrorMetrics {
    /// Root-mean-square difference.
    pub rmse: f64,
    /// RMSE over the reference's range (max − min) [-]; 0 when the reference is flat.
    pub nrmse: f64,
    /// Coefficient of determination of the run as a prediction of the reference [-].
    pub r2: f64,
    /// Largest absolute difference.
    pub max_abs_error: f64,
    /// Points compared.
    pub points: usize,
}

/// Metrics of `run` against `reference`, sample by sample (equal lengths).
#[must_use]
pub fn error_metrics(reference: &[f64], run: &[f64]) -> ErrorMetrics {
    let n = reference.len().min(run.len()).max(1);
    let mean = reference.iter().sum::<f64>() / n as f64;
    let (mut ss_res, mut ss_tot, mut max_abs) = (0.0, 0.0, 0.0f64);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (r, y) in reference.iter().zip(run) {
        let e = y - r;
        ss_res += e * e;
        ss_tot += (r - mean) * (r - mean);
        max_abs = max_abs.max(e.abs());
        lo = lo.min(*r);
        hi = hi.max(*r);
    }
    let rmse = (ss_res / n as f64).sqrt();
    let range = hi - lo;
    ErrorMetrics {
        rmse,
        nrmse: if range > 0.0 { rmse / range } else { 0.0 },
        r2: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            0.0
        },
        max_abs_error: max_abs,
        points: reference.len().min(run.len()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_series_have_zero_error_and_unit_r2() {
        let y = [0.0, 1.0, 0.0, -1.0];
        let m = error_metrics(&y, &y);
        assert_eq!((m.rmse, m.max_abs_error, m.r2), (0.0, 0.0, 1.0));
    }

    #[test]
    fn a_constant_bias_shows_in_rmse_and_max_error() {
        let r = [0.0, 2.0, 0.0, -2.0];
        let y = [0.5, 2.5, 0.5, -1.5];
        let m = error_metrics(&r, &y);
        assert!((m.rmse - 0.5).abs() < 1e-15);
        assert!((m.nrmse - 0.125).abs() < 1e-15);
        assert!((m.r2 - (1.0 - 1.0 / 8.0)).abs() < 1e-15);
    }
}
