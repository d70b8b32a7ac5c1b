//! The comparison API and the plots: oracles are two samplings of one simulation, and the
//! shared Tracker sample against a simulation of the bench that generated it.

use crate::helpers::{TestApp, assert_problem, spawn_app, table1};
use serde_json::{Value, json};

fn release(rate: f64) -> Value {
    json!({
        "name": format!("release at {rate} Hz"),
        "params": table1(),
        "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
        "duration_s": 5, "sample_rate_hz": rate
    })
}

async fn simulate(app: &TestApp, request: &Value) -> String {
    let run = app.submit_and_follow("/api/v1/simulations", request).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    run["id"].as_str().unwrap().to_string()
}

async fn upload_sample(app: &TestApp) -> String {
    let r = app
        .client
        .post(app.url("/api/v1/experiments?name=sample%20track&test=free"))
        .header("content-type", "text/plain")
        .body(include_bytes!("../fixtures/tracker/sample_tracker_tab.txt").to_vec())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let run: Value = r.json().await.unwrap();
    run["id"].as_str().unwrap().to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_samplings_of_one_simulation_agree_after_alignment() {
    let app = spawn_app().await;
    let coarse = simulate(&app, &release(60.0)).await;
    let fine = simulate(&app, &release(1000.0)).await;
    let (status, c) = app
        .get_json(&format!(
            "/api/v1/compare?runs={coarse},{fine}&channel=z_s&points=500"
        ))
        .await;
    assert_eq!(status, 200, "{c}");
    assert_eq!(c["reference"], coarse.as_str());
    assert_eq!(c["unit"], "m");
    let run = &c["runs"][1];
    assert_eq!(run["alignment"], "release");
    assert!(run["lag_s"].as_f64().unwrap().abs() < 1e-9);
    assert!(run["offset_m"].as_f64().unwrap().abs() < 1e-9);
    let m = &run["metrics"];
    // Both are exact samplings of the same response: the 1 kHz run, resampled at the
    // 60 Hz instants (multiples of 1/60 s fall between 1 ms samples), differs only by
    // linear interpolation over 1 ms.
    assert!(m["rmse"].as_f64().unwrap() < 1e-4, "{m}");
    assert!(m["r2"].as_f64().unwrap() > 0.9999, "{m}");
    let df = run["differences"]["frequency_hz"]["rel"].as_f64().unwrap();
    assert!(df.abs() < 1e-3, "{df}");
    // Absolute heights: a release from 0.55 m starts there.
    let y0 = c["runs"][0]["series"]["y"][0].as_f64().unwrap();
    assert!((y0 - 0.55).abs() < 1e-9, "{y0}");
    assert!(c["runs"][0]["series"]["t"].as_array().unwrap().len() <= 502);
    assert!(c["runs"][0]["metrics"].is_null());
    assert_eq!(
        c["spectra"]["f_hz"].as_array().unwrap().len(),
        c["spectra"]["amplitudes"][&coarse]
            .as_array()
            .unwrap()
            .len()
    );
    // POST gives the same answer.
    let (status, posted) = app
        .post_json(
            "/api/v1/compare",
            &json!({"runs": [coarse, fine], "points": 500}),
        )
        .await;
    assert_eq!(status, 200);
    assert_eq!(posted["runs"][1]["metrics"], c["runs"][1]["metrics"]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_shared_track_matches_a_simulation_of_its_bench_to_the_marking_noise() {
    let app = spawn_app().await;
    let track = upload_sample(&app).await;
    // The bench that generated the sample (see the Tracker notes): released by the body.
    let sim = simulate(&app, &json!({
        "name": "model of the sample bench",
        "params": {"m_s": 2.5, "m_u": 0.6, "k_s": 332, "c_s": 15.3, "k_t": 1660},
        "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37, "lift": "body"},
        "duration_s": 3, "sample_rate_hz": 600
    }))
    .await;
    let (status, c) = app
        .get_json(&format!(
            "/api/v1/compare?runs={track},{sim}&reference={track}"
        ))
        .await;
    assert_eq!(status, 200, "{c}");
    let run = &c["runs"][1];
    assert_eq!(run["alignment"], "release");
    let m = &run["metrics"];
    // The track carries 0.7 mm of marking noise and Tracker's rounding.
    let rmse = m["rmse"].as_f64().unwrap();
    assert!((0.0003..0.0015).contains(&rmse), "{m}");
    assert!(m["r2"].as_f64().unwrap() > 0.99, "{m}");
    assert!(run["lag_s"].as_f64().unwrap().abs() < 0.02, "{run}");
    assert!(run["offset_m"].as_f64().unwrap().abs() < 0.002, "{run}");
    let df = run["differences"]["frequency_hz"]["rel"].as_f64().unwrap();
    assert!(df.abs() < 0.01, "{df}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_comparisons_are_clear_problems() {
    let app = spawn_app().await;
    let a = simulate(&app, &release(60.0)).await;
    let track = upload_sample(&app).await;
    let p = assert_problem(
        app.get(&format!("/api/v1/compare?runs={a}")).await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(p["parameter"], "runs");
    let nine = vec![a.clone(); 9].join(",");
    let p = assert_problem(
        app.get(&format!("/api/v1/compare?runs={nine}")).await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(p["parameter"], "runs");
    let p = assert_problem(
        app.get(&format!("/api/v1/compare?runs={a},0000")).await,
        404,
        "not_found",
    )
    .await;
    assert_eq!(p["run"], "0000");
    let p = assert_problem(
        app.get(&format!("/api/v1/compare?runs={a},{track}&channel=z_u"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(p["run"], track.as_str());
    let p = assert_problem(
        app.get(&format!("/api/v1/compare?runs={a},{track}&reference=x"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(p["parameter"], "reference");
    assert_problem(
        app.get(&format!("/api/v1/compare?runs={a},{track}&align=sideways"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn plots_are_labelled_svg_or_png_and_escape_names() {
    let app = spawn_app().await;
    let mut request = release(60.0);
    request["name"] = json!("<b>group 3</b> & co");
    let a = simulate(&app, &request).await;
    let track = upload_sample(&app).await;
    let r = app
        .get(&format!("/api/v1/runs/{a}/plot.svg?channel=z_s"))
        .await;
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(r.headers()["content-type"], "image/svg+xml");
    let svg = r.text().await.unwrap();
    assert!(
        svg.starts_with("<svg")
            && svg.contains("time t [s]")
            && svg.contains("sprung displacement z_s [m]")
    );
    assert!(svg.contains("&lt;b&gt;group 3&lt;/b&gt; &amp; co") && !svg.contains("<b>"));
    let again = app
        .get(&format!("/api/v1/runs/{a}/plot.svg?channel=z_s"))
        .await
        .text()
        .await
        .unwrap();
    assert_eq!(svg, again, "plots are deterministic");
    let spectrum = app
        .get(&format!("/api/v1/runs/{a}/plot.svg?domain=frequency"))
        .await
        .text()
        .await
        .unwrap();
    assert!(spectrum.contains("frequency f [Hz]"));
    let png = app
        .get(&format!("/api/v1/runs/{a}/plot.png?width=640&height=400"))
        .await;
    assert_eq!(png.headers()["content-type"], "image/png");
    let bytes = png.bytes().await.unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(
        u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]),
        640
    );
    let compare = app
        .get(&format!(
            "/api/v1/compare/plot.svg?runs={track},{a}&residuals=true"
        ))
        .await;
    assert_eq!(compare.status().as_u16(), 200);
    let svg = compare.text().await.unwrap();
    assert!(svg.contains("(reference)") && svg.contains("residual (run − reference)"));
    let compare_png = app
        .get(&format!(
            "/api/v1/compare/plot.png?runs={track},{a}&domain=frequency"
        ))
        .await;
    assert_eq!(compare_png.headers()["content-type"], "image/png");
    let p = assert_problem(
        app.get(&format!("/api/v1/runs/{a}/plot.svg?width=10"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    assert_eq!(p["parameter"], "width");
    assert_problem(
        app.get("/api/v1/runs/nope/plot.png").await,
        404,
        "not_found",
    )
    .await;
    assert_problem(
        app.get(&format!("/api/v1/runs/{a}/plot.svg?domain=space"))
            .await,
        422,
        "invalid_parameters",
    )
    .await;
    app.stop().await;
}
