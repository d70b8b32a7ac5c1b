//! Several processes on one PostgreSQL database (the real binary, as child processes):
//! two API processes (`serve --workers 0`) and two worker processes (`worker`). Jobs
//! submitted through both APIs each complete exactly once; a worker killed with SIGKILL
//! in the middle of a job loses its lease and the other worker finishes the job once; an
//! API process killed leaves the other answering; a sweep in chunks is computed by both
//! workers and equals the sweep computed in one piece; PostgreSQL restarted under load:
//! every process reconnects and no accepted job is lost or run twice. Skipped, visibly,
//! without
//! `QUARTERCAR_TEST_BACKEND=postgres`.

use crate::helpers::{follow_url, harmonic_request, poll_until};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A child process, killed if the test fails.
struct Process {
    child: Child,
    /// The API's base URL (empty for a worker).
    base: String,
}

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `quartercar args…` and reads its first line (an API's address).
fn start(args: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("a first line");
    (child, line.trim().to_string())
}

fn api(database: &str) -> Process {
    api_with(database, &[])
}

/// An API process with `extra` flags.
fn api_with(database: &str, extra: &[&str]) -> Process {
    let mut args = vec![
        "serve",
        "--bind",
        "127.0.0.1:0",
        "--workers",
        "0",
        "--database",
        database,
    ];
    args.extend_from_slice(extra);
    let (child, line) = start(&args);
    let base = line
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    Process { child, base }
}

fn worker(database: &str) -> Process {
    let (child, line) = start(&[
        "worker",
        "--concurrency",
        "2",
        "--lease-seconds",
        "10",
        "--database",
        database,
    ]);
    assert!(line.starts_with("working with"), "{line}");
    Process {
        child,
        base: String::new(),
    }
}

/// A simulation of `duration_s` at 100 Hz.
fn simulation(duration_s: f64) -> Value {
    let mut request = harmonic_request();
    request["duration_s"] = json!(duration_s);
    request["sample_rate_hz"] = json!(100);
    request
}

async fn submit(client: &reqwest::Client, base: &str, request: &Value) -> String {
    let r = client
        .post(format!("{base}/api/v1/simulations"))
        .json(request)
        .send()
        .await
        .expect("the API answers");
    assert_eq!(r.status().as_u16(), 202);
    let run: Value = r.json().await.expect("json");
    run["id"].as_str().expect("id").to_string()
}

/// `select count(*) …` on the database.
async fn count(pool: &sqlx::PgPool, sql: &str) -> i64 {
    sqlx::query_scalar(sql).fetch_one(pool).await.expect(sql)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_apis_and_two_workers_complete_every_job_once_through_kills() {
    if !crate::postgres::selected() {
        println!("skipped: needs QUARTERCAR_TEST_BACKEND=postgres");
        return;
    }
    let database = crate::postgres::fresh_database().await;
    // The schema exists before four processes race to migrate it.
    quartercar::store::Store::open(&database)
        .await
        .expect("migrate")
        .close()
        .await;
    let apis = [api(&database), api(&database)];
    let mut workers = [worker(&database), worker(&database)];
    let client = reqwest::Client::new();
    let pool = sqlx::PgPool::connect(&database).await.expect("db");

    // 1,000 short jobs, through both APIs in turn.
    let request = simulation(1.0);
    for k in 0..1000 {
        submit(&client, &apis[k % 2].base, &request).await;
    }
    poll_until("1,000 jobs to succeed", async || {
        (count(
            &pool,
            "select count(*) from jobs where status = 'succeeded'",
        )
        .await
            == 1000)
            .then_some(())
    })
    .await;
    assert_eq!(count(&pool, "select count(*) from jobs").await, 1000);
    assert_eq!(
        count(&pool, "select count(*) from run_channels").await,
        4000
    );
    assert_eq!(
        count(&pool, "select count(*) from jobs where attempts <> 1").await,
        0,
        "no job ran twice"
    );

    // A long job, and the worker that runs it killed with SIGKILL.
    let long = submit(&client, &apis[0].base, &simulation(10_000.0)).await;
    let holder: String = poll_until("the long job to run", async || {
        sqlx::query_scalar::<_, Option<String>>(
            "select worker_id from jobs j join runs r on r.seq = j.run_seq \
             where r.id = $1 and j.status = 'running'",
        )
        .bind(&long)
        .fetch_optional(&pool)
        .await
        .expect("job")
        .flatten()
    })
    .await;
    let pid: u32 = holder
        .split('-')
        .next()
        .and_then(|p| p.parse().ok())
        .expect("worker ids start with the process id");
    let victim = workers
        .iter_mut()
        .find(|w| w.child.id() == pid)
        .expect("one of the two workers holds it");
    victim.child.kill().expect("SIGKILL");
    victim.child.wait().expect("reaped");
    let done = follow_url(&client, &format!("{}/api/v1/runs/{long}", apis[1].base)).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let attempts: i64 = sqlx::query_scalar(
        "select j.attempts from jobs j join runs r on r.seq = j.run_seq where r.id = $1",
    )
    .bind(&long)
    .fetch_one(&pool)
    .await
    .expect("attempts");
    assert_eq!(
        attempts, 2,
        "the killed attempt counts, the second one finished"
    );
    assert_eq!(
        count(&pool, "select count(*) from run_channels").await,
        4004
    );

    // An API process killed: the other keeps answering, and its jobs still run.
    let [mut first, second] = apis;
    first.child.kill().expect("SIGKILL");
    first.child.wait().expect("reaped");
    let after = submit(&client, &second.base, &request).await;
    let run = follow_url(&client, &format!("{}/api/v1/runs/{after}", second.base)).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    pool.close().await;
}

/// Jobs accepted (their run ids) and the other answers (by status, 0 for no answer) of a
/// client that submits without pause.
#[derive(Default)]
struct Submitted {
    accepted: Vec<String>,
    refused: BTreeMap<u16, usize>,
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn processes_reconnect_when_postgresql_restarts_under_load_and_lose_no_job() {
    if !crate::postgres::selected() {
        println!("skipped: needs QUARTERCAR_TEST_BACKEND=postgres");
        return;
    }
    // A cluster of this test's own, since it is stopped in the middle.
    let cluster = crate::postgres::Cluster::start().expect("a cluster of its own");
    let database = crate::postgres::database_on(&cluster.url("postgres")).await;
    quartercar::store::Store::open(&database)
        .await
        .expect("migrate")
        .close()
        .await;
    let api = api(&database);
    let mut workers = [worker(&database), worker(&database)];
    let client = reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap();

    // One client submits without pause throughout, as a lab script does: each submission
    // under a key of its own, repeated until it is accepted. A submission whose answer was
    // lost with the database (its commit may have happened) is repeated safely.
    let submitted = Arc::new(Mutex::new(Submitted::default()));
    let (stop, mut stopped) = tokio::sync::watch::channel(false);
    let submitter = {
        let (client, base, submitted) = (client.clone(), api.base.clone(), submitted.clone());
        tokio::spawn(async move {
            let request = simulation(5.0);
            let mut n = 0;
            while !*stopped.borrow_and_update() {
                n += 1;
                let key = format!("load-{n}");
                let since = std::time::Instant::now();
                loop {
                    assert!(
                        since.elapsed() < Duration::from_secs(300),
                        "{key} never accepted"
                    );
                    let sent = client
                        .post(format!("{base}/api/v1/simulations"))
                        .header("idempotency-key", &key)
                        .json(&request)
                        .send()
                        .await;
                    let status = match sent {
                        Ok(r) if r.status().as_u16() == 202 => {
                            let run: Value = r.json().await.expect("json");
                            let id = run["id"].as_str().expect("id").to_string();
                            submitted.lock().unwrap().accepted.push(id);
                            break;
                        }
                        Ok(r) => r.status().as_u16(),
                        Err(_) => 0,
                    };
                    *submitted.lock().unwrap().refused.entry(status).or_default() += 1;
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            }
        })
    };
    let accepted = || submitted.lock().unwrap().accepted.len();
    poll_until("50 jobs accepted", async || {
        (accepted() >= 50).then_some(())
    })
    .await;

    // The database goes away for a few seconds, connections and all, and comes back.
    cluster.stop().expect("stop PostgreSQL");
    let at_stop = accepted();
    tokio::time::sleep(Duration::from_secs(3)).await;
    cluster.start_again().expect("start PostgreSQL again");
    poll_until("50 more jobs accepted after the restart", async || {
        (accepted() >= at_stop + 50).then_some(())
    })
    .await;
    let _ = stop.send(true);
    submitter.await.expect("the submitter ends");
    let Submitted { accepted, refused } = std::mem::take(&mut *submitted.lock().unwrap());

    // Every submission was accepted once, and its job finishes, once: nothing more was
    // stored for a refused or repeated request.
    let distinct: std::collections::BTreeSet<&String> = accepted.iter().collect();
    assert_eq!(
        distinct.len(),
        accepted.len(),
        "a run accepted for two submissions"
    );
    let pool = sqlx::PgPool::connect(&database).await.expect("db");
    poll_until("every job to finish", async || {
        (count(
            &pool,
            "select count(*) from jobs where status in ('queued', 'running')",
        )
        .await
            == 0)
            .then_some(())
    })
    .await;
    let n = accepted.len() as i64;
    assert_eq!(count(&pool, "select count(*) from jobs").await, n);
    assert_eq!(
        count(
            &pool,
            "select count(*) from jobs where status = 'succeeded'"
        )
        .await,
        n
    );
    assert_eq!(count(&pool, "select count(*) from runs").await, n);
    assert_eq!(
        count(&pool, "select count(*) from run_channels").await,
        4 * n
    );
    // A refusal while the database was away is a 503 that says to retry, never a 500.
    assert!(
        refused.keys().all(|status| *status == 503),
        "answers other than 202: {refused:?}"
    );
    println!(
        "{n} jobs accepted, refused {refused:?}, {} took more than one attempt",
        count(&pool, "select count(*) from jobs where attempts > 1").await
    );
    // Every process is still up, and the API answers as before.
    for w in &mut workers {
        assert!(w.child.try_wait().unwrap().is_none(), "a worker exited");
    }
    let health = client
        .get(format!("{}/readyz", api.base))
        .send()
        .await
        .unwrap();
    assert_eq!(health.status().as_u16(), 200);
    let after = submit(&client, &api.base, &simulation(1.0)).await;
    let run = follow_url(&client, &format!("{}/api/v1/runs/{after}", api.base)).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    pool.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_in_chunks_is_computed_by_two_worker_processes_as_in_one_piece() {
    if !crate::postgres::selected() {
        println!("skipped: needs QUARTERCAR_TEST_BACKEND=postgres");
        return;
    }
    let mut request = harmonic_request();
    request["duration_s"] = json!(2);
    request["sample_rate_hz"] = json!(1000);
    let body = json!({
        "base": request,
        "vary": {"k_s": {"from": 100, "to": 400, "steps": 100}, "c_s": [4, 8, 12, 16]},
        "store_traces": [0, 399],
    });
    // In one piece, by one process (the default work per chunk holds the whole sweep).
    let single = crate::helpers::spawn_app().await;
    let one = single.submit_and_follow("/api/v1/sweeps", &body).await;
    assert_eq!(one["status"], "succeeded", "{one}");

    // 20 points (of 2 001 samples) a chunk: 20 chunks for two worker processes.
    let database = crate::postgres::fresh_database().await;
    quartercar::store::Store::open(&database)
        .await
        .expect("migrate")
        .close()
        .await;
    let front = api_with(&database, &["--sweep-chunk-work", "40020"]);
    let _workers = [worker(&database), worker(&database)];
    let client = reqwest::Client::new();
    let r = client
        .post(format!("{}/api/v1/sweeps", front.base))
        .json(&body)
        .send()
        .await
        .expect("the API answers");
    assert_eq!(r.status().as_u16(), 202);
    let accepted: Value = r.json().await.expect("json");
    let link = format!(
        "{}{}",
        front.base,
        accepted["links"]["self"].as_str().expect("link")
    );
    let parts = follow_url(&client, &link).await;
    assert_eq!(parts["status"], "succeeded", "{parts}");
    for key in ["points", "vary", "columns", "factors", "table"] {
        assert_eq!(one["result"][key], parts["result"][key], "{key}");
    }
    let points = |r: &Value| -> Vec<Value> {
        r["result"]["traces"]
            .as_array()
            .expect("traces")
            .iter()
            .map(|t| t["point"].clone())
            .collect()
    };
    assert_eq!(points(&one), points(&parts));

    let pool = sqlx::PgPool::connect(&database).await.expect("db");
    assert_eq!(
        count(
            &pool,
            "select count(*) from jobs where chunk is not null and status = 'succeeded'"
        )
        .await,
        20
    );
    assert_eq!(
        count(
            &pool,
            "select count(distinct split_part(worker_id, '/', 1)) from jobs \
             where chunk is not null"
        )
        .await,
        2,
        "both worker processes took chunks"
    );
    pool.close().await;
}
