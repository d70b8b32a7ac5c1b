//! The common time grid of a comparison and linear resampling onto it.

use serde::Serialize;

/// A uniform grid `t_k = start_s + k·step_s`, k = 0..n.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Grid {
    pub start_s: f64,
    pub step_s: f64,
    pub n: usize,
    /// How values were put on the grid.
    pub method: &'static str,
}

impl Grid {
    #[must_use]
    pub fn time(&self, k: usize) -> f64 {
        self.start_s + k as f64 * self.step_s
    }

    #[must_use]
    pub fn end_s(&self) -> f64 {
        self.time(self.n.saturating_sub(1))
    }

    #[must_use]
    pub fn times(&self) -> Vec<f64> {
        (0..self.n).map(|k| self.time(k)).collect()
    }
}

/// Most points of a common grid: the loaded traces are at most
/// `MAX_COMPARED_SAMPLES` (the service's) long, so a finer grid would only interpolate.
pub const MAX_GRID_POINTS: usize = 400_000;

/// The grid over the span every series covers, with step `step_s` (widened if the span
/// would need more than [`MAX_GRID_POINTS`]). `Err` names a series that leaves no overlap.
///
/// # Errors
/// The id of the first series whose span ends before the others start (or vice versa).
pub fn overlap_grid(spans: &[(&[f64], &str)], step_s: f64) -> Result<Grid, String> {
    let mut start = f64::NEG_INFINITY;
    let mut end = f64::INFINITY;
    for (t, id) in spans {
        let (first, last) = (t[0], t[t.len() - 1]);
        start = start.max(first);
        end = end.min(last);
        if end - start < step_s {
            return Err((*id).to_string());
        }
    }
    let mut step = step_s;
    let mut n = ((end - start) / step + 1e-9).floor() as usize + 1;
    if n > MAX_GRID_POINTS {
        step = (end - start) / (MAX_GRID_POINTS - 1) as f64;
        n = MAX_GRID_POINTS;
    }
    Ok(Grid {
        start_s: start,
        step_s: step,
        n,
        method: "linear interpolation onto the reference's smallest sample interval over the span all runs cover",
    })
}

/// Linear interpolation of (t, y) at the grid's times (t strictly increasing; the grid lies
/// inside its span).
#[must_use]
pub fn linear(t: &[f64], y: &[f64], grid: &Grid) -> Vec<f64> {
    let mut seg = 0;
    let last = t.len() - 1;
    (0..grid.n)
        .map(|k| {
            let x = grid.time(k);
            while seg + 1 < last && t[seg + 1] < x {
                seg += 1;
            }
            let (t0, t1) = (t[seg], t[seg + 1]);
            let w = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
            y[seg] + w * (y[seg + 1] - y[seg])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_a_line_exactly() {
        let t = [0.0, 0.5, 2.0, 3.0];
        let y: Vec<f64> = t.iter().map(|t| 2.0 * t + 1.0).collect();
        let grid = Grid {
            start_s: 0.25,
            step_s: 0.25,
            n: 11,
            method: "",
        };
        for (k, v) in linear(&t, &y, &grid).iter().enumerate() {
            assert!((v - (2.0 * grid.time(k) + 1.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn overlap_is_the_intersection_of_spans() {
        let a: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        let b: Vec<f64> = (0..=50).map(|k| 2.0 + k as f64 * 0.2).collect();
        let g = overlap_grid(&[(&a, "a"), (&b, "b")], 0.1).unwrap();
        assert!((g.start_s - 2.0).abs() < 1e-12);
        assert!((g.end_s() - 10.0).abs() < 1e-9);
        assert_eq!(g.n, 81);
    }
}
