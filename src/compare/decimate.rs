//! Peak-preserving decimation for display: each bucket keeps its minimum and maximum in
//! time order, so every peak and trough of the full series survives.

/// Indices to keep so that about `points` samples remain (all when there are fewer).
#[must_use]
pub fn min_max_indices(y: &[f64], points: usize) -> Vec<usize> {
    let n = y.len();
    if n <= points.max(2) {
        return (0..n).collect();
    }
    min_max_rows(&[y], 0..n, (points / 2).max(1))
}

/// Rows of `range` to keep so that every signal keeps its minimum and maximum of each of
/// `buckets` equal parts of the range, in row order without repeats, and the range's last
/// row: at most `2·signals·buckets + 1` rows. Rows are shared by all signals (one time
/// column), so each signal's extremes over the range are kept exactly. NaN never wins a
/// comparison, so a bucket of NaN keeps its first row.
#[must_use]
pub fn min_max_rows(
    signals: &[&[f64]],
    range: std::ops::Range<usize>,
    buckets: usize,
) -> Vec<usize> {
    let (lo, n) = (range.start, range.len());
    if n == 0 {
        return Vec::new();
    }
    let buckets = buckets.clamp(1, n);
    let mut out = Vec::with_capacity(buckets * 2 * signals.len().max(1) + 1);
    let mut bucket = Vec::with_capacity(2 * signals.len());
    for b in 0..buckets {
        let start = lo + b * n / buckets;
        let end = (lo + (b + 1) * n / buckets).max(start + 1);
        bucket.clear();
        for y in signals {
            let (mut i_min, mut i_max) = (start, start);
            for i in start..end {
                if y[i] < y[i_min] {
                    i_min = i;
                }
                if y[i] > y[i_max] {
                    i_max = i;
                }
            }
            bucket.extend([i_min, i_max]);
        }
        if signals.is_empty() {
            bucket.push(start);
        }
        bucket.sort_unstable();
        bucket.dedup();
        out.extend_from_slice(&bucket);
    }
    let last = range.end - 1;
    if out.last() != Some(&last) {
        out.push(last);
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
    fn rows_keep_every_signals_extremes_of_every_bucket_within_the_range() {
        let a: Vec<f64> = (0..10_000).map(|k| (k as f64 * 0.0123).sin()).collect();
        let b: Vec<f64> = (0..10_000).map(|k| ((k * 7919) % 10_007) as f64).collect();
        let rows = min_max_rows(&[&a, &b], 2_000..9_000, 50);
        assert!(rows.len() <= 2 * 2 * 50 + 1);
        assert!(rows.windows(2).all(|w| w[0] < w[1]));
        assert!(rows.iter().all(|r| (2_000..9_000).contains(r)));
        assert_eq!(rows.last(), Some(&8_999));
        // Each bucket's extremes, found here by sorting the bucket, are among the rows.
        for bucket in 0..50 {
            let (s, e) = (
                2_000 + bucket * 7_000 / 50,
                2_000 + (bucket + 1) * 7_000 / 50,
            );
            for y in [&a, &b] {
                let mut idx: Vec<usize> = (s..e).collect();
                idx.sort_by(|i, j| y[*i].total_cmp(&y[*j]));
                let (min, max) = (y[idx[0]], y[idx[idx.len() - 1]]);
                assert!(rows.iter().any(|r| y[*r] == min && (s..e).contains(r)));
                assert!(rows.iter().any(|r| y[*r] == max && (s..e).contains(r)));
            }
        }
        assert!(min_max_rows(&[&a], 5..5, 10).is_empty());
    }

    #[test]
    fn short_series_are_kept_whole() {
        assert_eq!(min_max_indices(&[1.0, 2.0, 3.0], 2000), vec![0, 1, 2]);
    }
}
