//! Nonlinear simulations through `POST /api/v1/simulations`.

use crate::helpers::{assert_invalid, spawn_app};
use serde_json::json;

#[tokio::test]
async fn the_papers_0_18_m_release_with_lift_off_serves_a_contact_channel_with_flight() {
    let app = spawn_app().await;
    let body = json!({
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000,
                   "lift_off": true, "f_c_s": 0.3},
        "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37,
                       "lift": "bench"},
        "duration_s": 3, "sample_rate_hz": 1000
    });
    let run = app.submit_and_follow("/api/v1/simulations", &body).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let names: Vec<&str> = run["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"contact"), "{names:?}");
    assert_eq!(run["params"]["lift_off"], true);
    let id = run["id"].as_str().unwrap();
    let (status, samples) = app
        .get_json(&format!(
            "/api/v1/runs/{id}/samples?channels=contact,tire_force"
        ))
        .await;
    assert_eq!(status, 200);
    let contact = samples["contact"].as_array().unwrap();
    assert_eq!(contact.len(), 3001);
    assert!(
        contact.iter().any(|c| c == 0.0),
        "the wheel never left the road"
    );
    assert!(contact.iter().all(|c| c == 0.0 || c == 1.0));
    let weight = 2.2 * 9.80665;
    assert!(
        samples["tire_force"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f.as_f64().unwrap() >= -weight - 1e-9)
    );
    // A linear run offers no contact channel by default.
    let linear = json!({
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "none"}, "initial": {"z_s": 0.01},
        "duration_s": 1, "sample_rate_hz": 100
    });
    let run = app.submit_and_follow("/api/v1/simulations", &linear).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    assert!(!run["channels"].to_string().contains("contact"));
    assert!(run["params"].get("lift_off").is_none());
}

#[tokio::test]
async fn a_nonlinear_harmonic_run_serves_the_tire_force_of_the_continuous_road() {
    // The adaptive engine integrates the harmonic road as a function of time, so the
    // served tire force must use its exact velocity A·ω·cos(ω·t), not the held slope
    // (which differs by up to A·ω²/(2·fs) = 2.2e-3 m/s here, 4.4e-3 N with c_t = 2).
    let app = spawn_app().await;
    let (a, f) = (0.01, 4.5);
    let body = json!({
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000, "c_t": 2,
                   "f_c_s": 0.3},
        "excitation": {"kind": "harmonic", "amplitude_m": a, "frequency_hz": f},
        "duration_s": 2, "sample_rate_hz": 1000
    });
    let run = app.submit_and_follow("/api/v1/simulations", &body).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let id = run["id"].as_str().unwrap();
    let (status, samples) = app
        .get_json(&format!(
            "/api/v1/runs/{id}/samples?channels=t,z_r,z_u,v_u,tire_force"
        ))
        .await;
    assert_eq!(status, 200);
    let column = |name: &str| -> Vec<f64> {
        samples[name]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (t, z_r, z_u, v_u, force) = (
        column("t"),
        column("z_r"),
        column("z_u"),
        column("v_u"),
        column("tire_force"),
    );
    assert_eq!(force.len(), 2001);
    let omega = 2.0 * std::f64::consts::PI * f;
    let worst = (0..t.len())
        .map(|k| {
            let z_r_dot = a * omega * (omega * t[k]).cos();
            let expected = 10_000.0 * (z_r[k] - z_u[k]) + 2.0 * (z_r_dot - v_u[k]);
            (force[k] - expected).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "tire force off by {worst} N");
}

#[tokio::test]
async fn invalid_nonlinear_parameters_are_422_with_pointers() {
    let app = spawn_app().await;
    let body = json!({
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000,
                   "f_c_u": -0.5, "bump_stop": {"compression_m": 0.02, "extension_m": -1, "k_n_m": 1e5}},
        "excitation": {"kind": "none"}, "duration_s": 1, "sample_rate_hz": 100
    });
    let (s, b) = app.post_json("/api/v1/simulations", &body).await;
    assert_invalid(s, &b, "/params/f_c_u");
    assert_invalid(s, &b, "/params/bump_stop/extension_m");
    let mut unknown = body.clone();
    unknown["params"] = json!({"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000,
        "bump_stop": {"compression_m": 0.02, "extension_m": 0.02, "k_n_m": 1e5, "damping": 3}});
    let (s, b) = app.post_json("/api/v1/simulations", &unknown).await;
    assert_invalid(s, &b, "/params/bump_stop/damping");
    assert_eq!(app.job_count().await, 0);
}
