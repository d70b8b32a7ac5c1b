//! Gaps in a measured channel: frames where Tracker has no mark for that track, stored as
//! NaN (the unsprung marker hidden by the wheel arch, or not clicked in some frames).
//!
//! A channel with gaps is analysed on its **longest gap-free stretch**, and nothing is
//! interpolated: the wheel-hop period of the bench (≈ 50 ms) is three frames at 60 fps, so
//! a straight line across even a two-frame gap would cut into the very motion the
//! unsprung track is read for. [`Gaps`] reports what was missing and which stretch was
//! read; the times of the stretch are those of the record, so its results line up with
//! the other channel's.

use std::ops::Range;

use serde::Serialize;

/// What was missing from a channel, and the stretch that was analysed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gaps {
    /// Runs of consecutive missing samples.
    pub gaps: usize,
    /// Missing samples in all.
    pub missing_samples: usize,
    /// First and last time of the analysed stretch (s).
    pub stretch_start_s: f64,
    pub stretch_end_s: f64,
    /// Samples in the analysed stretch.
    pub stretch_samples: usize,
}

/// The longest run of finite values of `z` (the first of equally long ones); empty when
/// `z` has none.
#[must_use]
pub fn longest_stretch(z: &[f64]) -> Range<usize> {
    let mut best = 0..0;
    let mut start = 0;
    for (i, v) in z.iter().enumerate() {
        if !v.is_finite() {
            start = i + 1;
        } else if i + 1 - start > best.len() {
            best = start..i + 1;
        }
    }
    best
}

/// The gaps of `z` (sampled at `t`) and its longest gap-free stretch; `None` when `z` has
/// no gap or no finite value at all.
#[must_use]
pub fn find_gaps(t: &[f64], z: &[f64]) -> Option<(Gaps, Range<usize>)> {
    let missing_samples = z.iter().filter(|v| !v.is_finite()).count();
    let stretch = longest_stretch(z);
    if missing_samples == 0 || stretch.is_empty() {
        return None;
    }
    let gaps = z
        .iter()
        .enumerate()
        .filter(|&(i, v)| !v.is_finite() && (i == 0 || z[i - 1].is_finite()))
        .count();
    let summary = Gaps {
        gaps,
        missing_samples,
        stretch_start_s: *t.get(stretch.start)?,
        stretch_end_s: *t.get(stretch.end - 1)?,
        stretch_samples: stretch.len(),
    };
    Some((summary, stretch))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_longest_gap_free_stretch() {
        let n = f64::NAN;
        assert_eq!(longest_stretch(&[n, 1.0, 2.0, n, 3.0, 4.0, 5.0, n]), 4..7);
        assert_eq!(longest_stretch(&[1.0, 2.0, n, 3.0, 4.0]), 0..2);
        assert_eq!(longest_stretch(&[n, n]), 0..0);
        assert_eq!(longest_stretch(&[1.0, 2.0]), 0..2);
    }

    #[test]
    fn counts_gaps_and_missing_samples() {
        let n = f64::NAN;
        let t: Vec<f64> = (0..8).map(f64::from).collect();
        let (gaps, stretch) = find_gaps(&t, &[n, n, 1.0, 2.0, n, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!(stretch, 5..8);
        assert_eq!(
            gaps,
            Gaps {
                gaps: 2,
                missing_samples: 3,
                stretch_start_s: 5.0,
                stretch_end_s: 7.0,
                stretch_samples: 3
            }
        );
        assert!(find_gaps(&t[..2], &[1.0, 2.0]).is_none());
        assert!(find_gaps(&t[..2], &[n, n]).is_none());
    }
}
