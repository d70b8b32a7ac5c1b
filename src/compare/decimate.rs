//! Peak-preserving decimation for display: each bucket keeps its minimum and maximum in
//! time order, so every peak and trough of the full series survives.

/// Indices to keep so that about `points` samples remain (all when there are fewer).
#[must_use]
pub fn min_max_indices(y: &[f64], points: usize) -> Vec<usize> {
    let n = y.len();
    if n <= points.max(2) {
        return (0..n).collect();
    }
    let buckets = (points / 2).max(1);
    let mut out = Vec::with_capacity(buckets * 2 + 2);
    for b in 0..buckets {
        let lo = b * n / buckets;
        let hi = ((b + 1) * n / buckets).max(lo + 1);
        let (mut i_min, mut i_max) = (lo, lo);
        for i in lo..hi {
            if y[i] < y[i_min] {
                i_min = i;
            }
            if y[i] > y[i_max] {
                i_max = i;
            }
        }
        let (first, second) = if i_min <= i_max {
            (i_min, i_max)
        } else {
            (i_max, i_min)
        };
        out.push(first);
        if second != first {
            out.push(second);
        }
    }
    if out.last() != Some(&(n - 1)) {
        out.push(n - 1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_extremes_and_the_budget() {
        let y: Vec<f64> = (0..100_000).map(|k| (k as f64 * 0.001).sin()).collect();
        let keep = min_max_indices(&y, 2000);
        assert!(keep.len() <= 2002);
        assert!(keep.windows(2).all(|w| w[0] < w[1]));
        let max_kept = keep.iter().map(|&i| y[i]).fold(f64::MIN, f64::max);
        let max_all = y.iter().copied().fold(f64::MIN, f64::max);
        assert_eq!(max_kept, max_all);
    }

    #[test]
    fn short_series_are_kept_whole() {
        assert_eq!(min_max_indices(&[1.0, 2.0, 3.0], 2000), vec![0, 1, 2]);
    }
}
