//! Starting the real application for a test, and small request helpers.

use quartercar::app::{App, ServeConfig};
use serde_json::{Value, json};
use std::path::PathBuf;
use tempfile::TempDir;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
    pub db_path: PathBuf,
    shutdown: Option<oneshot::Sender<()>>,
    server: Option<JoinHandle<std::io::Result<()>>>,
    _dir: TempDir,
}

/// Starts the app on a free loopback port with a fresh database.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(|_| {}).await
}

/// Like [`spawn_app`], after `adjust` has changed the configuration.
pub async fn spawn_app_with(adjust: impl FnOnce(&mut ServeConfig)) -> TestApp {
    let dir = tempfile::tempdir().expect("temp dir");
    let db_path = dir.path().join("nested").join("quartercar.db");
    let mut config = ServeConfig::for_database(db_path.to_str().unwrap());
    config.workers = 2;
    adjust(&mut config);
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
        shutdown: Some(tx),
        server: Some(server),
        _dir: dir,
    }
}

impl TestApp {
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn get(&self, path: &str) -> reqwest::Response {
        self.client
            .get(self.url(path))
            .send()
            .await
            .expect("request")
    }

    pub async fn get_json(&self, path: &str) -> (u16, Value) {
        let r = self.get(path).await;
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    pub async fn post_json(&self, path: &str, body: &Value) -> (u16, Value) {
        let r = self
            .client
            .post(self.url(path))
            .json(body)
            .send()
            .await
            .expect("request");
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    pub async fn delete(&self, path: &str) -> (u16, Value) {
        let r = self
            .client
            .delete(self.url(path))
            .send()
            .await
            .expect("request");
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    /// Polls a run until it reaches a final status.
    pub async fn wait_run(&self, id: &str) -> Value {
        for _ in 0..400 {
            let (_, run) = self.get_json(&format!("/api/v1/runs/{id}")).await;
            if matches!(
                run["status"].as_str(),
                Some("succeeded" | "failed" | "cancelled")
            ) {
                return run;
            }
            tokio::time::sleep(std::time::Duration::from_millis(25)).await;
        }
        panic!("run {id} did not finish");
    }

    /// Number of stored runs, through the API.
    pub async fn run_count(&self) -> usize {
        let (_, page) = self.get_json("/api/v1/runs?limit=500").await;
        page["runs"].as_array().map_or(0, Vec::len)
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
