//! `POST /api/v1/sweeps` and `GET /api/v1/sweeps/{id}` in JSON and CSV.

use crate::helpers::{assert_invalid, spawn_app};
use serde_json::{Value, json};

/// A sweep of a 2 s, 1 kHz harmonic run over `vary`.
pub fn sweep(vary: Value) -> Value {
    json!({
        "base": {
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 2, "sample_rate_hz": 1000
        },
        "vary": vary
    })
}

#[tokio::test]
async fn a_sweep_reports_one_row_per_point_in_json_and_csv_and_stores_selected_traces() {
    let app = spawn_app().await;
    let mut body = sweep(json!({
        "k_s": {"from": 100, "to": 400, "steps": 4},
        "c_s": [4, 8, 16]
    }));
    body["store_traces"] = json!([5]);
    body["scale"] = json!({"length_scale": 10, "time_scaling": "froude"});
    let created = app.submit_and_follow("/api/v1/sweeps", &body).await;
    assert_eq!(created["status"], "succeeded", "{created}");
    let result = &created["result"];
    assert_eq!(result["points"], 12);
    let table = &result["table"];
    let k_s = table["k_s"].as_array().unwrap();
    assert_eq!(k_s.len(), 12);
    // k_s changes fastest (names in order: c_s, k_s).
    assert_eq!(k_s[0], 100.0);
    assert_eq!(k_s[1], 200.0);
    assert_eq!(table["c_s"][4], 8.0);
    // A stiffer spring raises the body frequency; more damping lowers the travel.
    let f = table["body_f_hz"].as_array().unwrap();
    assert!(f[3].as_f64().unwrap() > f[0].as_f64().unwrap());
    let travel = table["travel_rms_m"].as_array().unwrap();
    assert!(travel[8].as_f64().unwrap() < travel[0].as_f64().unwrap());
    // Full-scale columns under Froude scaling: frequencies / √10, accelerations kept.
    let full = table["body_f_hz_full"][0].as_f64().unwrap();
    assert!((full - f[0].as_f64().unwrap() / 10f64.sqrt()).abs() < 1e-12);
    for (full, bench) in table["a_s_rms_m_s2_full"]
        .as_array()
        .unwrap()
        .iter()
        .zip(table["a_s_rms_m_s2"].as_array().unwrap())
    {
        assert!((full.as_f64().unwrap() / bench.as_f64().unwrap() - 1.0).abs() < 1e-12);
    }
    for name in [
        "a_s_wk_rms_m_s2",
        "tire_load_rms_ratio",
        "lift_off_fraction",
        "wheel_hop_zeta",
    ] {
        assert!(
            table[name].as_array().unwrap().iter().all(Value::is_f64),
            "{name}"
        );
    }
    // The trace of point 5 is a stored run with k_s = 200, c_s = 8.
    let run_id = result["traces"][0]["run"].as_str().unwrap();
    let (status, run) = app.get_json(&format!("/api/v1/runs/{run_id}")).await;
    assert_eq!(status, 200);
    assert_eq!(run["params"]["k_s"], 200.0);
    assert_eq!(run["params"]["c_s"], 8.0);
    // CSV: a header and one row per point, the same numbers.
    let id = created["id"].as_str().unwrap();
    let (status, headers, csv) = app
        .get_bytes(&format!("/api/v1/sweeps/{id}?format=csv"))
        .await;
    assert_eq!(status, 200);
    let ct = headers["content-type"].to_str().unwrap();
    assert!(ct.starts_with("text/csv"), "{ct}");
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 13);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(&header[..3], ["c_s", "k_s", "body_f_hz"]);
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first[2], f[0].as_f64().unwrap());
}

#[tokio::test]
async fn a_tiny_sweep_waited_for_is_answered_201_with_its_result_at_its_location() {
    let app = spawn_app().await;
    // One point of 0.1 s and the longest wait allowed: finished long before the wait ends.
    let mut body = sweep(json!({"k_s": [200]}));
    body["base"]["duration_s"] = json!(0.1);
    body["base"]["sample_rate_hz"] = json!(100);
    let r = app
        .client
        .post(app.url("/api/v1/sweeps?wait=60"))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let created: Value = r.json().await.unwrap();
    assert_eq!(created["status"], "succeeded", "{created}");
    assert_eq!(created["links"]["self"], location.as_str());
    assert_eq!(created["result"]["points"], 1, "{created}");
    let (status, again) = app.get_json(&location).await;
    assert_eq!(status, 200);
    assert_eq!(again, created);
}

#[tokio::test]
async fn a_grid_above_the_cap_is_422_at_vary_and_nothing_is_queued() {
    let app = spawn_app().await;
    let body = sweep(json!({
        "k_s": {"from": 100, "to": 1000, "steps": 400},
        "c_s": {"from": 1, "to": 40, "steps": 400}
    }));
    let (s, b) = app.post_json("/api/v1/sweeps", &body).await;
    assert_invalid(s, &b, "/vary");
    let (s, b) = app
        .post_json(
            "/api/v1/sweeps",
            &sweep(json!({"k_s": [100, -1], "height": [1]})),
        )
        .await;
    assert_invalid(s, &b, "/vary/k_s/1");
    assert_invalid(s, &b, "/vary/height");
    let mut bad_base = sweep(json!({"k_s": [100]}));
    bad_base["base"]["sample_rate_hz"] = json!(-1);
    bad_base["metrics"] = json!(["body_f_hz", "comfort"]);
    let (s, b) = app.post_json("/api/v1/sweeps", &bad_base).await;
    assert_invalid(s, &b, "/metrics/1");
    let mut bad_base = sweep(json!({"k_s": [100]}));
    bad_base["base"]["sample_rate_hz"] = json!(-1);
    let (s, b) = app.post_json("/api/v1/sweeps", &bad_base).await;
    assert_invalid(s, &b, "/base/sample_rate_hz");
    assert_eq!(app.job_count().await, 0);
    let (s, _) = app.get_json("/api/v1/sweeps/nope").await;
    assert_eq!(s, 404);
}
