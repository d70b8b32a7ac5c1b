//! `POST /api/v1/fits` and `GET /api/v1/fits/{id}` on synthetic bench tracks.

use crate::helpers::{assert_invalid, release_track, spawn_app};
use serde_json::{Value, json};

fn fit_body(experiment: &str) -> Value {
    json!({
        "experiment": experiment,
        "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
        "free": ["k_s", "c_s", "offset", "t0", "z0"]
    })
}

fn value(fit: &Value, name: &str) -> f64 {
    fit["estimates"][name]["value"].as_f64().unwrap()
}

#[tokio::test]
async fn a_viscous_release_track_gives_k_s_and_c_s_within_2_percent_and_a_fitted_run() {
    let app = spawn_app().await;
    // At 0.7 mm noise over 5 s the standard error of c_s is ~0.85 %, so the 2 % target is
    // ~2.3 σ: a few noise draws in a hundred miss it (seed 11 is one, at −2.6 σ).
    let (t, z) = release_track(0.0, 0.7e-3, 1);
    let experiment = app.upload_track(&t, &z).await;
    // However long the fit takes here, a waited-for answer is either 201 with the finished
    // fit or 202; the test then follows the fit to its end.
    let (status, waited) = app
        .post_json("/api/v1/fits?wait=60", &fit_body(&experiment))
        .await;
    let body = app.follow(waited["links"]["self"].as_str().unwrap()).await;
    match status {
        201 => assert_eq!(waited, body, "a 201 answer is the finished fit"),
        _ => assert_eq!(status, 202, "{waited}"),
    }
    assert_eq!(body["status"], "succeeded", "{body}");
    let fit = &body["result"]["fit"];
    assert!((value(fit, "k_s") / 200.0 - 1.0).abs() < 0.02, "{fit}");
    assert!((value(fit, "c_s") / 8.0 - 1.0).abs() < 0.02, "{fit}");
    assert!(fit["estimates"]["k_s"]["std_error"].as_f64().unwrap() > 0.0);
    assert_eq!(fit["correlation"].as_array().unwrap().len(), 5);
    assert!(fit["rms_after_m"].as_f64().unwrap() < 1e-3);
    assert!(fit["rms_before_m"].as_f64().unwrap() > fit["rms_after_m"].as_f64().unwrap());
    assert!(fit["iterations"].as_u64().unwrap() >= 1);
    assert!(
        fit["stop_reason"]
            .as_str()
            .unwrap()
            .starts_with("converged")
    );
    let choice = &body["result"]["model_choice"];
    assert_eq!(choice["candidates"].as_array().unwrap().len(), 2);
    assert_eq!(choice["friction_explains_track"], false, "{choice}");
    // The fitted run is stored, linked and has samples at the track's frame rate.
    let link = body["links"]["fitted_run"].as_str().unwrap().to_string();
    let (status, run) = app.get_json(&link).await;
    assert_eq!(status, 200);
    assert_eq!(run["status"], "succeeded");
    assert_eq!(run["tags"]["experiment"], experiment.as_str());
    let (status, samples) = app
        .get_json(&format!("{link}/samples?channels=t,z_s"))
        .await;
    assert_eq!(status, 200);
    let n = samples["z_s"].as_array().unwrap().len();
    assert!((285..=295).contains(&n), "{n}");
    // GET returns the same result.
    let (status, again) = app.get_json(body["links"]["self"].as_str().unwrap()).await;
    assert_eq!(status, 200);
    assert_eq!(again["result"]["fit"], body["result"]["fit"]);
}

#[tokio::test]
async fn a_track_with_friction_gets_f_c_s_within_10_percent_and_the_verdict_friction() {
    let app = spawn_app().await;
    let (t, z) = release_track(0.4, 0.7e-3, 12);
    let experiment = app.upload_track(&t, &z).await;
    let mut body = fit_body(&experiment);
    body["free"] = json!(["k_s", "c_s", "f_c_s", "offset", "t0", "z0"]);
    body["model"]["f_c_s"] = json!(0.2);
    let body = app.submit_and_follow("/api/v1/fits", &body).await;
    assert_eq!(body["status"], "succeeded", "{body}");
    let fit = &body["result"]["fit"];
    assert!((value(fit, "f_c_s") / 0.4 - 1.0).abs() < 0.1, "{fit}");
    assert!((value(fit, "k_s") / 200.0 - 1.0).abs() < 0.02, "{fit}");
    let choice = &body["result"]["model_choice"];
    assert_eq!(choice["friction_explains_track"], true, "{choice}");
    assert!(
        choice["verdict"]
            .as_str()
            .unwrap()
            .starts_with("Friction explains")
    );
}

#[tokio::test]
async fn bad_fit_requests_are_422_with_pointers_and_store_nothing() {
    let app = spawn_app().await;
    let (t, z) = release_track(0.0, 0.7e-3, 13);
    let experiment = app.upload_track(&t, &z).await;
    let (s, b) = app.post_json("/api/v1/fits", &fit_body("nope")).await;
    assert_invalid(s, &b, "/experiment");
    let mut body = fit_body(&experiment);
    body["free"] = json!(["k_s", "spring"]);
    let (s, b) = app.post_json("/api/v1/fits", &body).await;
    assert_invalid(s, &b, "/free/1");
    let mut body = fit_body(&experiment);
    body["channels"] = json!(["z_s", "z_u"]);
    let (s, b) = app.post_json("/api/v1/fits", &body).await;
    assert_invalid(s, &b, "/channels/1");
    let mut body = fit_body(&experiment);
    body["model"]["f_c_s"] = json!(-1);
    body["bounds"] = json!({"k_s": [300, 100]});
    let (s, b) = app.post_json("/api/v1/fits", &body).await;
    assert_invalid(s, &b, "/model/f_c_s");
    assert_invalid(s, &b, "/bounds/k_s");
    // A simulation is not an experiment.
    let sim = json!({"params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "none"}, "initial": {"z_s": 0.01},
        "duration_s": 1, "sample_rate_hz": 100});
    let run = app.submit_and_follow("/api/v1/simulations", &sim).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let jobs_before = app.job_count().await;
    let (s, b) = app
        .post_json("/api/v1/fits", &fit_body(run["id"].as_str().unwrap()))
        .await;
    assert_invalid(s, &b, "/experiment");
    assert_eq!(app.job_count().await, jobs_before);
    let (s, _) = app.get_json("/api/v1/fits/unknown").await;
    assert_eq!(s, 404);
    // A simulation's job is not a fit.
    let job = run["job"]["id"].as_str().unwrap();
    let (s, _) = app.get_json(&format!("/api/v1/fits/{job}")).await;
    assert_eq!(s, 404);
}
