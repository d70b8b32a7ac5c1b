//! Access to `tests/fixtures/reference.json` in the project's notation.

use quartercar::model::params::Params;
use serde_json::Value;
use std::sync::LazyLock;

pub static REFERENCE: LazyLock<Value> = LazyLock::new(|| {
    let text = include_str!("../../fixtures/reference.json");
    serde_json::from_str(text).expect("reference.json is valid JSON")
});

/// The two cases: Table 1 (k_s = 200 N/m) and the k_s = 400 N/m variant.
pub const CASES: [&str; 2] = ["table1_k2_200", "variant_k2_400"];

pub fn case(name: &str) -> &'static Value {
    &REFERENCE["cases"][name]
}

pub fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

pub fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(num)
        .collect()
}

/// The case's parameters, mapped from the paper's symbols (m1 = m_u, m2 = m_s, k1 = k_t,
/// k2 = k_s, b = c_s).
pub fn params(name: &str) -> Params {
    let p = &case(name)["params"];
    Params::new(
        num(&p["m2"]),
        num(&p["m1"]),
        num(&p["k2"]),
        num(&p["b"]),
        num(&p["k1"]),
        0.0,
    )
    .expect("reference parameters are valid")
}

pub fn assert_rel(actual: f64, expected: f64, rel: f64, what: &str) {
    let err = ((actual - expected) / expected).abs();
    assert!(
        err <= rel,
        "{what}: {actual} vs {expected} (rel err {err:e} > {rel:e})"
    );
}

pub fn assert_abs(actual: f64, expected: f64, abs: f64, what: &str) {
    let err = (actual - expected).abs();
    assert!(
        err <= abs,
        "{what}: {actual} vs {expected} (abs err {err:e} > {abs:e})"
    );
}
