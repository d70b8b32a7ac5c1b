//! End-to-end throughput: 8 concurrent clients each `POST /api/v1/simulations?wait=10` of
//! the `linear_single_10k` case, then `GET .../samples?channels=t,z_s`, against the real
//! server on loopback with a fresh SQLite file, in personal mode and again in class mode
//! with each client a student sending a bearer token. Then a token check (parse, hash,
//! indexed lookup), the class summary of 30 teams × 20 uploaded runs over HTTP, uploads,
//! comparisons and the runs list. Run with `cargo bench --bench http`
//! (`cargo bench --bench http -- throughput` stops after the throughput rounds). Prints runs
//! per second (whole round trips) and times [s] as JSON.
//!
//! Runs per second depend on what else the machine is doing; `cpu_ms_per_run`, the
//! process's CPU time (user + system, server and clients together, from `/proc/self/stat`
//! on Linux) per run of the faster round, much less so: compare it across builds measured
//! on a busy machine.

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
    use quartercar::store::{JobId, NewJob, Owner, Store};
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
            .insert_simulation(
                &NewJob::new(&JobId::new(), &spec, usize::MAX, &Owner::NONE),
                &sim,
            )
            .await
            .expect("insert");
    }
    store.close().await;
    let mut config = ServeConfig::for_database(db);
    config.workers = 0;
    let served = serve(&config).await;
    let base = &served.base;
    let client = reqwest::Client::new();
    let first = median_get(&client, &format!("{base}/api/v1/runs?limit=50")).await;
    let filtered = median_get(
        &client,
        &format!("{base}/api/v1/runs?limit=50&tag=group:7&name=run%2099"),
    )
    .await;
    served.stop().await;
    first.max(filtered)
}

/// This process's CPU time so far (user + system) [s], where Linux tells it.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are the 12th and 13th.
    let mut fields = stat.get(stat.rfind(')')? + 2..)?.split(' ').skip(11);
    let ticks = |f: Option<&str>| f.and_then(|v| v.parse::<u64>().ok());
    let (user, system) = (ticks(fields.next())?, ticks(fields.next())?);
    // Clock ticks of 1/100 s, as on every Linux architecture this builds for.
    Some((user + system) as f64 / 100.0)
}

/// One throughput round: wall seconds and process CPU seconds.
#[derive(Clone, Copy)]
struct Round {
    seconds: f64,
    cpu_s: Option<f64>,
}

impl Round {
    const NONE: Self = Self {
        seconds: f64::INFINITY,
        cpu_s: None,
    };

    /// The faster of two rounds.
    fn best(self, other: Self) -> Self {
        if other.seconds < self.seconds {
            other
        } else {
            self
        }
    }

    fn cpu_ms_per_run(self, runs: usize) -> Option<f64> {
        self.cpu_s.map(|c| 1000.0 * c / runs as f64)
    }
}

/// `CLIENTS` concurrent clients each simulate and fetch `RUNS_PER_CLIENT` runs of
/// `linear_single_10k`; client `i` sends `auth[i % auth.len()]` as its `Authorization`
/// header (the first `CLIENTS` are used), or none when `auth` is empty (personal mode).
async fn simulate_and_fetch(client: &reqwest::Client, base: &str, auth: &[String]) -> Round {
    let request = json!({
        "name": "linear_single_10k",
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": 10, "sample_rate_hz": 1000
    });
    let start = Instant::now();
    let cpu_start = process_cpu_s();
    let tasks: Vec<_> = (0..CLIENTS)
        .map(|i| {
            let (client, base, request) = (client.clone(), base.to_string(), request.clone());
            let auth = (!auth.is_empty()).then(|| auth[i % auth.len()].clone());
            tokio::spawn(async move {
                let with_auth = |r: reqwest::RequestBuilder| match &auth {
                    Some(a) => r.header("authorization", a),
                    None => r,
                };
                for _ in 0..RUNS_PER_CLIENT {
                    let r = with_auth(client.post(format!("{base}/api/v1/simulations?wait=10")))
                        .json(&request)
                        .send()
                        .await
                        .expect("post");
                    assert_eq!(r.status().as_u16(), 201, "run not finished within wait");
                    let run: serde_json::Value = r.json().await.expect("run json");
                    let id = run["id"].as_str().expect("id");
                    let samples = with_auth(
                        client.get(format!("{base}/api/v1/runs/{id}/samples?channels=t,z_s")),
                    )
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
    Round {
        seconds: start.elapsed().as_secs_f64(),
        cpu_s: process_cpu_s()
            .zip(cpu_start)
            .map(|(end, start)| end - start),
    }
}

/// A server on a loopback port of its own, until [`Served::stop`].
struct Served {
    base: String,
    stop: tokio::sync::oneshot::Sender<()>,
    server: tokio::task::JoinHandle<std::io::Result<()>>,
}

async fn serve(config: &ServeConfig) -> Served {
    let app = App::build(config).await.expect("app starts");
    let base = format!("http://{}", app.addr);
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run(async {
        let _ = stopped.await;
    }));
    Served { base, stop, server }
}

impl Served {
    async fn stop(self) {
        let _ = self.stop.send(());
        let _ = self.server.await;
    }
}

async fn run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("bench.db");
    let personal = serve(&ServeConfig::for_database(db.to_str().expect("utf-8 path"))).await;
    let base = personal.base.clone();
    let client = reqwest::Client::new();
    // Personal mode and class mode (each client a student with a bearer token) in turn,
    // twice each: the best of each mode, so one noisy round does not decide the ratio.
    let class_dir = tempfile::tempdir().expect("temp dir");
    let class_db = class_dir.path().join("class.db");
    let class_db = class_db.to_str().expect("utf-8 path");
    let class = write_class(class_db, 30).await;
    let class_server = serve(&ServeConfig::for_database(class_db)).await;
    let class_base = class_server.base.clone();
    let (mut personal_round, mut bearer_round) = (Round::NONE, Round::NONE);
    for _ in 0..2 {
        personal_round = personal_round.best(simulate_and_fetch(&client, &base, &[]).await);
        bearer_round =
            bearer_round.best(simulate_and_fetch(&client, &class_base, &class.students).await);
    }
    class_server.stop().await;
    let runs = CLIENTS * RUNS_PER_CLIENT;
    let (seconds, bearer_seconds) = (personal_round.seconds, bearer_round.seconds);
    let throughput = json!([
        {"name": "http_simulate_and_fetch_10k", "clients": CLIENTS, "runs": runs,
         "seconds": seconds, "runs_per_s": runs as f64 / seconds,
         "cpu_ms_per_run": personal_round.cpu_ms_per_run(runs)},
        {"name": "http_simulate_and_fetch_10k_bearer", "clients": CLIENTS, "runs": runs,
         "seconds": bearer_seconds, "runs_per_s": runs as f64 / bearer_seconds,
         "cpu_ms_per_run": bearer_round.cpu_ms_per_run(runs),
         "time_vs_personal": bearer_seconds / seconds},
    ]);
    if std::env::args().skip(1).any(|a| a == "throughput") {
        println!("{}", json!({ "cases": throughput }));
        personal.stop().await;
        return;
    }
    let token_check = token_check(class_db, &class.students[0]).await;
    let summary = class_summary_30x20(&client).await;
    let upload = upload_200k(&client, &base).await;
    let compare = compare_100k(&client, &base).await;
    println!(
        "{}",
        json!({"cases": [
            throughput[0], throughput[1],
            {"name": "token_check_cached", "seconds": token_check.0},
            {"name": "token_check_database", "seconds": token_check.1},
            {"name": "http_class_summary_30x20", "runs": 600, "seconds": summary},
            {"name": "http_upload_200k_rows", "rows": 200_000, "seconds": upload},
            {"name": "http_compare_2x100k", "seconds": compare[0]},
            {"name": "http_compare_plot_svg_2x100k", "seconds": compare[1]},
            {"name": "http_compare_plot_png_2x100k", "seconds": compare[2]},
            {"name": "http_runs_list_of_10k", "seconds": list_10k().await}
        ]})
    );
    personal.stop().await;
}

/// A course of `students` teams with one student each, as bearer headers, and its
/// instructor's.
struct BenchClass {
    course: String,
    students: Vec<String>,
    instructor: String,
}

async fn bearer(
    store: &quartercar::store::Store,
    owner: quartercar::store::TokenOwner,
    course: &quartercar::store::CourseId,
) -> String {
    use quartercar::access::Scopes;
    use quartercar::auth::ApiToken;
    let token = ApiToken::generate();
    store
        .create_token(&quartercar::store::NewToken {
            name: "bench",
            lookup: token.lookup(),
            hash: &token.sha256_hex(),
            owner,
            course: Some(course),
            scopes: Scopes::ALL,
            expires_at: None,
            created_by: None,
        })
        .await
        .expect("token");
    format!("Bearer {}", token.expose_secret())
}

/// Writes a course with `teams` teams of one student and an instructor into `db`.
async fn write_class(db: &str, teams: usize) -> BenchClass {
    use quartercar::access::Role;
    use quartercar::store::{NewCourse, Store, TokenOwner};
    let store = Store::open(db).await.expect("store");
    let course = store
        .create_course(&NewCourse {
            code: "VD-101",
            title: "Vehicle dynamics",
            term: None,
            term_ends_at: None,
        })
        .await
        .expect("course");
    let mut students = Vec::new();
    for k in 0..teams {
        let team = store
            .create_team(&course.id, &format!("team {k:02}"))
            .await
            .expect("team");
        let person = store
            .create_person(&format!("student{k:02}"), "Student")
            .await
            .expect("person");
        store
            .enroll(&person.id, &course.id, Role::Student, Some(&team.id))
            .await
            .expect("enroll");
        students.push(bearer(&store, TokenOwner::Person(person.id), &course.id).await);
    }
    let instructor = store
        .create_person("instructor", "Instructor")
        .await
        .expect("instructor");
    store
        .enroll(&instructor.id, &course.id, Role::Instructor, None)
        .await
        .expect("enroll");
    let instructor = bearer(&store, TokenOwner::Person(instructor.id), &course.id).await;
    store.close().await;
    BenchClass {
        course: course.id.to_string(),
        students,
        instructor,
    }
}

/// Median times [s] of one token check (parse, SHA-256, lookup) over 2 000: against the
/// server's cache of recently verified tokens, and against the database (a token not
/// seen in the last 10 s).
async fn token_check(db: &str, header: &str) -> (f64, f64) {
    use quartercar::auth::ApiToken;
    use quartercar::service::token_cache::TokenCache;
    use quartercar::store::TokenCheck;
    let store = quartercar::store::Store::open(db).await.expect("store");
    let secret = header.trim_start_matches("Bearer ");
    let cache = TokenCache::default();
    let (mut cached, mut database) = (Vec::with_capacity(2000), Vec::with_capacity(2000));
    for _ in 0..2000 {
        let start = Instant::now();
        let parsed = ApiToken::parse(secret).expect("token");
        let check = store
            .authenticate_token(parsed.lookup(), &parsed.sha256_hex())
            .await
            .expect("lookup");
        database.push(start.elapsed().as_secs_f64());
        let TokenCheck::Valid(grant) = check else {
            panic!("the student's token is valid");
        };
        cache.insert(parsed.sha256_hex(), grant);
        let start = Instant::now();
        let parsed = ApiToken::parse(secret).expect("token");
        std::hint::black_box(cache.get(&parsed.sha256_hex()).expect("cached"));
        cached.push(start.elapsed().as_secs_f64());
    }
    store.close().await;
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(cached), median(database))
}

/// The class summary case on a course of its own: 30 teams × 20 uploads and nothing else.
async fn class_summary_30x20(client: &reqwest::Client) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("summary.db");
    let db = db.to_str().expect("utf-8 path");
    let class = write_class(db, 30).await;
    let served = serve(&ServeConfig::for_database(db)).await;
    let seconds = class_summary(client, &served.base, &class, 30, 20).await;
    served.stop().await;
    seconds
}

/// Median time [s] of `GET /courses/{id}/summary` as the instructor, once `teams` teams
/// (students of the class, in turn) have uploaded `runs` free-release tracks each.
async fn class_summary(
    client: &reqwest::Client,
    base: &str,
    class: &BenchClass,
    teams: usize,
    runs: usize,
) -> f64 {
    let (t, z) = quartercar::bench::release_track(0.0);
    let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(&z) {
        text.push_str(&format!("{t:.4}\t0.1\t{z:.6}\n"));
    }
    for team in 0..teams {
        let auth = &class.students[team];
        for k in 0..runs {
            let k_s = if k % 2 == 0 { 200 } else { 400 };
            let r = client
                .post(format!(
                    "{base}/api/v1/experiments?name=t{team}r{k}&test=free&m_s=1.6&m_u=0.6\
                     &k_s={k_s}&c_s=8&k_t=10000&tag=copy:{team}-{k}"
                ))
                .header("authorization", auth)
                .header("content-type", "text/plain")
                .body(format!("{text}\n{}", "\n".repeat(team * runs + k)))
                .send()
                .await
                .expect("upload");
            assert_eq!(
                r.status().as_u16(),
                201,
                "upload: {}",
                r.text().await.unwrap_or_default()
            );
        }
    }
    let url = format!("{base}/api/v1/courses/{}/summary", class.course);
    let mut times = Vec::new();
    for _ in 0..11 {
        let start = Instant::now();
        let r = client
            .get(&url)
            .header("authorization", &class.instructor)
            .send()
            .await
            .expect("summary");
        assert!(r.status().is_success(), "summary answered {}", r.status());
        let _ = r.bytes().await;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}
