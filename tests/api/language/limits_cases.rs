//! The limits of a server: a full queue, bodies and uploads over their sizes, and the
//! conflicts of runs and sweeps that have not succeeded (no worker runs them).

use super::case::{delete, form, get, post, upload};
use super::catalogue::{Report, check_cases};
use crate::helpers::{harmonic_request, spawn_app_with, table1};
use serde_json::json;

/// `count` Tab rows of a one-track export at 60 fps.
fn export(count: usize) -> Vec<u8> {
    let rows: String = (0..count)
        .map(|n| format!("{:.3}\t{:.3}\r\n", n as f64 / 60.0, 0.5 - 0.01 * n as f64))
        .collect();
    format!("\tmass A\t\r\nt\ty\t\r\n{rows}").into_bytes()
}

/// Checks every case against a server without workers and with small limits.
pub async fn check(report: &mut Report) {
    let app = spawn_app_with(|c| {
        c.workers = 0;
        c.queue_capacity = 2;
        c.max_body_bytes = 8_192;
        c.max_upload_rows = 50;
        c.max_upload_bytes = 4_000;
    })
    .await;
    let (status, run) = app
        .post_json("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(status, 202, "{run}");
    let sim = run["id"].as_str().expect("run id").to_string();
    let job = run["links"]["job"].as_str().expect("job link").to_string();
    let sweep = json!({
        "base": {
            "params": table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 1, "sample_rate_hz": 100
        },
        "vary": {"k_s": [100, 200]}
    });
    let (status, queued) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{queued}");
    let sweep_id = queued["id"].as_str().expect("sweep id").to_string();
    let mut big = export(40);
    big.resize(5_000, b'\n');
    let waiting = vec![
        get(format!("/api/v1/runs/{sim}/samples")),
        get(format!("/api/v1/sweeps/{sweep_id}?format=csv")),
        post("/api/v1/simulations", &harmonic_request()),
        upload("", export(60)),
        upload("", big),
        upload("", vec![b'0'; 2 << 20]),
        form(&[], Some(vec![b'0'; 2 << 20])),
        post("/api/v1/simulations", &json!({"notes": "x".repeat(20_000)})),
    ];
    check_cases(&app, &waiting, report).await;
    for id in [&job, &format!("/api/v1/jobs/{sweep_id}")] {
        let (status, body) = app.delete(id).await;
        assert_eq!(status, 200, "{body}");
    }
    let cancelled = vec![
        get(format!("/api/v1/runs/{sim}/samples")),
        get(format!("/api/v1/sweeps/{sweep_id}?format=csv")),
        delete(job),
    ];
    check_cases(&app, &cancelled, report).await;
}
