//! Small-sample statistics of repeated measurements: mean, sample standard deviation, the
//! Student-t 95 % interval of the mean, and the median with the MAD-based robust SD.
//!
//! Values keep the unit they come in (Hz, a damping ratio, m); every result has it too,
//! except the t quantile, which is dimensionless.
//!
//! **The t quantile.** [`t_975`] is the 97.5 % quantile of Student's t with ν ≥ 1 degrees
//! of freedom, the factor of a two-sided 95 % interval. It solves F(t) = 0.975 for the
//! distribution function F(t) = 1 − ½·I_x(ν/2, ½), x = ν/(ν + t²), with I the regularized
//! incomplete beta function, evaluated by its continued fraction (modified Lentz) and
//! ln Γ by Stirling's series after shifting the argument past 15 (error below 1e-13).
//! Newton's method starts at the normal quantile 1.96, below every t quantile; F is
//! concave for t > 0, so the iterates rise monotonically to the root. The result is good
//! to about 1e-12 relative (the tests check the table values to 1e-5). For ν above 10⁷ the
//! normal quantile is returned, within 2.5e-7 relative of t.

use crate::analysis::stats::median as median_in_place;
use serde::Serialize;

/// The 97.5 % quantile of the standard normal distribution.
pub const Z_975: f64 = 1.959_963_984_540_054;

/// Degrees of freedom beyond which [`t_975`] returns [`Z_975`].
const NORMAL_DF: f64 = 1e7;

/// The factor from the median absolute deviation to the SD of a normal law.
pub const MAD_TO_SD: f64 = 1.4826;

/// ln Γ(x) for x > 0.
fn ln_gamma(x: f64) -> f64 {
    let mut shift = 0.0;
    let mut z = x;
    while z < 15.0 {
        shift += z.ln();
        z += 1.0;
    }
    let inv = 1.0 / z;
    let inv2 = inv * inv;
    let series = inv * (1.0 / 12.0 - inv2 * (1.0 / 360.0 - inv2 * (1.0 / 1260.0 - inv2 / 1680.0)));
    (z - 0.5) * z.ln() - z + 0.5 * (2.0 * std::f64::consts::PI).ln() + series - shift
}

/// The continued fraction 1 + d₁/(1 + d₂/(1 + …)) of I_x(a, b), by modified Lentz.
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut f = 1.0;
    let mut c = 1.0;
    let mut d = 0.0;
    for j in 1..=2000_u32 {
        let m = f64::from(j / 2);
        let coefficient = if j % 2 == 1 {
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0))
        } else {
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m))
        };
        d = 1.0 + coefficient * d;
        if d.abs() < TINY {
            d = TINY;
        }
        d = 1.0 / d;
        c = 1.0 + coefficient / c;
        if c.abs() < TINY {
            c = TINY;
        }
        let step = c * d;
        f *= step;
        if (step - 1.0).abs() < 1e-15 {
            break;
        }
    }
    f
}

/// The regularized incomplete beta function I_x(a, b), given x and 1 − x (passed apart so
/// that x near 1 loses no digits).
fn incomplete_beta(x: f64, one_minus_x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if one_minus_x <= 0.0 {
        return 1.0;
    }
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(one_minus_x, x, b, a);
    }
    let ln_front =
        a * x.ln() + b * one_minus_x.ln() - ln_gamma(a) - ln_gamma(b) + ln_gamma(a + b) - a.ln();
    ln_front.exp() / beta_fraction(x, a, b)
}

/// Upper tail P(T > t) of Student's t with `df` degrees of freedom, for t ≥ 0.
fn t_upper_tail(t: f64, df: f64) -> f64 {
    let t2 = t * t;
    0.5 * incomplete_beta(df / (df + t2), t2 / (df + t2), 0.5 * df, 0.5)
}

/// Density of Student's t with `df` degrees of freedom.
fn t_density(t: f64, df: f64) -> f64 {
    let ln = ln_gamma(0.5 * (df + 1.0))
        - ln_gamma(0.5 * df)
        - 0.5 * (df * std::f64::consts::PI).ln()
        - 0.5 * (df + 1.0) * (t * t / df).ln_1p();
    ln.exp()
}

/// The 97.5 % quantile of Student's t with `df` ≥ 1 degrees of freedom (see the module
/// documentation); `None` for df < 1 or a non-finite df.
#[must_use]
pub fn t_975(df: f64) -> Option<f64> {
    if !(df.is_finite() && df >= 1.0) {
        return None;
    }
    if df > NORMAL_DF {
        return Some(Z_975);
    }
    let mut t = Z_975;
    for _ in 0..200 {
        let step = (t_upper_tail(t, df) - 0.025) / t_density(t, df);
        t += step;
        if step.abs() <= 1e-13 * t {
            break;
        }
    }
    Some(t)
}

/// Arithmetic mean; `None` for no values.
#[must_use]
pub fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Sample standard deviation (divisor n − 1); `None` for fewer than two values.
#[must_use]
pub fn sample_sd(values: &[f64]) -> Option<f64> {
    let m = mean(values)?;
    (values.len() >= 2).then(|| {
        let ss: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
        (ss / (values.len() - 1) as f64).sqrt()
    })
}

/// The 95 % interval of the mean, mean ± t₀.₉₇₅(n − 1)·s/√n; `None` for fewer than two
/// values.
#[must_use]
pub fn ci95_of_mean(values: &[f64]) -> Option<(f64, f64)> {
    let m = mean(values)?;
    let s = sample_sd(values)?;
    let half = t_975((values.len() - 1) as f64)? * s / (values.len() as f64).sqrt();
    Some((m - half, m + half))
}

/// Median; `None` for no values.
#[must_use]
pub fn median(values: &[f64]) -> Option<f64> {
    median_in_place(&mut values.to_vec())
}

/// Robust standard deviation, [`MAD_TO_SD`] × the median absolute deviation from the
/// median (that of a normal law, unmoved by a few outliers); `None` for no values.
#[must_use]
pub fn robust_sd(values: &[f64]) -> Option<f64> {
    let m = median(values)?;
    let mut deviations: Vec<f64> = values.iter().map(|v| (v - m).abs()).collect();
    median_in_place(&mut deviations).map(|mad| MAD_TO_SD * mad)
}

/// The estimate of a quantity from repeated runs, in the quantity's unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Values it is made of.
    pub n: usize,
    pub mean: f64,
    /// Sample SD; `None` for one value.
    pub sd: Option<f64>,
    /// 95 % interval of the mean (Student t); `None` for one value.
    pub ci95: Option<(f64, f64)>,
}

impl Estimate {
    /// The estimate of the finite `values` (others are left out); `None` when none is.
    #[must_use]
    pub fn of(values: &[f64]) -> Option<Self> {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        Some(Self {
            n: finite.len(),
            mean: mean(&finite)?,
            sd: sample_sd(&finite),
            ci95: ci95_of_mean(&finite),
        })
    }

    /// The estimate of the present values of `values`.
    #[must_use]
    pub fn of_present(values: impl IntoIterator<Item = Option<f64>>) -> Option<Self> {
        let present: Vec<f64> = values.into_iter().flatten().collect();
        Self::of(&present)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn t_quantiles_match_the_table_to_1e_5() {
        for (df, table) in [
            (1.0, 12.706_205),
            (2.0, 4.302_653),
            (4.0, 2.776_445),
            (9.0, 2.262_157),
            (29.0, 2.045_230),
            (120.0, 1.979_930),
        ] {
            let t = t_975(df).unwrap();
            assert!(close(t, table, 1e-5), "t({df}) = {t}, table {table}");
        }
    }

    #[test]
    fn t_quantiles_have_closed_forms_for_one_and_two_degrees_of_freedom() {
        // ν = 1 is Cauchy: t = tan(π·(0.975 − ½)); ν = 2: t = (2p − 1)/√(2p(1 − p)).
        let cauchy = (std::f64::consts::PI * 0.475).tan();
        assert!(close(t_975(1.0).unwrap(), cauchy, 1e-11));
        let p: f64 = 0.975;
        let two = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        assert!(close(t_975(2.0).unwrap(), two, 1e-11));
    }

    #[test]
    fn t_quantiles_fall_towards_the_normal_one() {
        let mut last = f64::INFINITY;
        for df in [1.0, 3.0, 10.0, 100.0, 1e3, 1e5, 1e7] {
            let t = t_975(df).unwrap();
            assert!(t < last && t > Z_975, "t({df}) = {t}");
            last = t;
        }
        assert!(close(t_975(1e5).unwrap(), Z_975, 2e-5));
        assert_eq!(t_975(1e8), Some(Z_975));
        assert_eq!(t_975(0.5), None);
        assert_eq!(t_975(f64::NAN), None);
    }

    #[test]
    fn a_small_sample_by_hand() {
        // 1.6, 1.7, 1.8, 1.9: mean 1.75; deviations ±0.15, ±0.05, so the sum of squares
        // is 2·0.0225 + 2·0.0025 = 0.05 and s = √(0.05/3); the interval is
        // 1.75 ± t(3)·s/√4 with the table's t(3) = 3.182446.
        let values = [1.6, 1.7, 1.8, 1.9];
        let s = (0.05_f64 / 3.0).sqrt();
        let half = 3.182_446 * s / 2.0;
        let e = Estimate::of(&values).unwrap();
        assert_eq!(e.n, 4);
        assert!(close(e.mean, 1.75, 1e-12));
        assert!(close(e.sd.unwrap(), s, 1e-12));
        let (lo, hi) = e.ci95.unwrap();
        assert!(close(lo, 1.75 - half, 1e-6) && close(hi, 1.75 + half, 1e-6));
    }

    #[test]
    fn one_value_has_no_spread_and_none_has_no_estimate() {
        let e = Estimate::of(&[2.47]).unwrap();
        assert_eq!((e.n, e.mean, e.sd, e.ci95), (1, 2.47, None, None));
        assert_eq!(Estimate::of(&[]), None);
        assert_eq!(Estimate::of(&[f64::NAN]), None);
        let e = Estimate::of_present([Some(1.0), None, Some(3.0)]).unwrap();
        assert_eq!((e.n, e.mean), (2, 2.0));
    }

    #[test]
    fn median_and_robust_sd_ignore_an_outlier() {
        // Median 1.73; absolute deviations 0.03, 0.01, 0, 0.02, 0.77 → MAD 0.02.
        let values = [1.70, 1.72, 1.73, 1.75, 2.50];
        assert!(close(median(&values).unwrap(), 1.73, 1e-12));
        assert!(close(robust_sd(&values).unwrap(), 1.4826 * 0.02, 1e-9));
        assert_eq!(median(&[]), None);
        assert_eq!(robust_sd(&[]), None);
    }
}
