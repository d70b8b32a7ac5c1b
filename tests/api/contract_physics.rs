//! The physical defaults: a release lifts the body (the wheel in balance), a linear bench
//! release that would have the tire pull on the road is refused, and a free response
//! needs a state to start from.

use crate::contract_common::{assert_pointer, stored};
use crate::helpers::{release_track, spawn_app, table1};
use serde_json::{Value, json};

fn reference() -> Value {
    serde_json::from_str(include_str!("../fixtures/reference.json")).unwrap()
}

fn column(samples: &Value, name: &str) -> Vec<f64> {
    samples[name]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn release(lift: Option<&str>, lift_off: bool) -> Value {
    let mut params = table1();
    if lift_off {
        params["lift_off"] = json!(true);
    }
    let mut excitation = json!({"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37});
    if let Some(lift) = lift {
        excitation["lift"] = json!(lift);
    }
    json!({"params": params, "excitation": excitation, "duration_s": 10, "sample_rate_hz": 60})
}

#[tokio::test]
async fn the_default_release_lifts_the_body_and_matches_scipys_body_lift_release() {
    let app = spawn_app().await;
    let (status, run) = app
        .post_json("/api/v1/simulations", &release(None, false))
        .await;
    assert_eq!(status, 202, "{run}");
    assert_eq!(run["excitation"]["lift"], "body");
    let id = run["id"].as_str().unwrap();
    let done = app.follow(&format!("/api/v1/runs/{id}")).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let (_, samples) = app
        .get_json(&format!(
            "/api/v1/runs/{id}/samples?channels=t,z_u,z_s,a_u,tire_force"
        ))
        .await;
    let (z_u, z_s) = (column(&samples, "z_u"), column(&samples, "z_s"));
    let case = &reference()["cases"]["table1_k2_200"]["free_vibration"]["body_lift_release"];
    // The wheel starts in balance: k_t·z_u = k_s·(z_s − z_u), so it does not accelerate and
    // the tire carries 35.3 N less than its static load, never pulling on the road.
    let x0 = case["x0"].as_array().unwrap();
    assert!(
        (z_u[0] - x0[0].as_f64().unwrap()).abs() < 1e-15,
        "{}",
        z_u[0]
    );
    assert!(column(&samples, "a_u")[0].abs() < 1e-9);
    let tire = column(&samples, "tire_force")[0];
    assert!(
        (tire + 10_000.0 * x0[0].as_f64().unwrap()).abs() < 1e-9,
        "{tire}"
    );
    // scipy's lsim of the same release at 60 Hz, to its stated 1e-9 m.
    let checkpoints = case["fs_60hz"]["y_checkpoints"].as_object().unwrap();
    assert_eq!(checkpoints.len(), 7);
    for (t, want) in checkpoints {
        let k = (t.parse::<f64>().unwrap() * 60.0).round() as usize;
        let want = want.as_f64().unwrap();
        assert!(
            (z_s[k] - want).abs() <= 1e-9,
            "z_s({t} s) = {} vs {want}",
            z_s[k]
        );
    }
    app.stop().await;
}

#[tokio::test]
async fn a_linear_bench_release_that_would_pull_the_tire_is_refused() {
    let app = spawn_app().await;
    let (status, problem) = app
        .post_json("/api/v1/simulations", &release(Some("bench"), false))
        .await;
    assert_pointer(status, &problem, "/excitation/lift");
    let detail = problem["detail"].as_str().unwrap();
    for word in ["pull", "lift_off", "body"] {
        assert!(detail.contains(word), "{detail}");
    }
    let sweep = json!({"base": release(Some("bench"), false), "vary": {"c_s": [4, 8]}});
    let (status, problem) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_pointer(status, &problem, "/base/excitation/lift");
    assert_eq!(stored(&app).await, (0, 0));
    // With tire lift-off the nonlinear model can release the bench.
    let (status, run) = app
        .post_json("/api/v1/simulations", &release(Some("bench"), true))
        .await;
    assert_eq!(status, 202, "{run}");
    // A bench lifted less than the tire's static deflection (2.16 mm) keeps it pressed.
    let mut small = release(Some("bench"), false);
    small["excitation"] = json!({"kind": "release", "displacement_m": 0.002, "lift": "bench"});
    let (status, run) = app.post_json("/api/v1/simulations", &small).await;
    assert_eq!(status, 202, "{run}");
    // Pushed down, the tire is compressed further.
    small["excitation"]["displacement_m"] = json!(-0.05);
    let (status, run) = app.post_json("/api/v1/simulations", &small).await;
    assert_eq!(status, 202, "{run}");
    app.stop().await;
}

#[tokio::test]
async fn a_sweep_of_the_default_release_reports_a_tire_load_below_the_static_load() {
    let app = spawn_app().await;
    let sweep = json!({"base": release(None, false), "vary": {"c_s": [4, 8]},
        "metrics": ["tire_load_rms_ratio"]});
    let (status, body) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{body}");
    let done = app
        .follow(&format!("/api/v1/sweeps/{}", body["id"].as_str().unwrap()))
        .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    for ratio in done["result"]["table"]["tire_load_rms_ratio"]
        .as_array()
        .unwrap()
    {
        let ratio = ratio.as_f64().unwrap();
        assert!(ratio > 0.0 && ratio < 1.0, "{ratio}");
    }
    app.stop().await;
}

#[tokio::test]
async fn a_fit_lifts_the_body_by_default_and_refuses_a_linear_bench_lift() {
    let app = spawn_app().await;
    // The shared release track, without noise: released by the body 0.05 m up.
    let (t, z) = release_track(0.0, 0.0, 1);
    let experiment = app.upload_track(&t, &z).await;
    let mut fit = json!({
        "experiment": experiment,
        "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
        "free": ["k_s", "c_s", "offset", "t0", "z0"],
        "compare_models": false
    });
    let (status, body) = app.post_json("/api/v1/fits", &fit).await;
    assert_eq!(status, 202, "{body}");
    let done = app
        .follow(&format!("/api/v1/fits/{}", body["id"].as_str().unwrap()))
        .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let result = &done["result"]["fit"];
    // The track is written to the micrometre and sampled at 60 fps: the body-lift model
    // meets it within a few micrometres (2.2 µm here) and recovers the parameters; a bench
    // lift leaves 0.5 mm and biases c_s by 7 %.
    let rms = result["rms_after_m"].as_f64().unwrap();
    assert!(rms < 1e-5, "{result}");
    let k_s = result["estimates"]["k_s"]["value"].as_f64().unwrap();
    let c_s = result["estimates"]["c_s"]["value"].as_f64().unwrap();
    assert!((k_s / 200.0 - 1.0).abs() < 1e-3, "{k_s}");
    assert!((c_s / 8.0 - 1.0).abs() < 1e-3, "{c_s}");

    let (_, jobs) = stored(&app).await;
    fit["lift"] = json!("bench");
    let (status, problem) = app.post_json("/api/v1/fits", &fit).await;
    assert_pointer(status, &problem, "/lift");
    assert_eq!(stored(&app).await.1, jobs);
    fit["model"]["lift_off"] = json!(true);
    let (status, body) = app.post_json("/api/v1/fits", &fit).await;
    assert_eq!(status, 202, "{body}");
    app.stop().await;
}

#[tokio::test]
async fn a_free_response_from_rest_is_refused_at_initial() {
    let app = spawn_app().await;
    let base = json!({"params": table1(), "excitation": {"kind": "none"},
        "duration_s": 1, "sample_rate_hz": 100});
    for initial in [None, Some(json!({})), Some(json!({"z_s": 0, "v_u": 0.0}))] {
        let mut body = base.clone();
        if let Some(initial) = initial {
            body["initial"] = initial;
        }
        let (status, problem) = app.post_json("/api/v1/simulations", &body).await;
        assert_pointer(status, &problem, "/initial");
        assert!(problem["detail"].as_str().unwrap().contains("initial"));
        let sweep = json!({"base": body, "vary": {"k_s": [100, 200]}});
        let (status, problem) = app.post_json("/api/v1/sweeps", &sweep).await;
        assert_pointer(status, &problem, "/base/initial");
    }
    assert_eq!(stored(&app).await, (0, 0));
    let mut body = base.clone();
    body["initial"] = json!({"v_s": 0.1});
    let (status, run) = app.post_json("/api/v1/simulations", &body).await;
    assert_eq!(status, 202, "{run}");
    app.stop().await;
}
