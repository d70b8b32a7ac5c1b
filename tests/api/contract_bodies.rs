//! What a body must look like: objects written as objects, a JSON media type, and
//! problems that name the missing field at its parent's pointer. Nothing is stored for a
//! refused body.

use crate::contract_common::{assert_pointer, post_as, post_text, stored};
use crate::helpers::{assert_problem, harmonic_request, spawn_app, table1};
use serde_json::{Value, json};

/// A valid body for each JSON route.
fn valid_bodies() -> Vec<(&'static str, Value)> {
    vec![
        ("/api/v1/simulations", harmonic_request()),
        (
            "/api/v1/sweeps",
            json!({"base": harmonic_request(), "vary": {"k_s": [150, 250]}}),
        ),
        (
            "/api/v1/fits",
            json!({"experiment": "x", "model": table1(), "free": ["k_s"]}),
        ),
        ("/api/v1/modal", json!({"params": table1()})),
        (
            "/api/v1/design",
            json!({"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 1.5, "target_zeta": 0.3}),
        ),
        (
            "/api/v1/scale",
            json!({"params": table1(), "scale": {"length_scale": 10}}),
        ),
        ("/api/v1/compare", json!({"runs": ["a", "b"]})),
    ]
}

#[tokio::test]
async fn objects_written_as_arrays_are_refused_at_their_pointer_on_every_body() {
    let app = spawn_app().await;
    let positional = json!([1.6, 0.6, 200, 8, 10000]);
    let with = |mut body: Value, path: &[&str], value: Value| {
        let (last, parents) = path.split_last().unwrap();
        let mut at = &mut body;
        for key in parents {
            at = &mut at[*key];
        }
        at[*last] = value;
        body
    };
    let bodies = valid_bodies();
    let body = |route: &str| bodies.iter().find(|(r, _)| *r == route).unwrap().1.clone();
    let cases = [
        (
            "/api/v1/simulations",
            with(body("/api/v1/simulations"), &["params"], positional.clone()),
            "/params",
        ),
        (
            "/api/v1/simulations",
            with(
                with(
                    body("/api/v1/simulations"),
                    &["excitation"],
                    json!({"kind": "none"}),
                ),
                &["initial"],
                json!([0.01, 0, 0, 0]),
            ),
            "/initial",
        ),
        (
            "/api/v1/simulations",
            with(
                body("/api/v1/simulations"),
                &["excitation"],
                json!(["harmonic", 0.01, 2.9]),
            ),
            "/excitation",
        ),
        (
            "/api/v1/sweeps",
            with(
                body("/api/v1/sweeps"),
                &["base", "params"],
                positional.clone(),
            ),
            "/base/params",
        ),
        (
            "/api/v1/sweeps",
            with(body("/api/v1/sweeps"), &["scale"], json!([10, "froude"])),
            "/scale",
        ),
        (
            "/api/v1/fits",
            with(body("/api/v1/fits"), &["model"], positional.clone()),
            "/model",
        ),
        (
            "/api/v1/modal",
            with(body("/api/v1/modal"), &["params"], positional.clone()),
            "/params",
        ),
        ("/api/v1/design", json!([1.6, 0.6, 10000, 0, 1.5, 0.3]), ""),
        (
            "/api/v1/scale",
            with(body("/api/v1/scale"), &["params"], positional.clone()),
            "/params",
        ),
        (
            "/api/v1/scale",
            with(body("/api/v1/scale"), &["scale"], json!([10])),
            "/scale",
        ),
        (
            "/api/v1/compare",
            json!([["a", "b"], "z_s", null, null, null]),
            "",
        ),
    ];
    for (route, body, pointer) in cases {
        let (status, problem) = app.post_json(route, &body).await;
        assert_pointer(status, &problem, pointer);
        assert!(
            problem["detail"].as_str().unwrap().contains("object"),
            "{route}: {problem}"
        );
    }
    // A range written as an array is not read by position either.
    let mut sweep = body("/api/v1/sweeps");
    sweep["vary"] = json!({"k_s": [100, 1000, 3, "log"]});
    let (status, problem) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_pointer(status, &problem, "/vary/k_s/3");
    assert_eq!(stored(&app).await, (0, 0));
    app.stop().await;
}

#[tokio::test]
async fn json_bodies_need_a_json_media_type() {
    let app = spawn_app().await;
    for (route, body) in valid_bodies() {
        let text = body.to_string();
        for content_type in [
            None,
            Some("text/plain"),
            Some("application/x-www-form-urlencoded"),
        ] {
            let r = post_as(&app, route, content_type, &text).await;
            let problem = assert_problem(r, 415, "unsupported_media_type").await;
            assert!(
                problem["detail"]
                    .as_str()
                    .unwrap()
                    .contains("application/json"),
                "{route} {content_type:?}: {problem}"
            );
        }
    }
    assert_eq!(stored(&app).await, (0, 0));
    // A charset parameter and a `+json` type are JSON.
    let body = harmonic_request().to_string();
    for content_type in [
        "application/json; charset=utf-8",
        "application/vnd.lab+json",
    ] {
        let r = post_as(&app, "/api/v1/simulations", Some(content_type), &body).await;
        assert_eq!(r.status().as_u16(), 202, "{content_type}");
    }
    app.stop().await;
}

#[tokio::test]
async fn a_missing_field_is_named_at_its_parents_pointer() {
    let app = spawn_app().await;
    let mut body = harmonic_request();
    body.as_object_mut().unwrap().remove("sample_rate_hz");
    let (status, problem) = post_text(&app, "/api/v1/simulations", &body.to_string()).await;
    assert_pointer(status, &problem, "");
    assert_eq!(
        problem["detail"], "missing field `sample_rate_hz`",
        "{problem}"
    );
    assert_eq!(
        problem["errors"][0],
        json!({"pointer": "", "detail": "missing field `sample_rate_hz`"})
    );
    let mut body = harmonic_request();
    body["params"] = json!({"m_s": 1});
    let (status, problem) = app.post_json("/api/v1/simulations", &body).await;
    assert_pointer(status, &problem, "/params");
    assert_eq!(
        problem["detail"], "/params: missing field `m_u`",
        "{problem}"
    );
    assert_eq!(problem["errors"][0]["detail"], "missing field `m_u`");
    // The same in a sweep's base.
    let mut sweep = json!({"base": harmonic_request(), "vary": {"k_s": [150]}});
    sweep["base"].as_object_mut().unwrap().remove("duration_s");
    let (status, problem) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_pointer(status, &problem, "/base");
    assert_eq!(problem["detail"], "/base: missing field `duration_s`");
    assert_eq!(stored(&app).await, (0, 0));
    app.stop().await;
}
