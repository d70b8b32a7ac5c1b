//! The base request shared by the unit tests of sweeps: Table 1 under a 1 cm, 2.9 Hz
//! harmonic road for 2 s at 500 Hz, varied as given.

use super::request::SweepRequest;
use serde_json::json;

pub(super) fn request(vary: serde_json::Value) -> SweepRequest {
    serde_json::from_value(json!({
        "base": {
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 2, "sample_rate_hz": 500
        },
        "vary": vary
    }))
    .unwrap()
}
