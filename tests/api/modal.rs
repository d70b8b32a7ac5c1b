//! The synchronous modal route.

use crate::helpers::{assert_problem, spawn_app, table1};
use serde_json::json;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn modal_route_gives_both_papers_frequencies_and_the_transmissibility_peak() {
    let app = spawn_app().await;
    for (k_s, f_body) in [(200.0, 1.7617), (400.0, 2.4669)] {
        let mut params = table1();
        params["k_s"] = json!(k_s);
        let (status, body) = app
            .post_json("/api/v1/modal", &json!({"params": params}))
            .await;
        assert_eq!(status, 200, "{body}");
        let f = body["modal"]["body"]["f_undamped_hz"].as_f64().unwrap();
        assert!((f - f_body).abs() < 5e-5, "{f}");
        assert_eq!(
            body["frequency_response"]["f_hz"].as_array().unwrap().len(),
            200
        );
        assert_eq!(
            body["frequency_response"]["travel"]["mag"]
                .as_array()
                .unwrap()
                .len(),
            200
        );
    }
    let (_, body) = app
        .post_json(
            "/api/v1/modal",
            &json!({"params": table1(), "f_min_hz": 1, "f_max_hz": 3, "points": 5}),
        )
        .await;
    let peak = body["frequency_response"]["z_s_peak"]["f_hz"]
        .as_f64()
        .unwrap();
    assert!((peak - 1.694_749_513_317_496).abs() < 1e-6, "{peak}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn modal_route_rejects_bad_parameters_and_grids() {
    let app = spawn_app().await;
    let r = app
        .client
        .post(app.url("/api/v1/modal"))
        .json(&json!({"params": table1(), "f_min_hz": 5, "f_max_hz": 1}))
        .send()
        .await
        .unwrap();
    let problem = assert_problem(r, 422, "invalid_parameters").await;
    assert_eq!(problem["pointer"], "/f_max_hz");
    let mut params = table1();
    params["m_u"] = json!(-1);
    let r = app
        .client
        .post(app.url("/api/v1/modal"))
        .json(&json!({"params": params, "points": 1}))
        .send()
        .await
        .unwrap();
    let problem = assert_problem(r, 422, "invalid_parameters").await;
    assert_eq!(problem["pointer"], "/params/m_u");
    assert_eq!(problem["errors"].as_array().unwrap().len(), 2);
    app.stop().await;
}
