//! The time base: frame interval statistics from the file's `t` column and, when
//! justified, rebuilt times.
//!
//! Rows are frames, so a row's position among the data rows (dropped rows included) is
//! its frame number `n`. Tracker's formatted export rounds `t` to 1 ms, which makes a
//! 60 fps step read 0.016 or 0.017 s; when the steps are uniform apart from that
//! rounding, `t` is rebuilt as `t0 + n·Δt`: at the standard video rate whose exact
//! frame times reproduce every rounded time best (and within 1 ms), otherwise with the
//! step `span / frames`.

use super::diagnostics::TimeRecompute;

/// Standard video rates (frames per second) the interval is snapped to.
const STANDARD_RATES: &[f64] = &[60.0, 60_000.0 / 1001.0, 30.0, 120.0, 240.0];
/// Step deviation still called uniform for times rounded to 1 ms (s); also the largest
/// distance allowed between a rebuilt time and the file's rounded time.
const ROUNDED_TOLERANCE_S: f64 = 1e-3 + 1e-9;
/// Step deviation still called uniform otherwise, relative to the median step.
const RELATIVE_TOLERANCE: f64 = 0.01;

/// Findings about the file's times.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeBase {
    pub frame_interval_s: f64,
    pub max_deviation_s: f64,
    pub uniform: bool,
    pub rounded_to_ms: bool,
    pub recompute: Option<TimeRecompute>,
}

fn median(mut values: Vec<f64>) -> f64 {
    let mid = values.len() / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// Frame number, on a grid of `fps` starting at 0 s, nearest to time `t0`. Tracker's
/// times count frames from the clip start, so the first time lies on that grid.
fn grid_start(t0: f64, fps: f64) -> f64 {
    (t0 * fps).round()
}

/// The standard rate whose exact frame times agree with every rounded time of the file
/// within 1 ms, and best among those (smallest largest disagreement).
fn standard_rate(t: &[f64], frames: &[usize]) -> Option<f64> {
    let first = frames[0];
    let worst_error = |fps: f64| {
        let start = grid_start(t[0], fps);
        t.iter()
            .zip(frames)
            .map(|(&v, &n)| ((start + (n - first) as f64) / fps - v).abs())
            .fold(0.0, f64::max)
    };
    STANDARD_RATES
        .iter()
        .map(|&fps| (fps, worst_error(fps)))
        .filter(|&(_, error)| error <= ROUNDED_TOLERANCE_S)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(fps, _)| fps)
}

fn is_whole_ms(t: f64) -> bool {
    let ms = t * 1000.0;
    (ms - ms.round()).abs() < 1e-6
}

/// Measures the time steps of `t` (seconds, strictly increasing, at least two values)
/// taken at frame numbers `frames`, and rewrites `t` when `fps` is given or the rounded
/// times are uniform.
pub fn regularise(t: &mut [f64], frames: &[usize], fps: Option<f64>) -> TimeBase {
    let steps = || {
        t.windows(2)
            .zip(frames.windows(2))
            .map(|(t, n)| (t[1] - t[0], (n[1] - n[0]) as f64))
    };
    let interval = median(steps().map(|(dt, dn)| dt / dn).collect());
    let max_deviation_s = steps()
        .map(|(dt, dn)| (dt - dn * interval).abs())
        .fold(0.0, f64::max);
    let rounded_to_ms = t.iter().all(|&v| is_whole_ms(v));
    let tolerance = if rounded_to_ms {
        ROUNDED_TOLERANCE_S
    } else {
        RELATIVE_TOLERANCE * interval
    };
    let uniform = max_deviation_s <= tolerance;

    let (first_frame, last_frame) = (frames[0], frames[frames.len() - 1]);
    let (t0, span) = (t[0], t[t.len() - 1] - t[0]);
    let frame_count = (last_frame - first_frame) as f64;
    let recompute = match fps {
        Some(fps) => Some(TimeRecompute::FpsOption { fps }),
        None if rounded_to_ms && uniform => Some(match standard_rate(t, frames) {
            Some(fps) => TimeRecompute::SnappedRate { fps },
            None => TimeRecompute::UniformSpan {
                frame_interval_s: span / frame_count,
            },
        }),
        None => None,
    };
    for (v, &n) in t.iter_mut().zip(frames) {
        let n = (n - first_frame) as f64;
        match recompute {
            Some(TimeRecompute::FpsOption { fps }) => *v = n / fps,
            Some(TimeRecompute::SnappedRate { fps }) => *v = (grid_start(t0, fps) + n) / fps,
            Some(TimeRecompute::UniformSpan { .. }) => *v = t0 + span * (n / frame_count),
            None => {}
        }
    }
    TimeBase {
        frame_interval_s: interval,
        max_deviation_s,
        uniform,
        rounded_to_ms,
        recompute,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Times of frames `0..count` at `fps`, rounded to 1 ms as Tracker formats them.
    fn formatted(fps: f64, count: usize) -> Vec<f64> {
        (0..count)
            .map(|n| (n as f64 / fps * 1000.0).round() / 1000.0)
            .collect()
    }

    #[test]
    fn snaps_rounded_60_fps_times_to_exact_sixtieths() {
        let mut t = formatted(60.0, 181);
        let frames: Vec<usize> = (0..181).collect();
        let base = regularise(&mut t, &frames, None);
        assert!(base.rounded_to_ms && base.uniform);
        assert_eq!(
            base.recompute,
            Some(TimeRecompute::SnappedRate { fps: 60.0 })
        );
        assert!((base.frame_interval_s - 0.017).abs() < 1e-12);
        assert!((base.max_deviation_s - 0.001).abs() < 1e-9);
        assert!(t.iter().enumerate().all(|(n, &v)| v == n as f64 / 60.0));
    }

    #[test]
    fn tells_59_94_from_60_fps() {
        let mut t = formatted(60_000.0 / 1001.0, 600);
        let frames: Vec<usize> = (0..600).collect();
        let base = regularise(&mut t, &frames, None);
        assert_eq!(
            base.recompute,
            Some(TimeRecompute::SnappedRate {
                fps: 60_000.0 / 1001.0
            })
        );
    }

    #[test]
    fn snaps_a_short_clip_and_puts_a_late_start_on_the_frame_grid() {
        let mut t: Vec<f64> = formatted(60.0, 20).split_off(5);
        let frames: Vec<usize> = (5..20).collect();
        let base = regularise(&mut t, &frames, None);
        assert_eq!(
            base.recompute,
            Some(TimeRecompute::SnappedRate { fps: 60.0 })
        );
        assert_eq!(t[0], 5.0 / 60.0);
        assert_eq!(t[14], 19.0 / 60.0);
    }

    #[test]
    fn does_not_snap_a_rate_slightly_off_standard_over_a_long_clip() {
        let mut t = formatted(59.97, 600);
        let frames: Vec<usize> = (0..600).collect();
        let base = regularise(&mut t, &frames, None);
        assert!(matches!(
            base.recompute,
            Some(TimeRecompute::UniformSpan { .. })
        ));
    }

    #[test]
    fn keeps_a_non_standard_rate_but_spreads_it_evenly() {
        let mut t = formatted(47.0, 100);
        let frames: Vec<usize> = (0..100).collect();
        let last = t[99];
        let base = regularise(&mut t, &frames, None);
        assert!(matches!(
            base.recompute,
            Some(TimeRecompute::UniformSpan { .. })
        ));
        assert_eq!(t[99], last);
        assert!((t[50] - last * 50.0 / 99.0).abs() < 1e-12);
    }

    #[test]
    fn leaves_full_precision_times_alone() {
        let original: Vec<f64> = (0..20).map(|n| n as f64 * 0.016_683_35).collect();
        let mut t = original.clone();
        let frames: Vec<usize> = (0..20).collect();
        let base = regularise(&mut t, &frames, None);
        assert!(!base.rounded_to_ms && base.uniform && base.recompute.is_none());
        assert_eq!(t, original);
    }

    #[test]
    fn reports_irregular_steps() {
        let mut t = vec![0.0, 0.017, 0.033, 0.1, 0.117];
        let base = regularise(&mut t, &[0, 1, 2, 3, 4], None);
        assert!(!base.uniform && base.recompute.is_none());
        assert!((base.max_deviation_s - (0.067 - 0.017)).abs() < 1e-9);
    }

    #[test]
    fn measures_per_frame_steps_across_dropped_rows() {
        let mut t = vec![0.0, 0.05, 0.067, 0.083, 0.1];
        let base = regularise(&mut t, &[0, 3, 4, 5, 6], None);
        assert!((base.frame_interval_s - 0.017).abs() < 1e-12);
        assert!(base.uniform);
        assert_eq!(t[1], 3.0 / 60.0);
    }

    #[test]
    fn the_fps_option_counts_frames_from_the_first_kept_row() {
        let mut t = vec![0.5, 0.6, 0.9];
        let base = regularise(&mut t, &[2, 3, 6], Some(10.0));
        assert_eq!(base.recompute, Some(TimeRecompute::FpsOption { fps: 10.0 }));
        assert_eq!(t, [0.0, 0.1, 0.4]);
    }
}
