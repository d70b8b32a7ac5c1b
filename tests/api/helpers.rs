//! The test app of the server's black-box tests: the real application on 127.0.0.1:0 with
//! a fresh database per test (a SQLite file, or with `QUARTERCAR_TEST_BACKEND=postgres` a
//! PostgreSQL database of its own), requests and their answers, fixtures, synthetic tracks
//! and the assertions every module shares.

use quartercar::app::{App, ServeConfig};
use reqwest::multipart::{Form, Part};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use tempfile::TempDir;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
    /// The SQLite file, for the tests that work on the file itself (meaningless when
    /// `database` is a PostgreSQL URL).
    pub db_path: PathBuf,
    /// What the server was started with: the SQLite path or the PostgreSQL URL.
    pub database: String,
    shutdown: Option<oneshot::Sender<()>>,
    server: Option<JoinHandle<std::io::Result<()>>>,
    _dir: TempDir,
}

/// Starts the app on a free loopback port with a fresh database.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(|_| {}).await
}

/// Like [`spawn_app`], after `adjust` has changed the configuration.
/// The backend is SQLite, or PostgreSQL when `QUARTERCAR_TEST_BACKEND=postgres`.
pub async fn spawn_app_with(adjust: impl FnOnce(&mut ServeConfig)) -> TestApp {
    let dir = tempfile::tempdir().expect("temp dir");
    let db_path = dir.path().join("nested").join("quartercar.db");
    let database = if crate::postgres::selected() {
        crate::postgres::fresh_database().await
    } else {
        db_path.to_str().expect("utf-8").to_string()
    };
    start_app_at(dir, db_path, database, adjust).await
}

/// Like [`spawn_app_with`], always on a SQLite file (for tests of the file itself).
pub async fn spawn_sqlite_app_with(adjust: impl FnOnce(&mut ServeConfig)) -> TestApp {
    let dir = tempfile::tempdir().expect("temp dir");
    let db_path = dir.path().join("nested").join("quartercar.db");
    start_app_on(dir, db_path, adjust).await
}

/// Starts the app on a copy of the database the first release wrote
/// (`tests/fixtures/first_release.db`), which the migrations bring forward.
pub async fn spawn_app_on_first_release_db() -> TestApp {
    let dir = tempfile::tempdir().expect("temp dir");
    let db_path = dir.path().join("class.db");
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/first_release.db"
        ),
        &db_path,
    )
    .expect("copy the fixture");
    start_app_on(dir, db_path, |_| {}).await
}

/// Starts the app on the SQLite database at `db_path` (in `dir`, kept while the app lives).
pub async fn start_app_on(
    dir: TempDir,
    db_path: PathBuf,
    adjust: impl FnOnce(&mut ServeConfig),
) -> TestApp {
    let database = db_path.to_str().expect("utf-8").to_string();
    start_app_at(dir, db_path, database, adjust).await
}

/// Starts the app on `database` (a SQLite path or a PostgreSQL URL), any folder it needs
/// in `dir`.
pub async fn start_app_at_database(
    dir: TempDir,
    database: &str,
    adjust: impl FnOnce(&mut ServeConfig),
) -> TestApp {
    let db_path = if quartercar::store::is_postgres(database) {
        dir.path().join("unused.db")
    } else {
        PathBuf::from(database)
    };
    start_app_at(dir, db_path, database.to_string(), adjust).await
}

/// Starts the app on `database` (a SQLite path or a PostgreSQL URL).
async fn start_app_at(
    dir: TempDir,
    db_path: PathBuf,
    database: String,
    adjust: impl FnOnce(&mut ServeConfig),
) -> TestApp {
    let mut config = ServeConfig::for_database(&database);
    config.workers = 2;
    adjust(&mut config);
    let database = config.database.clone();
    let app = App::build(&config).await.expect("app starts");
    let base = format!("http://{}", app.addr);
    let (tx, rx) = oneshot::channel::<()>();
    let server = tokio::spawn(app.run(async {
        let _ = rx.await;
    }));
    TestApp {
        base,
        client: reqwest::Client::new(),
        db_path,
        database,
        shutdown: Some(tx),
        server: Some(server),
        _dir: dir,
    }
}

/// A status, the headers and the body: JSON when it parses (problem documents included),
/// otherwise the text as a JSON string.
pub struct Answer {
    pub status: u16,
    pub headers: reqwest::header::HeaderMap,
    pub body: Value,
}

async fn answer(response: reqwest::Response) -> Answer {
    let status = response.status().as_u16();
    let headers = response.headers().clone();
    let text = response.text().await.expect("a body");
    let body = serde_json::from_str(&text).unwrap_or(Value::String(text));
    Answer {
        status,
        headers,
        body,
    }
}

/// The status and the JSON body of an answer (`Null` when the body is not JSON).
pub async fn status_and_json(response: reqwest::Response) -> (u16, Value) {
    let status = response.status().as_u16();
    (status, response.json().await.unwrap_or(Value::Null))
}

impl TestApp {
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// The URL of `path` with `query` (which may be empty).
    fn url_with(&self, path: &str, query: &str) -> String {
        if query.is_empty() {
            self.url(path)
        } else {
            format!("{}?{query}", self.url(path))
        }
    }

    pub async fn get(&self, path: &str) -> reqwest::Response {
        self.client
            .get(self.url(path))
            .send()
            .await
            .expect("request")
    }

    pub async fn get_json(&self, path: &str) -> (u16, Value) {
        status_and_json(self.get(path).await).await
    }

    /// `GET path`, with the headers and the body as JSON (or as a string).
    pub async fn get_answer(&self, path: &str) -> Answer {
        answer(self.get(path).await).await
    }

    pub async fn get_bytes(&self, path: &str) -> (u16, reqwest::header::HeaderMap, Vec<u8>) {
        let response = self.get(path).await;
        let status = response.status().as_u16();
        let headers = response.headers().clone();
        (
            status,
            headers,
            response.bytes().await.expect("a body").to_vec(),
        )
    }

    pub async fn post_json(&self, path: &str, body: &Value) -> (u16, Value) {
        let r = self
            .client
            .post(self.url(path))
            .json(body)
            .send()
            .await
            .expect("request");
        status_and_json(r).await
    }

    /// `POST path` with `body` sent as `content_type`, whatever it holds.
    pub async fn post_body(
        &self,
        path: &str,
        content_type: &str,
        body: &[u8],
    ) -> reqwest::Response {
        self.client
            .post(self.url(path))
            .header("content-type", content_type)
            .body(body.to_vec())
            .send()
            .await
            .expect("request")
    }

    /// `POST path?query` with a raw body of `content_type`.
    pub async fn post_raw(
        &self,
        path: &str,
        query: &str,
        content_type: &str,
        bytes: &[u8],
    ) -> Answer {
        answer(
            self.client
                .post(self.url_with(path, query))
                .header("content-type", content_type)
                .body(bytes.to_vec())
                .send()
                .await
                .expect("the server answers"),
        )
        .await
    }

    /// `POST path?query` as multipart: part `file` named `filename`, then `fields`.
    pub async fn post_multipart(
        &self,
        path: &str,
        query: &str,
        filename: &str,
        bytes: &[u8],
        fields: &[(&str, &str)],
    ) -> Answer {
        let mut form = Form::new().part(
            "file",
            Part::bytes(bytes.to_vec())
                .file_name(filename.to_string())
                .mime_str("text/plain")
                .expect("a media type"),
        );
        for (name, value) in fields {
            form = form.text((*name).to_string(), (*value).to_string());
        }
        answer(
            self.client
                .post(self.url_with(path, query))
                .multipart(form)
                .send()
                .await
                .expect("the server answers"),
        )
        .await
    }

    pub async fn delete(&self, path: &str) -> (u16, Value) {
        let r = self
            .client
            .delete(self.url(path))
            .send()
            .await
            .expect("request");
        status_and_json(r).await
    }

    /// Follows the run, fit, sweep or job at `path` until its status is final (see
    /// [`follow_url`]).
    pub async fn follow(&self, path: &str) -> Value {
        follow_url(&self.client, &self.url(path)).await
    }

    /// Submits `body` to `path` without waiting, which is always answered 202, and follows
    /// the accepted resource (its `self` link) to its end: returns its final document.
    pub async fn submit_and_follow(&self, path: &str, body: &Value) -> Value {
        let (status, accepted) = self.post_json(path, body).await;
        assert_eq!(status, 202, "POST {path}: {accepted}");
        let link = accepted["links"]["self"]
            .as_str()
            .unwrap_or_else(|| panic!("POST {path}: no self link in {accepted}"));
        self.follow(link).await
    }

    /// Every stored run, through the API.
    pub async fn runs(&self) -> Vec<Value> {
        let a = self.get_answer("/api/v1/runs?limit=500").await;
        assert_eq!(a.status, 200, "{}", a.body);
        a.body["runs"].as_array().cloned().unwrap_or_default()
    }

    /// Number of jobs of every kind in the database.
    pub async fn job_count(&self) -> i64 {
        self.count("select count(*) from jobs").await
    }

    /// The number a `select count(*) …` of `sql` (no parameters) answers, read directly
    /// from the database on either backend.
    pub async fn count(&self, sql: &str) -> i64 {
        raw_rows::<(i64,)>(&self.database, sql).await[0].0
    }

    /// Uploads a Tracker table (mass A: `t`, `x`, `y`) of the sprung-mass track as an
    /// experiment, the way a student does, and returns the run id.
    pub async fn upload_track(&self, t: &[f64], z_s: &[f64]) -> String {
        let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
        for (t, z) in t.iter().zip(z_s) {
            text.push_str(&format!("{t:.3}\t0.1\t{z:.6}\n"));
        }
        let a = self
            .post_raw("/api/v1/experiments", "", "text/plain", text.as_bytes())
            .await;
        assert!(
            a.status == 201 || a.status == 200,
            "upload: {} {}",
            a.status,
            a.body
        );
        a.body["id"].as_str().expect("run id").to_string()
    }

    /// Stops the server and waits for it to finish draining. The returned folder holds the
    /// database until it is dropped.
    pub async fn stop(mut self) -> TempDir {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
        if let Some(server) = self.server.take() {
            server.await.expect("server task").expect("server ran");
        }
        self._dir
    }
}

/// How long a test follows a job before it gives up: far beyond what any job of the suite
/// needs, so a slow or busy machine makes a test slower, never red.
pub const PATIENCE: Duration = Duration::from_secs(600);

/// Time between two looks at something a test waits for.
pub const POLL_EVERY: Duration = Duration::from_millis(100);

/// Asks `probe` every [`POLL_EVERY`] until it gives a value, and returns that value.
/// Panics, naming `what` it waited for, once [`PATIENCE`] has passed without one.
pub async fn poll_until<T>(what: &str, mut probe: impl AsyncFnMut() -> Option<T>) -> T {
    let deadline = Instant::now() + PATIENCE;
    loop {
        if let Some(value) = probe().await {
            return value;
        }
        assert!(
            Instant::now() < deadline,
            "gave up waiting {PATIENCE:?} for {what}"
        );
        tokio::time::sleep(POLL_EVERY).await;
    }
}

/// Whether a run, fit, sweep or job document has a final status.
pub fn is_final(doc: &Value) -> bool {
    matches!(
        doc["status"].as_str(),
        Some("succeeded" | "failed" | "cancelled")
    )
}

/// Follows the run, fit, sweep or job at `url` until its status is final, and returns
/// its last document. Every look must be answered 200.
pub async fn follow_url(client: &reqwest::Client, url: &str) -> Value {
    poll_until(&format!("{url} to finish"), async || {
        let (status, doc) = status_and_json(client.get(url).send().await.expect("request")).await;
        assert_eq!(status, 200, "GET {url}: {doc}");
        is_final(&doc).then_some(doc)
    })
    .await
}

/// The rows `sql` (no parameters; an `update` has none) answers on `database`, a SQLite
/// path or PostgreSQL URL, read past the store.
pub async fn raw_rows<T>(database: &str, sql: &str) -> Vec<T>
where
    T: Send
        + Unpin
        + for<'r> sqlx::FromRow<'r, sqlx::postgres::PgRow>
        + for<'r> sqlx::FromRow<'r, sqlx::sqlite::SqliteRow>,
{
    if quartercar::store::is_postgres(database) {
        let pool = sqlx::PgPool::connect(database).await.expect("db");
        let rows = sqlx::query_as(sql).fetch_all(&pool).await.expect(sql);
        pool.close().await;
        rows
    } else {
        let options = quartercar::store::connect_options(database).expect("a SQLite path");
        let pool = sqlx::SqlitePool::connect_with(options).await.expect("db");
        let rows = sqlx::query_as(sql).fetch_all(&pool).await.expect(sql);
        pool.close().await;
        rows
    }
}

/// Bytes of a file in `tests/fixtures/tracker`.
pub fn fixture(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/tests/fixtures/tracker/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The paper's Table 1 bench.
pub fn table1() -> Value {
    json!({"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000})
}

/// A valid simulation request: the `linear_single_10k` benchmark case.
pub fn harmonic_request() -> Value {
    json!({
        "name": "harmonic 2.9 Hz",
        "params": table1(),
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": 10,
        "sample_rate_hz": 1000,
        "tags": {"group": "3"}
    })
}

/// Relative error.
pub fn rel(value: f64, truth: f64) -> f64 {
    (value / truth - 1.0).abs()
}

/// Asserts a problem document: status, media type, code, and pointer when given.
pub async fn assert_problem(response: reqwest::Response, status: u16, code: &str) -> Value {
    assert_eq!(response.status().as_u16(), status, "status");
    let media = response
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    assert_eq!(media, "application/problem+json");
    let body: Value = response.json().await.expect("problem body is JSON");
    assert_eq!(body["code"], code, "{body}");
    assert_eq!(body["status"], status);
    assert!(body["type"].as_str().unwrap().ends_with(code));
    assert!(!body["detail"].as_str().unwrap_or("").is_empty());
    body
}

/// Asserts a 422 problem document whose `pointer` (or one of its `errors`) is `pointer`.
pub fn assert_invalid(status: u16, body: &Value, pointer: &str) {
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["code"], "invalid_parameters", "{body}");
    let pointers: Vec<&str> = body["errors"]
        .as_array()
        .map(|e| e.iter().filter_map(|x| x["pointer"].as_str()).collect())
        .unwrap_or_default();
    assert!(
        body["pointer"] == pointer || pointers.contains(&pointer),
        "expected {pointer} in {body}"
    );
}

/// A release track of the Table 1 bench at 60 fps for 5 s: held at 0.42 m until 0.2 s,
/// released by the body 0.05 m above its 0.37 m rest height, with Gaussian noise of
/// `noise_m`.
pub fn release_track(f_c_s: f64, noise_m: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    use quartercar::model::engine;
    use quartercar::model::excitation::{Excitation, Lift, Release};
    use quartercar::model::params::Params;
    use quartercar::model::spec::SimSpec;
    use quartercar::model::terms::Terms;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};
    let rate = 960.0;
    let excitation = Excitation::Release(Release {
        from_height_m: None,
        rest_height_m: None,
        displacement_m: Some(0.05),
        lift: Lift::Body,
    });
    let initial = excitation.initial_state(&Params::TABLE1).unwrap();
    let spec = SimSpec {
        params: Params::TABLE1,
        excitation,
        initial,
        duration_s: 4.8,
        sample_rate_hz: rate,
        n_samples: 4609,
    };
    let terms = Terms {
        f_c_s,
        ..Terms::NONE
    };
    let run = engine::simulate(
        &spec,
        &terms,
        &quartercar::model::budget::Meter::unlimited(),
        &mut |_| std::ops::ControlFlow::Continue(()),
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let t: Vec<f64> = (0..=300).map(|k| f64::from(k) / 60.0).collect();
    let z = t
        .iter()
        .map(|t| {
            // 60 fps frames fall on every 16th sample of the 960 Hz run.
            let k = ((t - 0.2) * rate).round().max(0.0) as usize;
            let (a, b) = (uniform().max(1e-300), uniform());
            let noise = noise_m * (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos();
            0.37 + run.z_s[k.min(run.z_s.len() - 1)] + noise
        })
        .collect();
    (t, z)
}
