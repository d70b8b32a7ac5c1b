//! `sin` and `cos` of one argument together, several times cheaper than the C library's
//! `sincos`, for the adaptive integrator, which evaluates a smooth road at every stage.
//!
//! The argument is reduced to `r = x − k·π/2` with `|r| ≤ π/4` (Cody–Waite: π/2 split into
//! three parts, the first two with short mantissas so `k·part` is exact for `|k| < 2²⁰`),
//! then `sin r` and `cos r` are their Taylor polynomials through `r¹⁵` and `r¹⁶` (summed in
//! Estrin's order, for a short dependency chain), whose
//! truncation error on `|r| ≤ π/4` is below 5e-17, and the quadrant `k mod 4` picks signs
//! and order. Results are within a few 1e-16 of the correctly rounded values. Arguments
//! beyond [`REDUCTION_LIMIT_RAD`], and non-finite ones, go to the standard library.

/// Largest |x| reduced here [rad]; `k` stays below 2²⁰ so the reduction is exact.
pub const REDUCTION_LIMIT_RAD: f64 = 1.0e6;

/// π/2 in three parts (their sum is within 1e-37 of it): the first two have 33
/// significant bits, the third is the rest.
const FRAC_PI_2_HI: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const FRAC_PI_2_MID: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const FRAC_PI_2_LO: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);

/// 1.5·2⁵²: adding and subtracting it rounds a double below 2⁵¹ to the nearest integer,
/// which then sits in the low mantissa bits of the sum.
const ROUNDING_SHIFT: f64 = 6_755_399_441_055_744.0;

/// `(sin x, cos x)`.
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > REDUCTION_LIMIT_RAD {
        return x.sin_cos();
    }
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUNDING_SHIFT;
    let k = shifted - ROUNDING_SHIFT;
    let quadrant = shifted.to_bits() & 3;
    let r = ((x - k * FRAC_PI_2_HI) - k * FRAC_PI_2_MID) - k * FRAC_PI_2_LO;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let sin = r + r * r2 * sin_series(r2, r4, r8);
    let cos = 1.0 + r2 * cos_series(r2, r4, r8);
    match quadrant {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

/// `(sin r − r)/r³` as a polynomial in `u = r²` (`u2 = u²`, `u4 = u⁴`): the Taylor terms
/// −1/3!, 1/5!, …, −1/15!, summed in Estrin's order, a shallower dependency chain than
/// Horner's rule.
#[inline(always)]
fn sin_series(u: f64, u2: f64, u4: f64) -> f64 {
    let p01 = -1.0 / 6.0 + u * (1.0 / 120.0);
    let p23 = -1.0 / 5_040.0 + u * (1.0 / 362_880.0);
    let p45 = -1.0 / 39_916_800.0 + u * (1.0 / 6_227_020_800.0);
    let p6 = -1.0 / 1_307_674_368_000.0;
    (p01 + u2 * p23) + u4 * (p45 + u2 * p6)
}

/// `(cos r − 1)/r²` as a polynomial in `u = r²`: the Taylor terms −1/2!, 1/4!, …, 1/16!,
/// in Estrin's order.
#[inline(always)]
fn cos_series(u: f64, u2: f64, u4: f64) -> f64 {
    let p01 = -0.5 + u * (1.0 / 24.0);
    let p23 = -1.0 / 720.0 + u * (1.0 / 40_320.0);
    let p45 = -1.0 / 3_628_800.0 + u * (1.0 / 479_001_600.0);
    let p67 = -1.0 / 87_178_291_200.0 + u * (1.0 / 20_922_789_888_000.0);
    (p01 + u2 * p23) + u4 * (p45 + u2 * p67)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn worst_error(points: impl Iterator<Item = f64>) -> f64 {
        points
            .map(|x| {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                (s - s0).abs().max((c - c0).abs())
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn agrees_with_the_standard_library_to_a_few_ulps() {
        // Small arguments, the quadrant edges, and a long run of road phases.
        let small = (0..20_000).map(|i| f64::from(i - 10_000) * 1.7e-4);
        assert!(worst_error(small) < 4e-16);
        let edges = (0..400).flat_map(|k| {
            let x = f64::from(k) * std::f64::consts::FRAC_PI_4;
            [x - 1e-12, x, x + 1e-12, -x]
        });
        assert!(worst_error(edges) < 4e-16);
        let long = (0..200_000).map(|i| f64::from(i) * 4.999_1);
        let worst = worst_error(long);
        // Reduction near 1e6 rad loses at most ~|x|·1e-22; the polynomials a few ulps.
        assert!(worst < 6e-16, "{worst}");
    }

    #[test]
    fn large_and_non_finite_arguments_fall_back_to_the_standard_library() {
        for x in [2e6, -3.3e9, 1e300] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        assert!(sin_cos(f64::INFINITY).0.is_nan());
    }
}
