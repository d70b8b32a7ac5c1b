//! Every client mistake gets a problem document with a stable code, the field at fault,
//! and leaves nothing stored.

use crate::helpers::{assert_problem, harmonic_request, spawn_app, spawn_app_with};
use serde_json::{Value, json};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_json_is_400_with_line_and_column() {
    let app = spawn_app().await;
    for body in [
        "{\"params\": ",
        "{\"duration_s\": NaN}",
        "{\"duration_s\": 1e400}",
        "not json",
    ] {
        let r = app
            .post_body("/api/v1/simulations", "application/json", body.as_bytes())
            .await;
        let problem = assert_problem(r, 400, "invalid_json").await;
        assert!(problem["line"].as_u64().unwrap() >= 1, "{body}");
        assert!(problem["column"].is_u64(), "{body}");
    }
    assert_eq!(app.runs().await.len(), 0);
    app.stop().await;
}

/// Applies `edit` to a valid request and expects 422 with `pointer`.
async fn expect_invalid(
    app: &crate::helpers::TestApp,
    edit: impl FnOnce(&mut Value),
    pointer: &str,
) {
    let mut request = harmonic_request();
    edit(&mut request);
    let r = app
        .client
        .post(app.url("/api/v1/simulations"))
        .json(&request)
        .send()
        .await
        .unwrap();
    let problem = assert_problem(r, 422, "invalid_parameters").await;
    assert_eq!(problem["pointer"], pointer, "{problem}");
    assert!(
        problem["errors"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["pointer"] == pointer)
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_fields_are_422_with_their_json_pointer() {
    let app = spawn_app().await;
    expect_invalid(&app, |r| r["params"]["k_s"] = json!(-5), "/params/k_s").await;
    expect_invalid(&app, |r| r["params"]["m_s"] = json!(0), "/params/m_s").await;
    expect_invalid(&app, |r| r["params"]["c_s"] = json!(-1), "/params/c_s").await;
    expect_invalid(&app, |r| r["params"]["k_t"] = json!("stiff"), "/params/k_t").await;
    expect_invalid(&app, |r| r["params"]["k_z"] = json!(1), "/params/k_z").await;
    expect_invalid(
        &app,
        |r| {
            r["params"].as_object_mut().unwrap().remove("m_u");
        },
        "/params",
    )
    .await;
    expect_invalid(&app, |r| r["speed"] = json!(1), "/speed").await;
    expect_invalid(&app, |r| r["duration_s"] = json!(0), "/duration_s").await;
    expect_invalid(
        &app,
        |r| r["sample_rate_hz"] = json!(-1000),
        "/sample_rate_hz",
    )
    .await;
    expect_invalid(&app, |r| r["duration_s"] = json!(1e6), "/duration_s").await;
    expect_invalid(
        &app,
        |r| r["excitation"]["frequency_hz"] = json!(600),
        "/excitation/frequency_hz",
    )
    .await;
    expect_invalid(
        &app,
        |r| r["excitation"]["amplitude"] = json!(1),
        "/excitation/amplitude",
    )
    .await;
    expect_invalid(
        &app,
        |r| r["excitation"]["kind"] = json!("earthquake"),
        "/excitation/kind",
    )
    .await;
    expect_invalid(
        &app,
        |r| r["excitation"] = json!({"kind": "cam", "rpm": 90, "lift_m": 0.01, "lobes": 0}),
        "/excitation/lobes",
    )
    .await;
    expect_invalid(
        &app,
        |r| r["excitation"] = json!({"kind": "profile", "t_s": [0, 1, 1], "z_r_m": [0, 1, 2]}),
        "/excitation/t_s/2",
    )
    .await;
    expect_invalid(
        &app,
        |r| r["excitation"] = json!({"kind": "road", "class": "Z", "speed_m_s": 1, "seed": 1}),
        "/excitation/class",
    )
    .await;
    expect_invalid(&app, |r| r["name"] = json!(""), "/name").await;
    expect_invalid(&app, |r| r["tags"] = json!({"a:b": "c"}), "/tags/a:b").await;
    expect_invalid(&app, |r| r["initial"] = json!({"z_s": 100}), "/initial/z_s").await;
    assert_eq!(
        app.runs().await.len(),
        0,
        "nothing is stored for a bad request"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_query_parameters_name_the_parameter() {
    let app = spawn_app().await;
    let r = app
        .client
        .post(app.url("/api/v1/simulations?wait=100"))
        .json(&harmonic_request())
        .send()
        .await
        .unwrap();
    let problem = assert_problem(r, 422, "invalid_parameters").await;
    assert_eq!(problem["parameter"], "wait");
    for (path, parameter) in [
        ("/api/v1/runs?limit=0", "limit"),
        ("/api/v1/runs?kind=video", "kind"),
        ("/api/v1/runs?tag=nocolon", "tag"),
        ("/api/v1/runs?cursor=abc", "cursor"),
        ("/api/v1/runs?colour=red", "colour"),
    ] {
        let problem = assert_problem(app.get(path).await, 422, "invalid_parameters").await;
        assert_eq!(problem["parameter"], parameter, "{path}");
    }
    let run = app
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let id = run["id"].as_str().unwrap();
    let problem = assert_problem(
        app.get(&format!("/api/v1/runs/{id}/samples?channels=t,y"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(problem["parameter"], "channels");
    assert_problem(
        app.get(&format!("/api/v1/runs/{id}/samples?format=xml"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(app.runs().await.len(), 1);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn wrong_media_type_too_large_bodies_and_unknown_routes_are_problems() {
    let app = spawn_app_with(|c| c.max_body_bytes = 4096).await;
    let body = harmonic_request().to_string();
    assert_problem(
        app.post_body("/api/v1/simulations", "text/plain", body.as_bytes())
            .await,
        415,
        "unsupported_media_type",
    )
    .await;
    let big = json!({"excitation": {"kind": "profile", "t_s": vec![0.0; 2000], "z_r_m": vec![0.0; 2000]}}).to_string();
    assert_problem(
        app.post_body("/api/v1/simulations", "application/json", big.as_bytes())
            .await,
        413,
        "payload_too_large",
    )
    .await;
    assert_problem(app.get("/api/v1/nothing").await, 404, "not_found").await;
    assert_problem(
        app.get("/api/v1/runs/0123456789abcdef").await,
        404,
        "not_found",
    )
    .await;
    assert_problem(
        app.get("/api/v1/jobs/0123456789abcdef").await,
        404,
        "not_found",
    )
    .await;
    let r = app
        .client
        .put(app.url("/api/v1/simulations"))
        .send()
        .await
        .unwrap();
    assert_problem(r, 405, "method_not_allowed").await;
    assert_eq!(app.runs().await.len(), 0);
    app.stop().await;
}
