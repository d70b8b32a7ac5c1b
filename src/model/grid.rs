//! The sample grid of a run: `n_samples` instants `t_k = k / sample_rate_hz` [s],
//! `k = 0..n_samples`, starting at t = 0. Excitations are sampled on it and every output
//! channel has one value per grid instant.

use std::ops::Range;

/// What an excitation needs to know about the run it drives.
#[derive(Debug, Clone, Copy)]
pub struct Grid {
    /// Number of samples, t_k = k / sample_rate_hz for k = 0..n.
    pub n_samples: usize,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
}

impl Grid {
    /// Duration from the first to the last sample [s].
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        (self.n_samples.saturating_sub(1)) as f64 / self.sample_rate_hz
    }

    /// Half the sample rate [Hz].
    pub(super) fn nyquist_hz(&self) -> f64 {
        self.sample_rate_hz / 2.0
    }
}

/// A span of time [s], both ends included; an end not given is open.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimeWindow {
    pub from_s: Option<f64>,
    pub to_s: Option<f64>,
}

impl TimeWindow {
    /// The rows of the increasing times `t` within the window.
    #[must_use]
    pub fn rows_of(&self, t: &[f64]) -> Range<usize> {
        let start = self.from_s.map_or(0, |a| t.partition_point(|x| *x < a));
        let end = self
            .to_s
            .map_or(t.len(), |b| t.partition_point(|x| *x <= b));
        start..end.max(start)
    }
}

impl Grid {
    /// The instant of sample `k` [s], as every derived `t` channel computes it.
    #[must_use]
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.sample_rate_hz
    }

    /// The samples whose instants lie in `window`, found without materialising the
    /// times: the rows [`TimeWindow::rows_of`] finds in the `t` channel, since both compare
    /// [`Grid::time`].
    #[must_use]
    pub fn window(&self, window: TimeWindow) -> Range<usize> {
        let n = self.n_samples;
        // The first sample not before `a` (after `b` for the end), from an estimate
        // moved by the exact comparison.
        let first_where = |keep: &dyn Fn(f64) -> bool, estimate: f64| {
            let mut k = if estimate.is_nan() {
                0
            } else {
                (estimate.max(0.0) as usize).min(n)
            };
            while k > 0 && !keep(self.time(k - 1)) {
                k -= 1;
            }
            while k < n && keep(self.time(k)) {
                k += 1;
            }
            k
        };
        let fs = self.sample_rate_hz;
        let start = window.from_s.map_or(0, |a| first_where(&|t| t < a, a * fs));
        let end = window.to_s.map_or(n, |b| first_where(&|t| t <= b, b * fs));
        start..end.max(start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The oracle is a binary search of the materialised times.
        #[test]
        fn a_window_is_the_rows_a_search_of_the_times_finds(
            n in 0usize..3000,
            rate in prop_oneof![Just(60.0), Just(1000.0), 1.0f64..5000.0],
            from in proptest::option::of(-1.0f64..4.0),
            to in proptest::option::of(-1.0f64..4.0),
        ) {
            let grid = Grid { n_samples: n, sample_rate_hz: rate };
            let t: Vec<f64> = (0..n).map(|k| grid.time(k)).collect();
            let window = TimeWindow { from_s: from, to_s: to };
            prop_assert_eq!(grid.window(window), window.rows_of(&t));
        }
    }

    #[test]
    fn the_window_is_inclusive_and_empty_when_nothing_falls_in_it() {
        let t: Vec<f64> = (0..=10).map(f64::from).collect();
        let rows = |from_s, to_s| TimeWindow { from_s, to_s }.rows_of(&t);
        assert_eq!(rows(Some(2.0), Some(4.0)), 2..5);
        assert_eq!(rows(Some(2.5), None), 3..11);
        assert_eq!(rows(None, Some(-1.0)), 0..0);
        assert_eq!(rows(Some(20.0), Some(30.0)), 11..11);
    }

    #[test]
    fn a_window_on_a_sample_instant_includes_it_at_both_ends() {
        let grid = Grid {
            n_samples: 10_001,
            sample_rate_hz: 1000.0,
        };
        let window = |from_s, to_s| grid.window(TimeWindow { from_s, to_s });
        assert_eq!(window(Some(0.3), Some(0.301)), 300..302);
        assert_eq!(window(Some(20.0), None), 10_001..10_001);
        assert_eq!(window(None, Some(-1.0)), 0..0);
    }
}
