//! The grid points of a sweep: point `index` in row-major order (the last axis changes
//! fastest) as a parameter input, its simulation, and the sweep's W_k weighting.
//!
//! Axis values are in the SI unit of the parameter they set (`m_s` kg, `k_s` N/m, `c_s`
//! N·s/m, `f_c_s` N, …).

use super::spec::SweepSpec;
use crate::model::iso2631::WkFilter;
use crate::model::params::ParamSet;
use crate::model::spec::Simulation;
use std::ops::Range;

pub(super) fn set(p: &mut ParamSet, name: &str, v: f64) {
    match name {
        "m_s" => p.m_s = v,
        "m_u" => p.m_u = v,
        "k_s" => p.k_s = v,
        "c_s" => p.c_s = v,
        "k_t" => p.k_t = v,
        "c_t" => p.c_t = v,
        "f_c_s" => p.f_c_s = v,
        _ => p.f_c_u = v,
    }
}

pub(super) fn get(p: &ParamSet, name: &str) -> f64 {
    match name {
        "m_s" => p.m_s,
        "m_u" => p.m_u,
        "k_s" => p.k_s,
        "c_s" => p.c_s,
        "k_t" => p.k_t,
        "c_t" => p.c_t,
        "f_c_s" => p.f_c_s,
        _ => p.f_c_u,
    }
}

impl SweepSpec {
    /// The parameter input of grid point `index`.
    #[must_use]
    pub fn point(&self, index: usize) -> ParamSet {
        let mut p = ParamSet::from_parts(self.base.spec.params, self.base.terms);
        let mut rest = index;
        for (name, values) in self.axes.iter().rev() {
            set(&mut p, name, values[rest % values.len()]);
            rest /= values.len();
        }
        p
    }

    /// The W_k filter of the sweep: at full-car frequencies when scaled.
    #[must_use]
    pub fn weighting(&self) -> WkFilter {
        WkFilter::new(
            self.base.spec.step_s(),
            self.factors.map_or(1.0, |f| f.time),
        )
    }

    /// The simulation of point `index` (for stored traces).
    #[must_use]
    pub fn point_simulation(&self, index: usize) -> Simulation {
        let p = self.point(index);
        let mut sim = self.base.clone();
        // Every axis value was validated as the parameter it sets.
        if let Ok(params) = p.validate("") {
            sim.spec.params = params;
        }
        sim.terms = p.terms();
        sim
    }
}

impl SweepSpec {
    /// The work of one point, in point-samples: its samples when a metric needs the
    /// simulation, else 1 (a modal table).
    #[must_use]
    pub fn work_per_point(&self) -> u64 {
        if self.metrics.iter().any(|m| m.needs_simulation()) {
            self.base.spec.n_samples.max(1) as u64
        } else {
            1
        }
    }

    /// The grid split into consecutive parts of at most `max_work` point-samples each (at
    /// least one point a part), in point order: one part when the whole sweep fits.
    #[must_use]
    pub fn parts(&self, max_work: u64) -> Vec<Range<usize>> {
        let per = usize::try_from(max_work / self.work_per_point())
            .unwrap_or(usize::MAX)
            .max(1);
        (0..self.points)
            .step_by(per)
            .map(|start| start..(start + per).min(self.points))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::model::sweep::test_support;
    use serde_json::json;

    #[test]
    fn a_log_range_includes_both_ends_and_the_grid_is_row_major() {
        let spec = test_support::spec(
            json!({"k_s": {"from": 100, "to": 1000, "steps": 3, "scale": "log"}, "c_s": [4, 8]}),
        );
        assert_eq!(spec.points, 6);
        // `json!` orders an object's names: c_s then k_s, so k_s changes fastest.
        let ks: Vec<f64> = (0..6).map(|i| spec.point(i).k_s).collect();
        assert!((ks[1] - 316.227_766_016_837_9).abs() < 1e-9);
        assert_eq!((ks[0], ks[2], ks[3]), (100.0, 1000.0, 100.0));
        assert_eq!((spec.point(0).c_s, spec.point(3).c_s), (4.0, 8.0));
    }

    #[test]
    fn parts_cover_the_grid_in_order_within_their_work() {
        // 12 points of 1 001 samples: 5 points (10 005 point-samples) a part at most.
        let spec = test_support::spec(
            json!({"k_s": {"from": 100, "to": 400, "steps": 4}, "c_s": [4, 8, 16]}),
        );
        assert_eq!(spec.work_per_point(), spec.base.spec.n_samples as u64);
        let parts = spec.parts(5 * spec.work_per_point() + 1);
        assert_eq!(parts, [0..5, 5..10, 10..12]);
        assert_eq!(spec.parts(u64::MAX), vec![0..spec.points]);
        assert_eq!(spec.parts(1).len(), 12, "at least one point a part");
    }
}
