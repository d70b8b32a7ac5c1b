//! The grid points of a sweep: point `index` in row-major order (the last axis changes
//! fastest) as a parameter input, its simulation, and the sweep's W_k weighting.
//!
//! Axis values are in the SI unit of the parameter they set (`m_s` kg, `k_s` N/m, `c_s`
//! N·s/m, `f_c_s` N, …).

use super::spec::SweepSpec;
use crate::model::iso2631::WkFilter;
use crate::model::params::ParamSet;
use crate::model::spec::Simulation;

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
}
