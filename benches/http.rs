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

/// Median wall time [s] of `GET path` over 11 requests (body read in full).
async fn median_get(client: &reqwest::Client, url: &str) -> f64 {
    let mut times = Vec::new();
    for _ in 0..11 {
        let start = Instant::now();
        let r = client.get(url).send().await.expect("get");
        assert!(r.status().is_success(), "{url} answered {}", r.status());
        let _ = r.bytes().await;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Compare JSON, SVG and PNG of two 100 001-sample runs (10 s at 10 kHz).
async fn compare_100k(client: &reqwest::Client, base: &str) -> [f64; 3] {
    let mut ids = Vec::new();
    for k_s in [200, 400] {
        let request = json!({
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": k_s, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
            "duration_s": 10, "sample_rate_hz": 10000
        });
        let run: serde_json::Value = client
            .post(format!("{base}/api/v1/simulations?wait=30"))
            .json(&request)
            .send()
            .await
            .expect("post")
            .json()
            .await
            .expect("run");
        ids.push(run["id"].as_str().expect("id").to_string());
    }
    let q = format!("runs={},{}", ids[0], ids[1]);
    [
        median_get(client, &format!("{base}/api/v1/compare?{q}")).await,
        median_get(client, &format!("{base}/api/v1/compare/plot.svg?{q}")).await,
        median_get(client, &format!("{base}/api/v1/compare/plot.png?{q}")).await,
    ]
}

/// `GET /api/v1/runs` (first page and a filtered one) on a database of 10 000 runs.
async fn list_10k() -> f64 {
    use quartercar::jobs::JobSpec;
    use quartercar::store::{JobId, Owner, Store};
    use quartercar::wire::simulation::SimulationRequest;
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("list.db");
    let db = db.to_str().expect("utf-8 path");
    let store = Store::open(db).await.expect("store");
    let spec = JobSpec::Simulation.encode().expect("spec");
    for i in 0..10_000 {
        let request: SimulationRequest = serde_json::from_value(json!({
            "name": format!("run {i}"),
            "tags": {"group": (i % 20).to_string()},
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "none"}, "initial": {"z_s": 0.01},
            "duration_s": 1, "sample_rate_hz": 100
        }))
        .expect("request");
        let sim = request.validate(usize::MAX).expect("valid");
        store
            .insert_simulation(&JobId::new(), &sim, &spec, usize::MAX, &Owner::NONE)
            .await
            .expect("insert");
    }
    store.close().await;
    let mut config = ServeConfig::for_database(db);
    config.workers = 0;
    let app = App::build(&config).await.expect("app starts");
    let base = format!("http://{}", app.addr);
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run(async {
        let _ = stopped.await;
    }));
    let client = reqwest::Client::new();
    let first = median_get(&client, &format!("{base}/api/v1/runs?limit=50")).await;
    let filtered = median_get(
        &client,
        &format!("{base}/api/v1/runs?limit=50&tag=group:7&name=run%2099"),
    )
    .await;
    let _ = stop.send(());
    let _ = server.await;
    first.max(filtered)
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
    let compare = compare_100k(&client, &base).await;
    println!(
        "{}",
        json!({"cases": [
            {"name": "http_simulate_and_fetch_10k", "clients": CLIENTS, "runs": runs,
             "seconds": seconds, "runs_per_s": runs as f64 / seconds},
            {"name": "http_upload_200k_rows", "rows": 200_000, "seconds": upload},
            {"name": "http_compare_2x100k", "seconds": compare[0]},
            {"name": "http_compare_plot_svg_2x100k", "seconds": compare[1]},
            {"name": "http_compare_plot_png_2x100k", "seconds": compare[2]},
            {"name": "http_runs_list_of_10k", "seconds": list_10k().await}
        ]})
    );
    let _ = stop.send(());
    let _ = server.await;
}
