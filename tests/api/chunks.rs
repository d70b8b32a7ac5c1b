//! Chunked sweeps through the API, on the selected backend: a sweep above the server's
//! work per chunk (`sweep_chunk_work`, forced small here) gives exactly the table and
//! traces it gives in one piece, is one sweep to clients, shows its progress as its
//! parts make it, and a cancel reaches every chunk.

use crate::helpers::{TestApp, poll_until, spawn_app, spawn_app_with};
use crate::sweeps::sweep;
use serde_json::{Value, json};

/// Samples of the base run of [`sweep`]: 2 s at 1 kHz, both ends included.
const SAMPLES: u64 = 2001;

/// The sweep's children (its chunks and assembly) in the database, with `condition`.
async fn children(app: &TestApp, condition: &str) -> i64 {
    app.count(&format!(
        "select count(*) from jobs where parent_seq is not null and {condition}"
    ))
    .await
}

/// A trace run's samples as the API serves them.
async fn samples(app: &TestApp, run: &str) -> Value {
    let (status, body) = app.get_json(&format!("/api/v1/runs/{run}/samples")).await;
    assert_eq!(status, 200, "{body}");
    body
}

#[tokio::test]
async fn a_sweep_in_chunks_gives_the_table_and_traces_it_gives_in_one_piece() {
    let whole = spawn_app().await;
    // Three points a chunk: 12 points are 4 chunks.
    let chunked = spawn_app_with(|c| c.sweep_chunk_work = 3 * SAMPLES).await;
    let mut body = sweep(json!({
        "k_s": {"from": 100, "to": 400, "steps": 4},
        "c_s": [4, 8, 16]
    }));
    body["store_traces"] = json!([5, 11]);
    body["scale"] = json!({"length_scale": 10, "time_scaling": "froude"});
    let one = whole.submit_and_follow("/api/v1/sweeps", &body).await;
    let parts = chunked.submit_and_follow("/api/v1/sweeps", &body).await;
    assert_eq!(one["status"], "succeeded", "{one}");
    assert_eq!(parts["status"], "succeeded", "{parts}");
    assert_eq!(parts["progress"], 1.0);
    let (a, b) = (&one["result"], &parts["result"]);
    for key in ["points", "vary", "columns", "factors", "table"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    // Every value, in the same order.
    let table = b["table"].as_object().expect("a table");
    assert!(table.len() > 20, "{:?}", table.keys());
    assert!(
        table
            .values()
            .all(|c| c.as_array().map(Vec::len) == Some(12))
    );
    // The traces: the same points, the same runs.
    let traces = |r: &Value| r["traces"].as_array().expect("traces").clone();
    let (ta, tb) = (traces(a), traces(b));
    assert_eq!(ta.len(), 2);
    for (x, y) in ta.iter().zip(&tb) {
        assert_eq!(x["point"], y["point"]);
        let (run_a, run_b) = (x["run"].as_str().unwrap(), y["run"].as_str().unwrap());
        assert_ne!(run_a, run_b);
        let (_, ra) = whole.get_json(&format!("/api/v1/runs/{run_a}")).await;
        let (_, rb) = chunked.get_json(&format!("/api/v1/runs/{run_b}")).await;
        assert_eq!(ra["params"], rb["params"]);
        assert_eq!(ra["status"], "succeeded");
        assert_eq!(samples(&whole, run_a).await, samples(&chunked, run_b).await);
    }
    // Four chunks and the assembly, all done; none of them is a sweep to clients.
    assert_eq!(whole.count("select count(*) from jobs").await, 1);
    assert_eq!(children(&chunked, "chunk is not null").await, 4);
    assert_eq!(children(&chunked, "status = 'succeeded'").await, 5);
    assert_eq!(
        children(&chunked, "result is not null").await,
        0,
        "the table once"
    );
    let (status, list) = chunked.get_json("/api/v1/sweeps").await;
    assert_eq!(status, 200, "{list}");
    assert_eq!(list["studies"].as_array().map(Vec::len), Some(1), "{list}");
    let id = parts["id"].as_str().unwrap();
    let (status, _) = chunked.get_json(&format!("/api/v1/jobs/{id}.0")).await;
    assert_eq!(status, 404, "a chunk is no job of its own");
    let (status, job) = chunked.get_json(&format!("/api/v1/jobs/{id}")).await;
    assert_eq!(status, 200);
    assert_eq!(job["status"], "succeeded");
}

#[tokio::test]
async fn a_chunked_sweep_waited_for_is_answered_when_its_assembly_stores_it() {
    let app = spawn_app_with(|c| c.sweep_chunk_work = 2 * SAMPLES).await;
    let r = app
        .client
        .post(app.url("/api/v1/sweeps?wait=60"))
        .json(&sweep(json!({"k_s": [100, 200, 300, 400, 500]})))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let created: Value = r.json().await.unwrap();
    assert_eq!(created["status"], "succeeded", "{created}");
    assert_eq!(
        created["result"]["table"]["k_s"],
        json!([100.0, 200.0, 300.0, 400.0, 500.0])
    );
    assert_eq!(children(&app, "chunk is not null").await, 3);
}

#[tokio::test]
async fn progress_moves_with_the_running_chunk_and_a_cancel_reaches_every_chunk() {
    // One worker, 8 chunks of 1 000 points each: a chunk takes a while even on a fast
    // machine, so the cancel finds the sweep between its first part and its last.
    let app = spawn_app_with(|c| {
        c.workers = 1;
        c.sweep_chunk_work = 1000 * SAMPLES;
    })
    .await;
    let body =
        sweep(json!({"k_s": {"from": 100, "to": 400, "steps": 2000}, "c_s": [4, 8, 12, 16]}));
    let (status, accepted) = app.post_json("/api/v1/sweeps", &body).await;
    assert_eq!(status, 202, "{accepted}");
    let id = accepted["id"].as_str().unwrap().to_string();
    let path = format!("/api/v1/jobs/{id}");
    // Progress counts the parts, eight chunks and the assembly, each as far as it has got
    // (exactly, in chunk_queue): it moves before the first part is stored.
    let progress = poll_until("the first chunk to report progress", async || {
        let (_, job) = app.get_json(&path).await;
        let p = job["progress"].as_f64().unwrap();
        (p > 0.0).then_some((job["status"].clone(), p))
    })
    .await;
    assert_eq!(progress.0, "running");
    assert!(progress.1 < 8.0 / 9.0, "{}", progress.1);

    let (status, cancelled) = app.delete(&path).await;
    assert_eq!(status, 200, "{cancelled}");
    assert_eq!(cancelled["status"], "cancelled");
    // The running chunk stops at its next heartbeat; the queued ones never start.
    poll_until("every chunk to end", async || {
        (children(&app, "status in ('queued', 'running')").await == 0).then_some(())
    })
    .await;
    assert!(children(&app, "status = 'cancelled'").await >= 1);
    assert_eq!(children(&app, "chunk is null").await, 0, "no assembly");
    assert_eq!(
        app.count(&format!(
            "select count(*) from jobs c join jobs p on p.seq = c.parent_seq \
             where p.id = '{id}' and c.started_at > p.finished_at"
        ))
        .await,
        0,
        "no chunk started after the cancel"
    );
    let (_, job) = app.get_json(&path).await;
    assert_eq!(job["status"], "cancelled");
}
