//! Submitting, waiting for, reading, listing and deleting simulated runs.

use crate::helpers::{harmonic_request, spawn_app, table1};
use serde_json::{Value, json};

fn reference() -> Value {
    serde_json::from_str(include_str!("../fixtures/reference.json")).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn waiting_submission_returns_201_with_the_finished_run_and_its_modal_table() {
    let app = spawn_app().await;
    // A run of milliseconds and the longest wait allowed: the answer is the finished run
    // on any machine that is not stalled for a minute.
    let r = app
        .client
        .post(app.url("/api/v1/simulations?wait=60"))
        .json(&harmonic_request())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let run: Value = r.json().await.unwrap();
    assert_eq!(
        location,
        format!("/api/v1/runs/{}", run["id"].as_str().unwrap())
    );
    assert_eq!(run["kind"], "simulation");
    assert_eq!(run["status"], "succeeded");
    assert_eq!(run["n_samples"], 10_001);
    assert_eq!(run["tags"]["group"], "3");
    let body = run["analysis"]["modal"]["body"]["f_undamped_hz"]
        .as_f64()
        .unwrap();
    assert!((body - 1.7617).abs() < 5e-5, "{body}");
    let names: Vec<&str> = run["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "t",
            "z_r",
            "z_u",
            "z_s",
            "v_u",
            "v_s",
            "a_u",
            "a_s",
            "travel",
            "tire_force"
        ]
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn submission_without_wait_is_accepted_and_its_job_finishes() {
    let app = spawn_app().await;
    let (status, run) = app
        .post_json("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(status, 202);
    assert!(matches!(
        run["status"].as_str(),
        Some("queued" | "running" | "succeeded")
    ));
    let job_link = run["links"]["job"].as_str().unwrap().to_string();
    let done = app.follow(run["links"]["self"].as_str().unwrap()).await;
    assert_eq!(done["status"], "succeeded");
    let (status, job) = app.get_json(&job_link).await;
    assert_eq!(status, 200);
    assert_eq!(job["status"], "succeeded");
    assert_eq!(job["progress"], 1.0);
    assert_eq!(job["run_id"], run["id"]);
    assert!(job["started_at"].is_string() && job["finished_at"].is_string());
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_papers_release_served_as_json_matches_lsim_sample_by_sample() {
    let app = spawn_app().await;
    // The paper's bench reading (both masses raised, scipy's `ground_step`) scaled to a
    // lift of 1.8 mm, below the tire's 2.16 mm static deflection, where the linear tire
    // still pushes: the model is linear, so z_s is the 0.18 m series times 0.01.
    let request = json!({
        "name": "release 0.3718 to 0.37",
        "params": table1(),
        "excitation": {"kind": "release", "from_height_m": 0.3718, "rest_height_m": 0.37,
                       "lift": "bench"},
        "duration_s": 10, "sample_rate_hz": 60
    });
    let run = app.submit_and_follow("/api/v1/simulations", &request).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let z_s_channel = run["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "z_s")
        .unwrap();
    assert_eq!(z_s_channel["offset_m"], 0.37);
    let id = run["id"].as_str().unwrap();
    let (status, samples) = app
        .get_json(&format!("/api/v1/runs/{id}/samples?channels=t,z_s"))
        .await;
    assert_eq!(status, 200);
    let keys: Vec<&String> = samples.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 2);
    let want = reference()["cases"]["table1_k2_200"]["free_vibration"]["ground_step"]["fs_60hz"]["y_series"].clone();
    let want = want.as_array().unwrap();
    let got = samples["z_s"].as_array().unwrap();
    assert_eq!(got.len(), want.len());
    // The reference's 1e-9 m at 0.18 m, scaled with the series.
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let (g, w) = (g.as_f64().unwrap(), 0.01 * w.as_f64().unwrap());
        assert!((g - w).abs() <= 1e-11, "z_s[{k}]: {g} vs {w}");
    }
    let t = samples["t"].as_array().unwrap();
    assert_eq!(t[60].as_f64(), Some(1.0));
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn csv_samples_are_a_download_with_a_header_row() {
    let app = spawn_app().await;
    let run = app
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let id = run["id"].as_str().unwrap();
    let r = app
        .get(&format!(
            "/api/v1/runs/{id}/samples?channels=t,z_s,travel&format=csv"
        ))
        .await;
    assert_eq!(r.status().as_u16(), 200);
    assert!(
        r.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/csv")
    );
    assert!(
        r.headers()["content-disposition"]
            .to_str()
            .unwrap()
            .starts_with("attachment; filename=\"harmonic_2_9_Hz-")
    );
    let text = r.text().await.unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,z_s,travel"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 10_001);
    let last: Vec<f64> = rows[10_000]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(last[0], 10.0);
    // z_s(10 s) of the forced Table 1 bench, lsim FOH: −5.80879518036e-3 m.
    assert!(
        (last[1] - -5.808_795_180_36e-3).abs() < 1e-10,
        "{}",
        last[1]
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn runs_are_listed_newest_first_filtered_and_paginated() {
    let app = spawn_app().await;
    let mut ids = Vec::new();
    for i in 0..5 {
        let mut request = harmonic_request();
        request["name"] = json!(format!("sweep point {i}"));
        request["tags"] =
            json!({"group": if i % 2 == 0 { "even" } else { "odd" }, "k": i.to_string()});
        let (status, run) = app.post_json("/api/v1/simulations", &request).await;
        assert_eq!(status, 202);
        ids.push(run["id"].as_str().unwrap().to_string());
    }
    let (_, page) = app.get_json("/api/v1/runs?limit=2").await;
    let first: Vec<&str> = page["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert_eq!(first, [ids[4].as_str(), ids[3].as_str()]);
    let cursor = page["next_cursor"].as_str().unwrap();
    let (_, page2) = app
        .get_json(&format!("/api/v1/runs?limit=2&cursor={cursor}"))
        .await;
    let second: Vec<&str> = page2["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert_eq!(second, [ids[2].as_str(), ids[1].as_str()]);
    let (_, even) = app.get_json("/api/v1/runs?tag=group:even").await;
    assert_eq!(even["runs"].as_array().unwrap().len(), 3);
    let (_, both) = app.get_json("/api/v1/runs?tag=group:even&tag=k:2").await;
    assert_eq!(both["runs"].as_array().unwrap().len(), 1);
    let (_, named) = app
        .get_json("/api/v1/runs?name=POINT%203&kind=simulation")
        .await;
    assert_eq!(named["runs"][0]["id"], ids[3].as_str());
    let (_, none) = app.get_json("/api/v1/runs?kind=experiment").await;
    assert!(none["runs"].as_array().unwrap().is_empty());
    assert!(none["next_cursor"].is_null());
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_deleted_run_is_gone_with_its_samples_and_job() {
    let app = spawn_app().await;
    let run = app
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let id = run["id"].as_str().unwrap();
    let job = run["links"]["job"].as_str().unwrap();
    let r = app
        .client
        .delete(app.url(&format!("/api/v1/runs/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
    for path in [
        format!("/api/v1/runs/{id}"),
        format!("/api/v1/runs/{id}/samples"),
        job.to_string(),
    ] {
        let (status, body) = app.get_json(&path).await;
        assert_eq!(status, 404, "{path}");
        assert_eq!(body["code"], "not_found");
    }
    let (status, _) = app.delete(&format!("/api/v1/runs/{id}")).await;
    assert_eq!(status, 404);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_excitation_kind_simulates_to_finite_samples() {
    let app = spawn_app().await;
    let kinds = [
        json!({"kind": "none"}),
        json!({"kind": "release", "displacement_m": 0.05, "lift": "body"}),
        json!({"kind": "step", "amplitude_m": 0.01, "t0_s": 0.5}),
        json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 3.9, "phase_deg": 30}),
        json!({"kind": "cam", "rpm": 90, "lift_m": 0.01, "lobes": 2}),
        json!({"kind": "chirp", "amplitude_m": 0.01, "f_start_hz": 0.5, "f_end_hz": 10, "sweep": "log"}),
        json!({"kind": "bump", "height_m": 0.02, "length_m": 0.3, "speed_m_s": 1.0, "t0_s": 0.2}),
        json!({"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 42, "length_scale": 0.1}),
        json!({"kind": "profile", "t_s": [0, 1, 2], "z_r_m": [0, 0.01, 0]}),
    ];
    for excitation in kinds {
        let request = json!({
            "params": table1(), "excitation": excitation, "duration_s": 3, "sample_rate_hz": 200,
            "initial": if excitation["kind"] == "none" { json!({"z_s": 0.01}) } else { Value::Null },
        });
        let mut request = request;
        if request["initial"].is_null() {
            request.as_object_mut().unwrap().remove("initial");
        }
        let run = app.submit_and_follow("/api/v1/simulations", &request).await;
        assert_eq!(run["status"], "succeeded", "{excitation}: {run}");
        assert_eq!(run["name"], excitation["kind"]);
        let id = run["id"].as_str().unwrap();
        let (status, samples) = app.get_json(&format!("/api/v1/runs/{id}/samples")).await;
        assert_eq!(status, 200);
        for (name, values) in samples.as_object().unwrap() {
            let values = values.as_array().unwrap();
            assert_eq!(values.len(), 601, "{name}");
            assert!(
                values.iter().all(Value::is_f64),
                "{} {name} has a non-number",
                excitation["kind"]
            );
        }
        let moved = samples["z_s"]
            .as_array()
            .unwrap()
            .iter()
            .any(|v| v.as_f64().unwrap().abs() > 1e-6);
        assert!(moved, "{} left the bench at rest", excitation["kind"]);
    }
    app.stop().await;
}
