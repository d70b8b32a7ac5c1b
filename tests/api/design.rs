//! `POST /api/v1/design` and `POST /api/v1/scale`.

use crate::helpers::{assert_invalid, spawn_app};
use serde_json::json;

#[tokio::test]
async fn one_hertz_and_zeta_0_3_give_a_modal_table_that_meets_both_to_1e_6() {
    let app = spawn_app().await;
    let body =
        json!({"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 1.0, "target_zeta": 0.3});
    let (status, d) = app.post_json("/api/v1/design", &body).await;
    assert_eq!(status, 200, "{d}");
    let body_mode = &d["modal"]["body"];
    assert!((body_mode["f_natural_hz"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    assert!((body_mode["damping_ratio"].as_f64().unwrap() - 0.3).abs() < 1e-6);
    let k = d["exact"]["k_s"].as_f64().unwrap();
    assert!(k > 50.0 && k < 70.0, "{k}");
    assert_eq!(d["params"]["k_s"], d["exact"]["k_s"]);
    assert!(d["one_dof"]["k_s"].as_f64().unwrap() > 0.0);
    // The designed spring simulates as any other.
    let (status, modal) = app
        .post_json("/api/v1/modal", &json!({"params": d["params"]}))
        .await;
    assert_eq!(status, 200);
    assert!((modal["modal"]["body"]["f_natural_hz"].as_f64().unwrap() - 1.0).abs() < 1e-6);
}

#[tokio::test]
async fn design_mistakes_and_unreachable_targets_are_422_with_pointers() {
    let app = spawn_app().await;
    let (s, b) = app
        .post_json(
            "/api/v1/design",
            &json!({"m_s": -1, "m_u": 0.6, "k_t": 10000, "target_f_hz": 1, "target_zeta": 2}),
        )
        .await;
    assert_invalid(s, &b, "/m_s");
    assert_invalid(s, &b, "/target_zeta");
    let (s, b) = app
        .post_json(
            "/api/v1/design",
            &json!({"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 40, "target_zeta": 0.3}),
        )
        .await;
    assert_invalid(s, &b, "/target_f_hz");
}

#[tokio::test]
async fn scaling_the_bench_to_a_car_and_back_returns_it_with_the_same_groups() {
    let app = spawn_app().await;
    let bench = json!({"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000, "f_c_s": 0.4});
    let scale = json!({"length_scale": 10, "time_scaling": "froude", "mass_scale": 250});
    let (status, car) = app
        .post_json("/api/v1/scale", &json!({"params": bench, "scale": scale,
            "metrics": {"body_f_hz": 1.7652, "travel_max_m": 0.02, "a_s_rms_m_s2": 1.5, "body_zeta": 0.2}}))
        .await;
    assert_eq!(status, 200, "{car}");
    assert_eq!(car["params"]["m_s"], 400.0);
    assert!((car["metrics"]["body_f_hz"].as_f64().unwrap() - 1.7652 / 10f64.sqrt()).abs() < 1e-12);
    assert!((car["metrics"]["travel_max_m"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    assert!((car["metrics"]["a_s_rms_m_s2"].as_f64().unwrap() - 1.5).abs() < 1e-12);
    assert_eq!(car["metrics"]["body_zeta"], 0.2);
    for g in [
        "mass_ratio",
        "stiffness_ratio",
        "body_zeta",
        "frequency_ratio",
        "friction_ratio",
    ] {
        let (a, b) = (
            car["groups_before"][g].as_f64().unwrap(),
            car["groups_after"][g].as_f64().unwrap(),
        );
        assert!((a / b - 1.0).abs() < 1e-9, "{g}: {a} vs {b}");
    }
    let (status, back) = app
        .post_json(
            "/api/v1/scale",
            &json!({"params": car["params"], "scale": scale, "direction": "to_model"}),
        )
        .await;
    assert_eq!(status, 200, "{back}");
    for (name, v) in [
        ("m_s", 1.6),
        ("k_s", 200.0),
        ("c_s", 8.0),
        ("k_t", 10000.0),
        ("f_c_s", 0.4),
    ] {
        assert!(
            (back["params"][name].as_f64().unwrap() / v - 1.0).abs() < 1e-12,
            "{name}"
        );
    }
    let (s, b) = app
        .post_json(
            "/api/v1/scale",
            &json!({"params": bench, "scale": {"length_scale": -3}, "metrics": {"comfort": 1}}),
        )
        .await;
    assert_invalid(s, &b, "/scale/length_scale");
    assert_invalid(s, &b, "/metrics/comfort");
}
