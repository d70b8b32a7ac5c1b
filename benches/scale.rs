//! The shared database, end to end, with the real binary as child processes: runs per
//! second of 8 clients that each `POST /api/v1/simulations?wait=10` (10 s at 1 kHz) and
//! then `GET …/samples?channels=t,z_s`, on SQLite (one process, 2 workers), on PostgreSQL
//! (one process, 2 workers) and on PostgreSQL with two API processes (1 worker each);
//! then the claim latency, submit → running, of one idle worker process on PostgreSQL
//! woken by `NOTIFY` and by polling (`--no-listen`), and of an in-process worker on
//! SQLite: p50 and p99 over 200 jobs submitted one at a time, from the job rows' own
//! times (milliseconds).
//!
//! Needs a PostgreSQL server whose user may create databases:
//! `QUARTERCAR_BENCH_POSTGRES=postgres://user@host/postgres cargo bench --bench scale`.
//! Prints JSON.

use serde_json::{Value, json};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::Instant;

const CLIENTS: usize = 8;
const RUNS_PER_CLIENT: usize = 60;
const LATENCY_JOBS: usize = 200;

/// A child process, stopped when dropped.
struct Process(Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts `quartercar args…`; its first line of output.
fn start(args: &[&str]) -> (Process, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let mut line = String::new();
    let mut out = BufReader::new(child.stdout.take().expect("stdout"));
    out.read_line(&mut line).expect("a first line");
    // The rest of its output (its log) is read and dropped: a closed pipe would fail
    // the process's next write.
    std::thread::spawn(move || std::io::copy(&mut out, &mut std::io::sink()));
    (Process(child), line.trim().to_string())
}

/// `serve` on `database` with `workers` workers and `extra` flags; its base URL.
fn api(database: &str, workers: usize, extra: &[&str]) -> (Process, String) {
    let workers = workers.to_string();
    let mut args = vec![
        "serve",
        "--bind",
        "127.0.0.1:0",
        "--database",
        database,
        "--workers",
        &workers,
    ];
    args.extend_from_slice(extra);
    let (p, line) = start(&args);
    let base = line
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    (p, base)
}

/// A fresh database on the server `admin` names; its URL.
async fn fresh_postgres(admin: &str) -> String {
    let pool = sqlx::PgPool::connect(admin).await.expect("connect");
    let name = format!("qc_bench_{}", uuid::Uuid::new_v4().simple());
    sqlx::query(&format!("create database {name}"))
        .execute(&pool)
        .await
        .expect("create database");
    pool.close().await;
    let mut url = reqwest::Url::parse(admin).expect("a URL");
    url.set_path(&format!("/{name}"));
    // Migrated once, before several processes start on it.
    let url = url.to_string();
    quartercar::store::Store::open(&url)
        .await
        .expect("migrate")
        .close()
        .await;
    url
}

/// Runs per second of `CLIENTS` clients spread over `bases`, each simulating and
/// fetching `RUNS_PER_CLIENT` runs.
async fn throughput(bases: &[String]) -> f64 {
    let request = json!({
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": 10, "sample_rate_hz": 1000
    });
    let client = reqwest::Client::new();
    let start = Instant::now();
    let mut tasks = Vec::new();
    for c in 0..CLIENTS {
        let (client, request) = (client.clone(), request.clone());
        let base = bases[c % bases.len()].clone();
        tasks.push(tokio::spawn(async move {
            for _ in 0..RUNS_PER_CLIENT {
                let r = client
                    .post(format!("{base}/api/v1/simulations?wait=10"))
                    .json(&request)
                    .send()
                    .await
                    .expect("post");
                assert_eq!(r.status().as_u16(), 201, "the run finished in time");
                let run: Value = r.json().await.expect("run");
                let samples = client
                    .get(format!(
                        "{base}{}?channels=t,z_s",
                        run["links"]["samples"].as_str().unwrap()
                    ))
                    .send()
                    .await
                    .expect("samples");
                assert!(samples.status().is_success());
                let _ = samples.bytes().await;
            }
        }));
    }
    for t in tasks {
        t.await.expect("client");
    }
    (CLIENTS * RUNS_PER_CLIENT) as f64 / start.elapsed().as_secs_f64()
}

/// Submit → running [ms] of `LATENCY_JOBS` jobs submitted one at a time to `base`, each
/// waited for before the next, read from the rows of `database`: `[p50, p99]`.
async fn claim_latency(base: &str, database: &str) -> [f64; 2] {
    let client = reqwest::Client::new();
    let request = json!({
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "none"}, "initial": {"z_s": 0.01},
        "duration_s": 0.1, "sample_rate_hz": 100
    });
    for _ in 0..LATENCY_JOBS {
        let r = client
            .post(format!("{base}/api/v1/simulations?wait=10"))
            .json(&request)
            .send()
            .await
            .expect("post");
        assert_eq!(r.status().as_u16(), 201);
    }
    let times: Vec<(String, String)> = if database.starts_with("postgres") {
        let pool = sqlx::PgPool::connect(database).await.expect("db");
        let rows = sqlx::query_as("select created_at, started_at from jobs")
            .fetch_all(&pool)
            .await
            .expect("jobs");
        pool.close().await;
        rows
    } else {
        let options = quartercar::store::connect_options(database).expect("path");
        let pool = sqlx::SqlitePool::connect_with(options).await.expect("db");
        let rows = sqlx::query_as("select created_at, started_at from jobs")
            .fetch_all(&pool)
            .await
            .expect("jobs");
        pool.close().await;
        rows
    };
    let mut latency: Vec<f64> = times
        .iter()
        .map(|(created, started)| clock_ms(started) - clock_ms(created))
        .collect();
    latency.sort_by(f64::total_cmp);
    let at = |q: f64| latency[((latency.len() - 1) as f64 * q).round() as usize];
    [at(0.5), at(0.99)]
}

/// Milliseconds since midnight of a stored time (`2026-12-17T19:42:00.451Z`): the jobs
/// of one measurement run within minutes, never across midnight in practice.
fn clock_ms(t: &str) -> f64 {
    let clock = &t[11..23];
    let h: f64 = clock[0..2].parse().expect("hours");
    let m: f64 = clock[3..5].parse().expect("minutes");
    let s: f64 = clock[6..12].parse().expect("seconds");
    ((h * 60.0 + m) * 60.0 + s) * 1000.0
}

async fn run(admin: &str) -> Value {
    let dir = tempfile::tempdir().expect("temp dir");
    let sqlite = dir.path().join("bench.db").display().to_string();

    let (p, base) = api(&sqlite, 2, &[]);
    let sqlite_rps = throughput(&[base]).await;
    drop(p);
    let pg = fresh_postgres(admin).await;
    let (p, base) = api(&pg, 2, &[]);
    let pg_rps = throughput(&[base]).await;
    drop(p);
    let pg = fresh_postgres(admin).await;
    let (p1, b1) = api(&pg, 1, &[]);
    let (p2, b2) = api(&pg, 1, &[]);
    let pg_two_rps = throughput(&[b1, b2]).await;
    drop((p1, p2));

    let latency_sqlite = {
        let db = dir.path().join("latency.db").display().to_string();
        let (_p, base) = api(&db, 1, &[]);
        claim_latency(&base, &db).await
    };
    let mut latency_pg = Vec::new();
    for listen in [true, false] {
        let pg = fresh_postgres(admin).await;
        let flags: &[&str] = if listen { &[] } else { &["--no-listen"] };
        let (_api, base) = api(&pg, 0, flags);
        let mut args = vec!["worker", "--concurrency", "1", "--database", &pg];
        args.extend_from_slice(flags);
        let (_worker, line) = start(&args);
        assert!(line.starts_with("working with"), "{line}");
        latency_pg.push(claim_latency(&base, &pg).await);
    }
    json!({
        "runs_per_s": {
            "sqlite_one_process": sqlite_rps,
            "postgres_one_process": pg_rps,
            "postgres_two_api_processes": pg_two_rps,
        },
        "claim_latency_ms_p50_p99": {
            "sqlite_in_process": latency_sqlite,
            "postgres_worker_process_notify": latency_pg[0],
            "postgres_worker_process_polling": latency_pg[1],
        },
        "clients": CLIENTS,
        "runs_per_client": RUNS_PER_CLIENT,
        "latency_jobs": LATENCY_JOBS,
    })
}

fn main() {
    let Ok(admin) = std::env::var("QUARTERCAR_BENCH_POSTGRES") else {
        eprintln!("scale: set QUARTERCAR_BENCH_POSTGRES to a PostgreSQL URL (see the docs)");
        std::process::exit(2);
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .expect("runtime");
    let report = runtime.block_on(run(&admin));
    println!("{}", serde_json::to_string_pretty(&report).expect("json"));
}
