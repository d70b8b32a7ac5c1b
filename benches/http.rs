//! End-to-end throughput: 8 concurrent clients each `POST /api/v1/simulations?wait=10` of
//! the `linear_single_10k` case, then `GET .../samples?channels=t,z_s`, against the real
//! server on loopback with a fresh SQLite file. Run with `cargo bench --bench http`.
//! Prints runs per second (whole round trips) as JSON.

use quartercar::app::{App, ServeConfig};
use serde_json::json;
use std::time::Instant;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const CLIENTS: usize = 8;
const RUNS_PER_CLIENT: usize = 250;

fn main() {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .expect("runtime");
    runtime.block_on(run());
}

/// Median time [s] of uploading (parse, analyse, store) a 200 000-row, 4-column Tracker
/// export as a raw body, each time a new copy.
async fn upload_200k(client: &reqwest::Client, base: &str) -> f64 {
    let file = quartercar::bench::tracker_export(200_000);
    let mut times = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        let r = client
            .post(format!("{base}/api/v1/experiments?copy=true&name=bench"))
            .header("content-type", "text/plain")
            .body(file.clone())
            .send()
            .await
            .expect("upload");
        assert!(r.status().is_success(), "upload answered {}", r.status());
        let _ = r.bytes().await;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

async fn run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("bench.db");
    let config = ServeConfig::for_database(db.to_str().expect("utf-8 path"));
    let app = App::build(&config).await.expect("app starts");
    let base = format!("http://{}", app.addr);
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run(async {
        let _ = stopped.await;
    }));
    let request = json!({
        "name": "linear_single_10k",
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": 10, "sample_rate_hz": 1000
    });
    let client = reqwest::Client::new();
    let start = Instant::now();
    let tasks: Vec<_> = (0..CLIENTS)
        .map(|_| {
            let (client, base, request) = (client.clone(), base.clone(), request.clone());
            tokio::spawn(async move {
                for _ in 0..RUNS_PER_CLIENT {
                    let r = client
                        .post(format!("{base}/api/v1/simulations?wait=10"))
                        .json(&request)
                        .send()
                        .await
                        .expect("post");
                    assert_eq!(r.status().as_u16(), 201, "run not finished within wait");
                    let run: serde_json::Value = r.json().await.expect("run json");
                    let id = run["id"].as_str().expect("id");
                    let samples = client
                        .get(format!("{base}/api/v1/runs/{id}/samples?channels=t,z_s"))
                        .send()
                        .await
                        .expect("get")
                        .bytes()
                        .await
                        .expect("body");
                    assert!(samples.len() > 100_000);
                }
            })
        })
        .collect();
    for t in tasks {
        t.await.expect("client");
    }
    let seconds = start.elapsed().as_secs_f64();
    let runs = CLIENTS * RUNS_PER_CLIENT;
    let upload = upload_200k(&client, &base).await;
    println!(
        "{}",
        json!({"cases": [
            {"name": "http_simulate_and_fetch_10k", "clients": CLIENTS, "runs": runs,
             "seconds": seconds, "runs_per_s": runs as f64 / seconds},
            {"name": "http_upload_200k_rows", "rows": 200_000, "seconds": upload}
        ]})
    );
    let _ = stop.send(());
    let _ = server.await;
}
