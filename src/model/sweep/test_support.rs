//! The base sweep shared by the unit tests of sweeps: Table 1 under a 1 cm, 2.9 Hz
//! harmonic road for 2 s at 500 Hz, varied as given.

use super::{SweepSpec, Vary};
use crate::model::excitation::{Excitation, Harmonic};
use crate::model::params::{ParamSet, Params};
use crate::model::spec::{RunMeta, SimSpec, Simulation};
use crate::model::validation::Checker;
use std::collections::BTreeMap;

pub(super) fn table1() -> ParamSet {
    ParamSet::from(Params::TABLE1)
}

/// The sweep of the base over `vary` (a JSON object of axes), with `params` as the base's
/// parameter set and `factors` as its scale.
pub(super) fn spec_with(
    vary: serde_json::Value,
    params: ParamSet,
    factors: Option<crate::model::similitude::Factors>,
) -> SweepSpec {
    let vary: BTreeMap<String, Vary> = serde_json::from_value(vary).unwrap();
    let base = Simulation {
        meta: RunMeta {
            name: "harmonic".into(),
            tags: BTreeMap::new(),
            notes: None,
        },
        spec: SimSpec {
            params: params.validate("").unwrap(),
            excitation: serde_json::from_value::<Harmonic>(
                serde_json::json!({"amplitude_m": 0.01, "frequency_hz": 2.9}),
            )
            .map(Excitation::Harmonic)
            .unwrap(),
            initial: [0.0; 4],
            duration_s: 2.0,
            sample_rate_hz: 500.0,
            n_samples: 1001,
        },
        initial_input: None,
        terms: params.terms(),
    };
    let mut check = Checker::new();
    let spec = SweepSpec::check(
        Some(base),
        &params,
        vary.iter().map(|(name, vary)| (name.as_str(), vary)),
        None,
        factors,
        Vec::new(),
        &mut check,
    );
    check.finish(()).unwrap();
    spec.unwrap()
}

/// The sweep of the linear Table 1 base over `vary`.
pub(super) fn spec(vary: serde_json::Value) -> SweepSpec {
    spec_with(vary, table1(), None)
}
