//! Axis ranges and "nice" tick positions (steps of 1, 2 or 5 times a power of ten).

/// Tick positions covering `[lo, hi]` with about `target` intervals, and the padded range
/// they span.
#[must_use]
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64, f64) {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - pad, hi + pad)
    };
    let raw = (hi - lo) / target.max(1) as f64;
    let power = 10f64.powf(raw.log10().floor());
    let ratio = raw / power;
    let multiple = if ratio < 1.5 {
        1.0
    } else if ratio < 3.0 {
        2.0
    } else if ratio < 7.0 {
        5.0
    } else {
        10.0
    };
    let step = multiple * power;
    let first = (lo / step).floor() * step;
    let last = (hi / step).ceil() * step;
    let count = ((last - first) / step).round() as usize;
    // Rounded to the step's decimals so labels and positions carry no 0.30000000000000004.
    let ticks = (0..=count)
        .map(|i| ((first / step).round() + i as f64) * step)
        .collect();
    (ticks, first, last)
}

/// Decade ticks covering `[lo, hi]` (both > 0) and the range they span.
#[must_use]
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, f64, f64) {
    let lo_exp = lo.max(f64::MIN_POSITIVE).log10().floor() as i32;
    let hi_exp = hi.max(lo * 10.0).log10().ceil() as i32;
    let ticks = (lo_exp..=hi_exp).map(|e| 10f64.powi(e)).collect();
    (ticks, 10f64.powi(lo_exp), 10f64.powi(hi_exp))
}

/// A tick label with as few digits as the step needs.
#[must_use]
pub fn label(value: f64, step: f64) -> String {
    if value == 0.0 {
        return "0".into();
    }
    let magnitude = value.abs();
    if !(1e-3..1e5).contains(&magnitude) {
        let s = format!("{value:.1e}");
        return s.replace("e", "×10^").replace(".0×", "×");
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    format!("{value:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let (t, lo, hi) = linear_ticks(-0.099, 0.18, 5);
        assert!(lo <= -0.099 && hi >= 0.18);
        let step = t[1] - t[0];
        assert!((step - 0.05).abs() < 1e-12, "{t:?}");
        assert_eq!(label(t[1], step), "-0.05");
    }

    #[test]
    fn a_flat_range_still_gets_ticks() {
        let (t, lo, hi) = linear_ticks(0.37, 0.37, 5);
        assert!(lo < 0.37 && hi > 0.37 && t.len() >= 2);
    }

    #[test]
    fn log_ticks_are_decades() {
        let (t, lo, hi) = log_ticks(0.1, 20.0);
        assert_eq!(t, vec![0.1, 1.0, 10.0, 100.0]);
        assert_eq!((lo, hi), (0.1, 100.0));
    }
}
