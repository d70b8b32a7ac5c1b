//! Durability: jobs accepted before the process is killed (SIGKILL) finish after a restart,
//! each exactly once; SIGTERM stops the server within its drain time, slow clients and a
//! long sweep included, and what it interrupted runs after the restart. These tests run
//! the real binary as a child process.

use crate::binary::{start, start_with};
use crate::helpers::{follow_url, harmonic_request, is_final, poll_until};
use serde_json::Value;
use sqlx::Row;

use std::path::Path;
use std::process::{Command, Stdio};

/// Runs `quartercar health` (the container health check) against `url`.
fn health(url: &str) -> bool {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(["health", "--url", url])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("the binary runs")
        .success()
}

async fn submit(client: &reqwest::Client, base: &str, request: &Value) -> String {
    let r = client
        .post(format!("{base}/api/v1/simulations"))
        .json(request)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let run: Value = r.json().await.unwrap();
    run["id"].as_str().unwrap().to_string()
}

async fn wait_all_succeeded(client: &reqwest::Client, base: &str, ids: &[String]) {
    for id in ids {
        let run = follow_url(client, &format!("{base}/api/v1/runs/{id}")).await;
        assert_eq!(run["status"], "succeeded", "run {id}");
    }
}

/// Channels stored per run and job attempts, read from the database file itself.
async fn stored_rows(db: &Path) -> Vec<(String, i64, i64)> {
    let url = format!("sqlite://{}", db.display());
    let pool = sqlx::SqlitePool::connect(&url).await.unwrap();
    let rows = sqlx::query(
        "select r.id, (select count(*) from run_channels c where c.run_seq = r.seq), j.attempts \
         from runs r join jobs j on j.run_seq = r.seq order by r.seq",
    )
    .fetch_all(&pool)
    .await
    .unwrap();
    pool.close().await;
    rows.iter()
        .map(|r| (r.get(0), r.get(1), r.get(2)))
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn queued_jobs_survive_sigkill_and_run_once_after_restart() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let client = reqwest::Client::new();
    let mut server = start(&db, 0);
    let mut ids = Vec::new();
    for _ in 0..6 {
        ids.push(submit(&client, &server.base, &harmonic_request()).await);
    }
    server.child.kill().unwrap(); // SIGKILL: no chance to clean up
    server.child.wait().unwrap();
    let mut server = start(&db, 2);
    wait_all_succeeded(&client, &server.base, &ids).await;
    assert!(
        health(&format!("{}/healthz", server.base)),
        "the health command sees the server"
    );
    server.child.kill().unwrap();
    server.child.wait().unwrap();
    assert!(
        !health(&format!("{}/healthz", server.base)),
        "and reports a dead one"
    );
    let rows = stored_rows(&db).await;
    assert_eq!(rows.len(), 6, "no run lost, none added");
    for (id, channels, attempts) in rows {
        assert_eq!(channels, 4, "run {id} stored its channels exactly once");
        assert_eq!(attempts, 1);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_killed_while_running_reruns_and_stores_one_result() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let client = reqwest::Client::new();
    let mut server = start(&db, 1);
    let mut request = harmonic_request();
    request["duration_s"] = serde_json::json!(1999.9);
    let mut ids = Vec::new();
    for _ in 0..4 {
        ids.push(submit(&client, &server.base, &request).await);
    }
    // Kill as soon as a job is seen running (the single worker takes them one by one).
    let runs = format!("{}/api/v1/runs?limit=500", server.base);
    poll_until("a job to be running", async || {
        let page: Value = client
            .get(&runs)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        let listed = page["runs"].as_array().unwrap();
        assert!(
            !listed.iter().all(is_final),
            "every job ended before one was seen running: {page}"
        );
        listed
            .iter()
            .any(|r| r["status"] == "running")
            .then_some(())
    })
    .await;
    server.child.kill().unwrap();
    server.child.wait().unwrap();
    let mut server = start(&db, 2);
    wait_all_succeeded(&client, &server.base, &ids).await;
    let samples: Value = client
        .get(format!(
            "{}/api/v1/runs/{}/samples?channels=z_s",
            server.base, ids[0]
        ))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(samples["z_s"].as_array().unwrap().len(), 1_999_901);
    server.child.kill().unwrap();
    server.child.wait().unwrap();
    let rows = stored_rows(&db).await;
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|(_, channels, _)| *channels == 4));
    assert!(
        rows.iter().any(|(_, _, attempts)| *attempts >= 2),
        "the interrupted job ran again: {rows:?}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_drains_and_exits_cleanly_after_finishing_the_running_job() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let client = reqwest::Client::new();
    let mut server = start(&db, 1);
    let id = submit(&client, &server.base, &harmonic_request()).await;
    let status = Command::new("kill")
        .args(["-TERM", &server.child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let child = &mut server.child;
    let code = poll_until("the server to stop after SIGTERM", async || {
        child.try_wait().unwrap()
    })
    .await;
    assert!(code.success(), "exit status {code}");
    // The accepted job is either finished or still queued for the next start, never lost.
    let mut server = start(&db, 1);
    wait_all_succeeded(&client, &server.base, &[id]).await;
    server.child.kill().unwrap();
    server.child.wait().unwrap();
}

#[test]
fn sigterm_the_moment_the_server_says_it_listens_is_a_clean_stop() {
    // The handler used to be installed only once the serving task awaited its signal,
    // a moment after it could already answer: a SIGTERM then took the default action and
    // killed the process. Sent as soon as the address is printed, each must be a stop.
    let dir = tempfile::tempdir().unwrap();
    for round in 0..20 {
        let mut server = start(&dir.path().join(format!("early-{round}.db")), 1);
        let pid = server.child.id().to_string();
        let sent = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
        assert!(sent.success());
        let code = server.child.wait().unwrap();
        assert!(code.success(), "round {round}: exit status {code}");
    }
}

/// A sweep that keeps one debug-build worker busy for many seconds (12 000 points of 2 001
/// samples).
fn long_sweep() -> Value {
    serde_json::json!({
        "base": {
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 2, "sample_rate_hz": 1000
        },
        "vary": {"k_s": {"from": 100, "to": 400, "steps": 12000}}
    })
}

/// Submits the sweep `request`; its id.
async fn submit_sweep(client: &reqwest::Client, base: &str, request: &Value) -> String {
    let r = client
        .post(format!("{base}/api/v1/sweeps"))
        .json(request)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let sweep: Value = r.json().await.unwrap();
    sweep["id"].as_str().unwrap().to_string()
}

/// Follows the job of sweep `id` until `far_enough` says so of its document, which it
/// returns; the sweep must not end before.
async fn watch_sweep(
    client: &reqwest::Client,
    base: &str,
    id: &str,
    far_enough: impl Fn(&Value) -> bool,
) -> Value {
    let url = format!("{base}/api/v1/jobs/{id}");
    poll_until("the sweep to run", async || {
        let job: Value = client.get(&url).send().await.unwrap().json().await.unwrap();
        assert!(
            !is_final(&job),
            "the sweep ended before the test could stop it: {job}"
        );
        far_enough(&job).then_some(job)
    })
    .await
}

/// Status and attempts of the job whose id, or whose run's id, is `id`, read from the
/// database file.
async fn job_row(db: &Path, id: &str) -> (String, i64) {
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    let row = sqlx::query(
        "select j.status, j.attempts from jobs j left join runs r on j.run_seq = r.seq \
         where j.id = ?1 or r.id = ?1",
    )
    .bind(id)
    .fetch_one(&pool)
    .await
    .unwrap();
    pool.close().await;
    (row.get(0), row.get(1))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_stops_within_the_drain_time_despite_slow_clients_and_a_long_sweep() {
    use tokio::io::AsyncWriteExt;
    const DRAIN_S: u64 = 4;
    // Exit within the drain plus this: the database close and the process's end are
    // bounded at 3 s together; the rest is room for a loaded machine.
    const MARGIN_S: u64 = 10;
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let client = reqwest::Client::new();
    let drain = DRAIN_S.to_string();
    // A header timeout beyond the drain: only the deadline can end the slow clients.
    let flags = ["--drain-seconds", &drain, "--header-timeout-seconds", "300"];
    let mut server = start_with(&db, 1, &flags);
    let sweep_id = submit_sweep(&client, &server.base, &long_sweep()).await;
    // Queued behind the sweep on the one worker: it must not start once the signal came.
    let waiting = submit(&client, &server.base, &harmonic_request()).await;
    watch_sweep(&client, &server.base, &sweep_id, |job| {
        job["status"] == "running"
    })
    .await;
    let address = server.base.trim_start_matches("http://").to_string();
    let mut slow = Vec::new();
    for _ in 0..20 {
        let mut stream = tokio::net::TcpStream::connect(&address).await.unwrap();
        stream
            .write_all(b"GET /healthz HTTP/1.1\r\nhost: 127.0.0.1\r\nx-never: ends")
            .await
            .unwrap();
        slow.push(stream);
    }
    let signalled = std::time::Instant::now();
    let status = Command::new("kill")
        .args(["-TERM", &server.child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let bound = std::time::Duration::from_secs(DRAIN_S + MARGIN_S);
    let code = loop {
        if let Some(code) = server.child.try_wait().unwrap() {
            break code;
        }
        assert!(
            signalled.elapsed() < bound,
            "still running {bound:?} after SIGTERM (drain {DRAIN_S} s)"
        );
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    };
    let took = signalled.elapsed();
    eprintln!("stopped {took:?} after SIGTERM with 20 slow clients and a sweep running");
    assert!(code.success(), "exit status {code}");
    drop(slow);
    // The sweep finished in the drain or went back to the queue; never failed or lost.
    let (status, attempts) = job_row(&db, &sweep_id).await;
    eprintln!("the sweep is {status} after {attempts} counted attempts");
    assert!(
        ["queued", "succeeded", "running"].contains(&status.as_str()),
        "the sweep is {status} after the stop"
    );
    // The job behind it never started.
    assert_eq!(job_row(&db, &waiting).await, ("queued".to_string(), 0));
    let mut server = start(&db, 1);
    let done = follow_url(
        &client,
        &format!("{}/api/v1/sweeps/{sweep_id}", server.base),
    )
    .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(done["result"]["points"], 12000);
    wait_all_succeeded(&client, &server.base, &[waiting]).await;
    server.child.kill().unwrap();
    server.child.wait().unwrap();
}

/// Runs `quartercar db check` on `db`: whether SQLite finds the file sound, and what it
/// said.
fn db_check(db: &Path) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(["db", "check", "--database"])
        .arg(db)
        .output()
        .expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `select count(*) …` of `sql` on the database file.
async fn count(db: &Path, sql: &str) -> i64 {
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    let n = sqlx::query_scalar(sql).fetch_one(&pool).await.expect(sql);
    pool.close().await;
    n
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_killed_while_running_finishes_once_after_restart_with_its_whole_table() {
    if crate::postgres::selected() {
        // The binary runs on a SQLite file here; the SQLite pass has run this already, and
        // tests/api/processes.rs kills a worker on PostgreSQL.
        println!("skipped on the PostgreSQL pass: a_sweep_killed_… runs on SQLite only");
        return;
    }
    const TRACES: [usize; 2] = [3, 11_000];
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let client = reqwest::Client::new();
    let mut server = start(&db, 2);
    let mut request = long_sweep();
    request["store_traces"] = serde_json::json!(TRACES);
    let sweep_id = submit_sweep(&client, &server.base, &request).await;
    let mut simulations = Vec::new();
    for _ in 0..3 {
        simulations.push(submit(&client, &server.base, &harmonic_request()).await);
    }
    let job = watch_sweep(&client, &server.base, &sweep_id, |job| {
        job["status"] == "running" && job["progress"].as_f64().unwrap() > 0.0
    })
    .await;
    let progress = job["progress"].as_f64().unwrap();
    server.child.kill().unwrap(); // SIGKILL in the middle of the grid
    server.child.wait().unwrap();
    eprintln!("killed the sweep at progress {progress:.3}");
    assert_eq!(
        job_row(&db, &sweep_id).await,
        ("running".to_string(), 1),
        "the killed attempt is on record"
    );

    let mut server = start(&db, 2);
    let done = follow_url(
        &client,
        &format!("{}/api/v1/sweeps/{sweep_id}", server.base),
    )
    .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let result = &done["result"];
    assert_eq!(result["points"], 12000);
    for (name, column) in result["table"].as_object().unwrap() {
        assert_eq!(column.as_array().unwrap().len(), 12000, "column {name}");
    }
    let csv = client
        .get(format!(
            "{}/api/v1/sweeps/{sweep_id}?format=csv",
            server.base
        ))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert_eq!(csv.lines().count(), 12001, "a header and one row a point");
    let traces = result["traces"].as_array().unwrap();
    assert_eq!(traces.len(), TRACES.len(), "{traces:?}");
    for trace in traces {
        let run = follow_url(
            &client,
            &format!(
                "{}/api/v1/runs/{}",
                server.base,
                trace["run"].as_str().unwrap()
            ),
        )
        .await;
        assert_eq!(run["status"], "succeeded", "{run}");
        assert_eq!(run["n_samples"], 2001, "{run}");
    }
    wait_all_succeeded(&client, &server.base, &simulations).await;
    server.child.kill().unwrap();
    server.child.wait().unwrap();

    // Once each: the sweep's second attempt is its last, its traces were stored once,
    // every simulation has one run of four channels.
    assert_eq!(job_row(&db, &sweep_id).await, ("succeeded".to_string(), 2));
    assert_eq!(
        count(
            &db,
            "select count(*) from run_tags where key = 'sweep_point'"
        )
        .await,
        TRACES.len() as i64,
        "trace runs are not duplicated"
    );
    assert_eq!(
        count(&db, "select count(*) from runs").await,
        (simulations.len() + TRACES.len()) as i64
    );
    let rows = stored_rows(&db).await;
    assert_eq!(rows.len(), simulations.len(), "{rows:?}");
    for (id, channels, attempts) in rows {
        assert_eq!(channels, 4, "run {id}");
        assert!((1..=2).contains(&attempts), "run {id}: {attempts} attempts");
    }
    assert_eq!(
        count(&db, "select count(*) from jobs where status <> 'succeeded'").await,
        0
    );
    let (sound, said) = db_check(&db);
    assert!(sound, "db check: {said}");
}
