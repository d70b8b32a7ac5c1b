//! Lists carry summaries: a run's long road profile is left out of the runs list, whose
//! size stays bounded, and kept whole on the run resource.

use crate::helpers::{spawn_app_with, table1};
use serde_json::json;

#[tokio::test]
async fn the_runs_list_summarises_long_profiles_and_the_run_keeps_them_whole() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let points = 400_000;
    let t_s: Vec<f64> = (0..points).map(|k| f64::from(k) * 1e-3).collect();
    let z_r_m: Vec<f64> = (0..points)
        .map(|k| 0.01 * (f64::from(k) * 1e-2).sin())
        .collect();
    let request = json!({
        "name": "long profile",
        "params": table1(),
        "excitation": {"kind": "profile", "t_s": t_s, "z_r_m": z_r_m},
        "duration_s": 10,
        "sample_rate_hz": 1000
    });
    let mut ids = Vec::new();
    for _ in 0..3 {
        let (status, run) = app.post_json("/api/v1/simulations", &request).await;
        assert_eq!(status, 202, "{run}");
        ids.push(run["id"].as_str().unwrap().to_string());
    }
    let list = app.get("/api/v1/runs?limit=50").await;
    assert_eq!(list.status().as_u16(), 200);
    let text = list.text().await.unwrap();
    // Three runs whose profiles are ~8 MB of JSON each: the list is a few kilobytes.
    assert!(text.len() < 20_000, "{} bytes", text.len());
    let page: serde_json::Value = serde_json::from_str(&text).unwrap();
    let runs = page["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for run in runs {
        assert_eq!(
            run["excitation"],
            json!({"kind": "profile", "summary": true, "points": points, "duration_s": 399.999}),
        );
    }
    let (status, run) = app.get_json(&format!("/api/v1/runs/{}", ids[0])).await;
    assert_eq!(status, 200);
    assert_eq!(run["excitation"]["t_s"].as_array().unwrap().len(), 400_000);
    assert_eq!(
        run["excitation"]["z_r_m"].as_array().unwrap().len(),
        400_000
    );
    assert_eq!(run["excitation"]["z_r_m"][0].as_f64(), Some(0.0));
    assert!(run["excitation"].get("summary").is_none());
}
