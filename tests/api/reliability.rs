//! Mixed load on the real server (127.0.0.1:0, two workers, a SQLite file or with
//! `QUARTERCAR_TEST_BACKEND=postgres` a PostgreSQL database): 16 clients,
//! a fixed number of operations each (so the verdict never depends on the machine's
//! speed), over simulations (waited for and not), uploads of the Tracker sample, samples
//! (JSON, CSV, time windows, decimated), comparisons, plots (SVG, PNG), the lists and the
//! pages. No answer may be a 5xx; every acknowledged write (201 or 202 with an id) is
//! there afterwards and complete (each run's channels hold `n_samples` values, each
//! upload's original matches the bytes sent by SHA-256, each job succeeded), and nothing
//! is stored in part (no channel of another length than its run, no job without its end,
//! and on SQLite its integrity and foreign-key checks). The counts of operations and answers
//! are printed for the record.

use crate::helpers::{TestApp, fixture, is_final, spawn_app, table1};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// Clients at once, and operations each makes.
const CLIENTS: usize = 16;
const OPS_PER_CLIENT: usize = 60;

/// The Tracker export every upload sends.
const SAMPLE: &str = "sample_tracker_tab.txt";

/// What the operations share: the server's address, a client, the runs made before the
/// load (so reads have targets from the start), and the sample's bytes.
struct Shared {
    base: String,
    client: reqwest::Client,
    simulations: [String; 2],
    upload: String,
    sample: Vec<u8>,
}

/// A write the server acknowledged: its run id and what the run must hold.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
enum Acked {
    /// A simulation of this many samples.
    Simulation(String, u64),
    /// An upload of the sample.
    Upload(String),
}

/// What one client saw: (operation, status) of every answer, and its acknowledged writes.
#[derive(Default)]
struct Seen {
    answers: Vec<(&'static str, u16)>,
    acked: Vec<Acked>,
    /// The job links of its acknowledged simulations.
    jobs: Vec<String>,
    /// The 5xx answers in full, for the failure message.
    faults: Vec<String>,
}

/// A simulation request of `seconds` at 200 Hz (`seconds × 200 + 1` samples), tagged by
/// its client.
fn simulation(client: usize, seconds: u64) -> Value {
    json!({
        "name": format!("load {client}"),
        "params": table1(),
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": seconds,
        "sample_rate_hz": 200,
        "tags": {"load": client.to_string()}
    })
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

impl Shared {
    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// Sends `request`, notes its answer as `what`, and returns its status and body.
    async fn send(
        &self,
        seen: &mut Seen,
        what: &'static str,
        request: reqwest::RequestBuilder,
    ) -> (u16, Vec<u8>) {
        let response = request.send().await.expect("the server answers");
        let status = response.status().as_u16();
        let body = response.bytes().await.expect("a whole body").to_vec();
        seen.answers.push((what, status));
        if status >= 500 {
            seen.faults.push(format!(
                "{what}: {status} {}",
                String::from_utf8_lossy(&body[..body.len().min(300)])
            ));
        }
        (status, body)
    }

    async fn get(&self, seen: &mut Seen, what: &'static str, path: &str) -> (u16, Vec<u8>) {
        self.send(seen, what, self.client.get(self.url(path))).await
    }

    /// Operation `k` of client `c`: every kind in turn, each client starting elsewhere
    /// in the cycle. `mine` holds the runs this client made so far.
    async fn operate(&self, c: usize, k: usize, mine: &mut Vec<String>, seen: &mut Seen) {
        let [a, b] = &self.simulations;
        // The newest run of this client, or a seeded one before it made any.
        let own = mine.last().unwrap_or(a).clone();
        match (c + k) % 14 {
            0 | 1 => {
                let seconds = 1 + (c + k) as u64 % 4;
                let waited = k.is_multiple_of(2);
                let path = if waited {
                    "/api/v1/simulations?wait=20"
                } else {
                    "/api/v1/simulations"
                };
                let what = if waited { "simulate?wait" } else { "simulate" };
                let request = self
                    .client
                    .post(self.url(path))
                    .json(&simulation(c, seconds));
                let (status, body) = self.send(seen, what, request).await;
                if status == 201 || status == 202 {
                    let run: Value = serde_json::from_slice(&body).expect("a run");
                    let id = run["id"].as_str().expect("an acknowledged run has an id");
                    seen.acked
                        .push(Acked::Simulation(id.to_string(), seconds * 200 + 1));
                    mine.push(id.to_string());
                    let job = run["links"]["job"].as_str();
                    seen.jobs
                        .push(job.expect("a simulation links its job").to_string());
                }
            }
            2 => {
                let copy = k.is_multiple_of(3);
                let path = if copy {
                    "/api/v1/experiments?copy=true"
                } else {
                    "/api/v1/experiments"
                };
                let request = self
                    .client
                    .post(self.url(path))
                    .header("content-type", "text/plain")
                    .body(self.sample.clone());
                let (status, body) = self.send(seen, "upload", request).await;
                if status == 201 || status == 200 {
                    let run: Value = serde_json::from_slice(&body).expect("a run");
                    let id = run["id"].as_str().expect("an upload has an id");
                    seen.acked.push(Acked::Upload(id.to_string()));
                    mine.push(id.to_string());
                }
            }
            3 => {
                let path = format!("/api/v1/runs/{own}/samples");
                self.get(seen, "samples json", &path).await;
            }
            4 => {
                let path = format!("/api/v1/runs/{a}/samples?format=csv&decimal=comma");
                self.get(seen, "samples csv", &path).await;
            }
            5 => {
                let path = format!("/api/v1/runs/{b}/samples?t_from=0.5&t_to=1.5&max_points=50");
                self.get(seen, "samples window", &path).await;
            }
            6 => {
                let path = format!("/api/v1/compare?runs={a},{own}&channel=z_s&points=200");
                self.get(seen, "compare", &path).await;
            }
            7 => {
                let path = format!(
                    "/api/v1/compare?runs={},{a}&reference={}",
                    self.upload, self.upload
                );
                self.get(seen, "compare", &path).await;
            }
            8 => {
                let path = format!("/api/v1/runs/{own}/plot.svg");
                self.get(seen, "plot svg", &path).await;
            }
            9 => {
                let path = format!("/api/v1/compare/plot.png?runs={a},{b}&width=400&height=300");
                self.get(seen, "plot png", &path).await;
            }
            10 => {
                let path = format!("/api/v1/runs?limit=50&tag=load:{c}");
                self.get(seen, "list runs", &path).await;
            }
            11 => {
                self.get(seen, "list fits", "/api/v1/fits?limit=20").await;
                self.get(seen, "list sweeps", "/api/v1/sweeps?limit=20")
                    .await;
            }
            12 => {
                self.get(seen, "run", &format!("/api/v1/runs/{own}")).await;
                if let Some(job) = seen.jobs.last().cloned() {
                    self.get(seen, "job", &job).await;
                }
            }
            _ => {
                let page = ["/", "/run", "/compare", "/simulate", "/upload"][k % 5];
                self.get(seen, "page", page).await;
            }
        }
    }
}

/// A finished simulation waited for; its id.
async fn seeded_simulation(app: &TestApp) -> String {
    let (status, run) = app
        .post_json("/api/v1/simulations?wait=60", &simulation(99, 2))
        .await;
    assert_eq!(status, 201, "{run}");
    run["id"].as_str().expect("id").to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn mixed_load_answers_no_5xx_and_keeps_every_acknowledged_write_whole() {
    let app = spawn_app().await;
    let sample = fixture(SAMPLE);
    let upload = {
        let a = app
            .post_raw("/api/v1/experiments", "", "text/plain", &sample)
            .await;
        assert_eq!(a.status, 201, "{}", a.body);
        a.body["id"].as_str().expect("id").to_string()
    };
    let simulations = [seeded_simulation(&app).await, seeded_simulation(&app).await];
    let shared = Arc::new(Shared {
        base: app.base.clone(),
        client: reqwest::Client::new(),
        simulations: simulations.clone(),
        upload: upload.clone(),
        sample: sample.clone(),
    });
    let started = std::time::Instant::now();
    let mut clients = tokio::task::JoinSet::new();
    for c in 0..CLIENTS {
        let shared = shared.clone();
        clients.spawn(async move {
            let (mut seen, mut mine) = (Seen::default(), Vec::new());
            for k in 0..OPS_PER_CLIENT {
                shared.operate(c, k, &mut mine, &mut seen).await;
            }
            seen
        });
    }
    let mut by_status: BTreeMap<(&str, u16), usize> = BTreeMap::new();
    let (mut acked, mut faults) = (Vec::new(), Vec::new());
    while let Some(joined) = clients.join_next().await {
        let seen = joined.expect("a client task");
        for answer in seen.answers {
            *by_status.entry(answer).or_default() += 1;
        }
        acked.extend(seen.acked);
        faults.extend(seen.faults);
    }
    let took = started.elapsed();
    let ops: usize = by_status.values().sum();
    eprintln!("mixed load: {CLIENTS} clients, {ops} requests in {took:.1?}");
    for ((what, status), n) in &by_status {
        eprintln!("  {what:<16} {status}  {n}");
    }
    assert!(faults.is_empty(), "5xx answers:\n{}", faults.join("\n"));
    let unexpected: Vec<_> = by_status
        .keys()
        .filter(|(what, status)| !expected(what, *status))
        .collect();
    assert!(unexpected.is_empty(), "unexpected answers: {unexpected:?}");

    // Every acknowledged write is there and whole.
    acked.sort();
    acked.dedup();
    let mut ids: BTreeSet<String> = BTreeSet::from([upload.clone()]);
    ids.extend(simulations.iter().cloned());
    let digest = hex(&Sha256::digest(&sample));
    for write in &acked {
        match write {
            Acked::Simulation(id, n) => {
                let run = app.follow(&format!("/api/v1/runs/{id}")).await;
                assert_eq!(run["status"], "succeeded", "{run}");
                assert_eq!(run["n_samples"], *n, "{run}");
                let (status, samples) = app
                    .get_json(&format!(
                        "/api/v1/runs/{id}/samples?channels=t,z_r,z_u,v_u,z_s,v_s"
                    ))
                    .await;
                assert_eq!(status, 200, "{samples}");
                for channel in ["t", "z_r", "z_u", "v_u", "z_s", "v_s"] {
                    let values = samples[channel].as_array().map_or(0, Vec::len);
                    assert_eq!(values as u64, *n, "run {id}: {channel}");
                }
                ids.insert(id.clone());
            }
            Acked::Upload(id) => {
                let (status, run) = app.get_json(&format!("/api/v1/runs/{id}")).await;
                assert_eq!(status, 200, "{run}");
                assert_eq!(run["experiment"]["original"]["sha256"], digest.as_str());
                let (status, _, original) =
                    app.get_bytes(&format!("/api/v1/runs/{id}/original")).await;
                assert_eq!(status, 200);
                assert_eq!(hex(&Sha256::digest(&original)), digest, "upload {id}");
                ids.insert(id.clone());
            }
        }
    }
    let stored = all_run_ids(&app).await;
    assert_eq!(
        stored, ids,
        "the stored runs are exactly the acknowledged ones"
    );
    let simulated = acked
        .iter()
        .filter(|w| matches!(w, Acked::Simulation(..)))
        .count();
    eprintln!(
        "  acknowledged: {simulated} simulations, {} uploads ({} runs stored)",
        acked.len() - simulated,
        stored.len()
    );
    assert!(simulated >= CLIENTS, "the load made few simulations");

    // Nothing in part: every job ended, every channel as long as its run.
    for (what, sql) in [
        (
            "jobs not succeeded",
            "select count(*) from jobs where status <> 'succeeded'",
        ),
        (
            "runs not succeeded",
            "select count(*) from runs where status <> 'succeeded'",
        ),
        (
            "channels of another length than their run",
            "select count(*) from run_channels c join runs r on r.seq = c.run_seq \
             where length(c.data) <> 8 * r.n_samples",
        ),
        (
            "simulations without their four channels",
            "select count(*) from runs r where r.kind = 'simulation' and \
             (select count(*) from run_channels c where c.run_seq = r.seq) <> 4",
        ),
        (
            "experiments without their original",
            "select count(*) from runs r where r.kind = 'experiment' and \
             not exists (select 1 from experiments e where e.run_seq = r.seq)",
        ),
    ] {
        assert_eq!(app.count(sql).await, 0, "{what}");
    }
    let simulations_stored = app
        .count("select count(*) from runs where kind = 'simulation'")
        .await;
    assert_eq!(app.job_count().await, simulations_stored, "one job a run");
    if crate::postgres::selected() {
        // Its references are foreign keys PostgreSQL enforces on every write.
        app.stop().await;
        return;
    }
    let db = app.db_path.clone();
    let _dir = app.stop().await;
    let problems = quartercar::store::check(db.to_str().expect("utf-8"))
        .await
        .expect("the file is readable");
    assert!(problems.is_empty(), "{problems:?}");
}

/// The answers the load may get: success, and the few refusals a race explains (a run
/// not finished yet has no samples, plot or comparison: 409).
fn expected(what: &str, status: u16) -> bool {
    match what {
        "simulate" | "simulate?wait" => matches!(status, 201 | 202),
        "upload" => matches!(status, 200 | 201),
        "samples json" | "compare" | "plot svg" => matches!(status, 200 | 409),
        _ => status == 200,
    }
}

/// The ids of every stored run, page by page.
async fn all_run_ids(app: &TestApp) -> BTreeSet<String> {
    let mut ids = BTreeSet::new();
    let mut path = "/api/v1/runs?limit=500".to_string();
    loop {
        let (status, page) = app.get_json(&path).await;
        assert_eq!(status, 200, "{page}");
        for run in page["runs"].as_array().expect("runs") {
            assert!(is_final(run), "{run}");
            ids.insert(run["id"].as_str().expect("id").to_string());
        }
        match page["next_cursor"].as_str() {
            Some(cursor) => path = format!("/api/v1/runs?limit=500&cursor={cursor}"),
            None => return ids,
        }
    }
}
