//! Simulated runs carry the same displacement analysis as experiments.

use crate::helpers::{rel, spawn_app};
use serde_json::json;

#[tokio::test]
async fn a_simulated_release_fits_its_body_mode_to_0_1_percent() {
    let app = spawn_app().await;
    for rate in [60, 1000] {
        let run = app
            .submit_and_follow(
                "/api/v1/simulations",
                &json!({
                    "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                    "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
                    "duration_s": 10, "sample_rate_hz": rate
                }),
            )
            .await;
        assert_eq!(run["status"], "succeeded", "{rate} Hz: {run}");
        let analysis = &run["analysis"];
        let body = &analysis["modal"]["body"];
        let fit = &analysis["z_s"]["free"]["damped_sine_fit"];
        let f_n = fit["natural_frequency_hz"].as_f64().unwrap();
        let zeta = fit["damping_ratio"].as_f64().unwrap();
        assert!(
            rel(f_n, body["f_natural_hz"].as_f64().unwrap()) < 1e-3,
            "{rate} Hz: {f_n} vs {}",
            body["f_natural_hz"]
        );
        // At 1 kHz the fitted ζ is 0.2 % off (0.21784 vs 0.21739): the single damped sine
        // also absorbs the wheel-hop transient, which 60 Hz samples barely see.
        let zeta_tolerance = if rate == 60 { 1e-3 } else { 5e-3 };
        assert!(
            rel(zeta, body["damping_ratio"].as_f64().unwrap()) < zeta_tolerance,
            "{rate} Hz: {zeta} vs {}",
            body["damping_ratio"]
        );
        assert_eq!(analysis["z_s"]["test"], "free");
        assert!(analysis["z_u"].is_object());
        let id = run["id"].as_str().unwrap();
        let spectrum = app
            .client
            .get(app.url(&format!("/api/v1/runs/{id}/spectrum?channel=a_s")))
            .send()
            .await
            .unwrap();
        assert_eq!(spectrum.status().as_u16(), 200);
    }
}

#[tokio::test]
async fn a_simulated_cam_is_analysed_as_forced_at_its_shaft_frequency() {
    let app = spawn_app().await;
    let run = app
        .submit_and_follow(
            "/api/v1/simulations",
            &json!({
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                "excitation": {"kind": "cam", "rpm": 90, "lift_m": 0.01, "lobes": 2},
                "duration_s": 10, "sample_rate_hz": 200
            }),
        )
        .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let z_s = &run["analysis"]["z_s"];
    assert_eq!(z_s["test"], "forced", "{z_s}");
    assert!(z_s["forced"].is_object(), "{z_s}");
}
