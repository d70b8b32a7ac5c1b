//! A full disk is named as such: SQLite's SQLITE_FULL (here from a real database at its
//! page limit, `max_page_count`) is `StoreError::Full`, answered 507 `storage_full` with
//! `Retry-After`, never a 500 or a 404, in the language the client asks for; on a full
//! tmpfs (where the test may mount one) `/healthz` degrades and `/readyz` fails too.

use axum::response::IntoResponse;
use quartercar::api::error::ApiError;
use quartercar::store::StoreError;
use sqlx::Connection;

#[tokio::test]
async fn a_write_past_the_database_page_limit_is_storage_full_answered_507() {
    let dir = tempfile::tempdir().unwrap();
    let url = format!("sqlite://{}?mode=rwc", dir.path().join("full.db").display());
    let mut db = sqlx::SqliteConnection::connect(&url).await.unwrap();
    sqlx::query("create table t (b blob)")
        .execute(&mut db)
        .await
        .unwrap();
    let pages: i64 = sqlx::query_scalar("pragma page_count")
        .fetch_one(&mut db)
        .await
        .unwrap();
    sqlx::query(&format!("pragma max_page_count = {}", pages + 4))
        .execute(&mut db)
        .await
        .unwrap();
    let mut failure = None;
    for _ in 0..100 {
        if let Err(e) = sqlx::query("insert into t values (zeroblob(4096))")
            .execute(&mut db)
            .await
        {
            failure = Some(e);
            break;
        }
    }
    let failure = failure.expect("the page limit stops the inserts");
    let error = StoreError::from(failure);
    assert!(matches!(error, StoreError::Full), "{error:?}");
    let answer = ApiError::from(error).into_response();
    assert_eq!(answer.status().as_u16(), 507);
    assert_eq!(answer.headers()["retry-after"], "60");
    let body = axum::body::to_bytes(answer.into_body(), usize::MAX)
        .await
        .unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(doc["code"], "storage_full", "{doc}");
    // What was refused is not there; what was committed before is intact.
    let rows: i64 = sqlx::query_scalar("select count(*) from t")
        .fetch_one(&mut db)
        .await
        .unwrap();
    assert!(rows >= 1);
    let check: String = sqlx::query_scalar("pragma integrity_check")
        .fetch_one(&mut db)
        .await
        .unwrap();
    assert_eq!(check, "ok");
}

/// Unmounts the test's tmpfs however the test ends.
struct Mounted(std::path::PathBuf);

impl Drop for Mounted {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

/// Mounts a tmpfs of `size` (e.g. `4m`) at `at`; `None` where mounting is not allowed.
fn tmpfs(at: &std::path::Path, size: &str) -> Option<Mounted> {
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
        .arg(at)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    mounted.then(|| Mounted(at.to_path_buf()))
}

/// The real binary on a database in a tmpfs of 3 MiB. Fields drop in order: the server
/// is killed, then the tmpfs unmounted, then the folder removed.
struct SmallDisk {
    server: crate::binary::Server,
    client: reqwest::Client,
    _mounted: Mounted,
    disk: std::path::PathBuf,
    _dir: tempfile::TempDir,
}

impl SmallDisk {
    /// Starts the binary with `workers` on a small disk; `None`, saying that `test` is
    /// skipped, where this machine does not let the test mount a tmpfs (it needs root).
    fn start(test: &str, workers: usize) -> Option<Self> {
        Self::start_with(test, workers, &[])
    }

    /// [`Self::start`] with more flags for the server.
    fn start_with(test: &str, workers: usize, args: &[&str]) -> Option<Self> {
        let dir = tempfile::tempdir().unwrap();
        let disk = dir.path().join("disk");
        std::fs::create_dir(&disk).unwrap();
        let Some(mounted) = tmpfs(&disk, "3m") else {
            eprintln!("SKIPPED {test}: this machine does not let the test mount a tmpfs");
            return None;
        };
        Some(Self {
            server: crate::binary::start_with(&disk.join("full.db"), workers, args),
            client: reqwest::Client::new(),
            _mounted: mounted,
            disk,
            _dir: dir,
        })
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.server.base)
    }

    /// `POST path` with the JSON `body`: the status and the JSON answer.
    async fn post(&self, path: &str, body: &serde_json::Value) -> (u16, serde_json::Value) {
        let r = self.client.post(self.url(path)).json(body).send().await;
        crate::helpers::status_and_json(r.unwrap()).await
    }

    /// The document of the job at `link`.
    async fn job(&self, link: &str) -> serde_json::Value {
        let r = self.client.get(self.url(link)).send().await.unwrap();
        assert_eq!(r.status().as_u16(), 200);
        r.json().await.unwrap()
    }

    /// Queues runs with 19 kB of notes until one is refused as `507`: the disk is full.
    async fn fill(&self) {
        let (refused, _) = self.queue_until_refused(None).await;
        let status = refused.status().as_u16();
        let body = refused.text().await.unwrap();
        assert_eq!(status, 507, "{body}");
    }

    /// Queues runs with 19 kB of notes (asking for answers in `language`, when given)
    /// until one is answered other than `202`: that answer, and how many were queued.
    async fn queue_until_refused(&self, language: Option<&str>) -> (reqwest::Response, usize) {
        let mut filler = crate::helpers::harmonic_request();
        filler["notes"] = serde_json::json!("n".repeat(19_000));
        let mut queued = 0;
        loop {
            let mut post = self.client.post(self.url("/api/v1/simulations"));
            if let Some(language) = language {
                post = post.header("accept-language", language);
            }
            let r = post.json(&filler).send().await.unwrap();
            if r.status().as_u16() != 202 {
                return (r, queued);
            }
            queued += 1;
            assert!(queued < 1_000, "3 MB took 1 000 runs of 19 kB notes");
        }
    }

    /// Space returns: the tmpfs grows to `size`.
    fn grow(&self, size: &str) {
        let grown = std::process::Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.disk)
            .status()
            .unwrap();
        assert!(grown.success());
    }

    /// Kills the server and opens its database file.
    async fn killed_and_opened(&mut self) -> sqlx::SqliteConnection {
        self.server.child.kill().unwrap();
        self.server.child.wait().unwrap();
        let url = format!("sqlite://{}", self.disk.join("full.db").display());
        sqlx::SqliteConnection::connect(&url).await.unwrap()
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn on_a_full_disk_writes_answer_507_health_degrades_and_all_recovers_with_space() {
    // Where it is skipped, the page-limit test above covers the error mapping.
    let Some(mut small) = SmallDisk::start("on_a_full_disk_…", 0) else {
        return;
    };
    let client = small.client.clone();
    let url = |path: &str| small.url(path);
    let (refused, mut accepted) = small.queue_until_refused(None).await;
    let status = refused.status().as_u16();
    let retry_after = refused.headers().get("retry-after").cloned();
    let problem: serde_json::Value = refused.json().await.unwrap();
    assert_eq!(
        (status, problem["code"].as_str()),
        (507, Some("storage_full")),
        "after {accepted} runs: {problem}"
    );
    assert_eq!(retry_after.unwrap(), "60");
    assert!(accepted > 10, "only {accepted} runs before the disk filled");
    let health: serde_json::Value = client
        .get(url("/healthz"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(
        (health["status"].as_str(), health["storage"].as_str()),
        (Some("degraded"), Some("full")),
        "{health}"
    );
    let ready = client.get(url("/readyz")).send().await.unwrap();
    assert_eq!(ready.status().as_u16(), 503);
    // Both refusals in Portuguese to a client that asks for it. The write is a second
    // one refused: it must not leave the writer inside a transaction that later writes
    // would be acknowledged in and never committed (the write after recovery below).
    // SQLite reuses the room of its write-ahead log once the background checkpoint has
    // folded it into the file, so a write may still be taken here: it is then stored
    // like any other acknowledged one, and the next is sent until one is refused.
    let (refused_pt, taken) = small.queue_until_refused(Some("pt-BR")).await;
    accepted += taken;
    let ready_pt = client
        .get(url("/readyz"))
        .header("accept-language", "pt-BR,pt;q=0.9")
        .send()
        .await
        .unwrap();
    for (answer, status, detail) in [
        (
            refused_pt,
            507,
            "o disco do servidor está cheio: nada foi gravado; tente de novo quando houver \
             espaço livre",
        ),
        (
            ready_pt,
            503,
            "o disco do servidor está cheio: as gravações são recusadas até que haja espaço \
             livre",
        ),
    ] {
        assert_eq!(answer.status().as_u16(), status);
        assert_eq!(answer.headers()["content-language"], "pt-BR");
        assert_eq!(answer.headers()["retry-after"], "60");
        let problem: serde_json::Value = answer.json().await.unwrap();
        assert_eq!(problem["code"], "storage_full", "{problem}");
        assert_eq!(problem["detail"], detail, "{problem}");
    }
    // Every run acknowledged is stored, the refused one is not.
    let list: serde_json::Value = client
        .get(url("/api/v1/runs?limit=500"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(list["runs"].as_array().unwrap().len(), accepted);
    // Space returns: the server finds out by itself, without a write (a load balancer
    // sends none to a server that is not ready), and the next write is stored.
    small.grow("64m");
    crate::helpers::poll_until("/readyz to see the space back", async || {
        let ready = client.get(url("/readyz")).send().await.ok()?;
        (ready.status().as_u16() == 200).then_some(())
    })
    .await;
    let (status, stored) = small
        .post("/api/v1/simulations", &crate::helpers::harmonic_request())
        .await;
    assert_eq!(status, 202, "{stored}");
    let health: serde_json::Value = client
        .get(url("/healthz"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(health["status"], "ok", "{health}");
    let ready = client.get(url("/readyz")).send().await.unwrap();
    assert_eq!(ready.status().as_u16(), 200);
    // What was acknowledged is committed: in the file once the process is killed.
    let mut db = small.killed_and_opened().await;
    let runs: i64 = sqlx::query_scalar("select count(*) from runs where id = ?")
        .bind(stored["id"].as_str().unwrap())
        .fetch_one(&mut db)
        .await
        .unwrap();
    assert_eq!(runs, 1, "the run acknowledged after recovery is stored");
    let total: i64 = sqlx::query_scalar("select count(*) from runs")
        .fetch_one(&mut db)
        .await
        .unwrap();
    assert_eq!(total, accepted as i64 + 1);
    // Closed before the tmpfs is unmounted, which an open file would keep busy.
    db.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_result_that_does_not_fit_the_disk_is_not_claimed_and_is_stored_once_space_returns() {
    let Some(small) = SmallDisk::start("a_result_that_does_not_fit_…", 1) else {
        return;
    };
    let client = reqwest::Client::new();
    let url = |path: &str| small.url(path);
    // 1 000 001 samples: 32 MB of states, ten times the disk.
    let mut request = crate::helpers::harmonic_request();
    request["duration_s"] = serde_json::json!(100);
    request["sample_rate_hz"] = serde_json::json!(10_000);
    let r = client
        .post(url("/api/v1/simulations?wait=5"))
        .json(&request)
        .send()
        .await
        .unwrap();
    assert_eq!(
        r.status().as_u16(),
        202,
        "a waited answer claims nothing unstored"
    );
    let run: serde_json::Value = r.json().await.unwrap();
    assert_ne!(run["status"], "succeeded", "{run}");
    let link = run["links"]["self"].as_str().unwrap().to_string();
    // The job keeps going back to the queue by itself; it never ends failed or running
    // forever. Give the worker room and it finishes without a restart.
    small.grow("128m");
    let done = crate::helpers::follow_url(&client, &url(&link)).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let samples = client
        .get(url(&format!("{link}/samples?channels=t&t_from=99.999")))
        .send()
        .await
        .unwrap();
    assert_eq!(samples.status().as_u16(), 200);
    let last: serde_json::Value = samples.json().await.unwrap();
    assert_eq!(last["t"].as_array().unwrap().len(), 11, "{last}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_on_a_full_disk_is_storage_full_and_changes_nothing_until_space_returns() {
    // No workers: what is queued stays queued.
    let Some(mut small) = SmallDisk::start("cancelling_on_a_full_disk_…", 0) else {
        return;
    };
    let client = &small.client;
    let url = |path: &str| small.url(path);
    let (status, run) = small
        .post("/api/v1/simulations", &crate::helpers::harmonic_request())
        .await;
    assert_eq!(status, 202, "{run}");
    let simulation_job = run["links"]["job"].as_str().unwrap().to_string();
    let sweep = serde_json::json!({
        "base": {
            "params": crate::helpers::table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 1, "sample_rate_hz": 100
        },
        "vary": {"k_s": [100, 200]}
    });
    let (status, queued) = small.post("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{queued}");
    let sweep_job = queued["links"]["job"].as_str().unwrap().to_string();
    small.fill().await;
    // A cancel is a small write, which the disk may still take (SQLite reuses the room
    // of its write-ahead log once folded): either it is refused as storage_full and the
    // job is untouched, or it is answered and the job is cancelled. Never an answer that
    // claims what is not stored.
    let mut refused = Vec::new();
    for link in [&simulation_job, &sweep_job] {
        let r = client.delete(url(link)).send().await.unwrap();
        let status = r.status().as_u16();
        let retry_after = r.headers().get("retry-after").cloned();
        let answer: serde_json::Value = r.json().await.unwrap();
        let now = small.job(link).await;
        match status {
            507 => {
                assert_eq!(answer["code"], "storage_full", "{answer}");
                assert_eq!(retry_after.unwrap(), "60");
                assert_eq!(
                    (&now["status"], &now["cancel_requested"]),
                    (&serde_json::json!("queued"), &serde_json::json!(false)),
                    "refused, yet changed: {now}"
                );
                refused.push(link.clone());
            }
            200 => assert_eq!(now["status"], "cancelled", "answered, yet {now}"),
            other => panic!("DELETE {link} on a full disk: {other} {answer}"),
        }
    }
    eprintln!(
        "on the full disk {} of 2 cancels were refused as storage_full",
        refused.len()
    );
    small.grow("64m");
    for link in &refused {
        let r = client.delete(url(link)).send().await.unwrap();
        assert_eq!(
            r.status().as_u16(),
            200,
            "DELETE {link} once space returned"
        );
    }
    let states: Vec<serde_json::Value> = vec![
        small.job(&simulation_job).await["status"].clone(),
        small.job(&sweep_job).await["status"].clone(),
    ];
    assert_eq!(states, ["cancelled", "cancelled"]);
    // And the cancels are in the file, not only in the answers.
    let mut db = small.killed_and_opened().await;
    let cancelled: i64 = sqlx::query_scalar("select count(*) from jobs where status = 'cancelled'")
        .fetch_one(&mut db)
        .await
        .unwrap();
    assert_eq!(cancelled, 2);
    db.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_cancelled_while_it_runs_on_a_full_disk_ends_cancelled_without_a_restart() {
    // One worker, and every sweep in one piece, so the sweep below runs while the disk
    // fills and the runs queued behind it wait. A lease longer than the test's patience:
    // the job must end without a lease running out.
    let Some(mut small) = SmallDisk::start_with(
        "a_sweep_cancelled_while_it_runs_…",
        1,
        &[
            "--sweep-chunk-work",
            "4000000000",
            "--lease-seconds",
            "3600",
        ],
    ) else {
        return;
    };
    let client = &small.client;
    let url = |path: &str| small.url(path);
    // 100 000 points of 19 001 samples: 1.9e9 point-samples, near the cap; minutes of
    // work on any machine, so it is still running when it is cancelled.
    let sweep = serde_json::json!({
        "base": {
            "params": crate::helpers::table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 19, "sample_rate_hz": 1000
        },
        "vary": {
            "k_s": {"from": 100, "to": 1000, "steps": 200},
            "c_s": {"from": 2, "to": 40, "steps": 500}
        }
    });
    let (status, queued) = small.post("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{queued}");
    let link = queued["links"]["job"].as_str().unwrap().to_string();
    crate::helpers::poll_until("the sweep to start", async || {
        (small.job(&link).await["status"] == "running").then_some(())
    })
    .await;
    small.fill().await;
    // Either the cancel is refused, and nothing about the job changed, or it is recorded.
    let r = client.delete(url(&link)).send().await.unwrap();
    let status = r.status().as_u16();
    let answer: serde_json::Value = r.json().await.unwrap();
    let now = small.job(&link).await;
    match status {
        507 => {
            assert_eq!(answer["code"], "storage_full", "{answer}");
            assert_eq!(
                now["cancel_requested"], false,
                "refused, yet changed: {now}"
            );
        }
        // 202: a running job stops at its next check.
        200 | 202 => assert!(
            now["cancel_requested"] == true || now["status"] == "cancelled",
            "answered, yet {now}"
        ),
        other => panic!("DELETE of the running sweep on a full disk: {other} {answer}"),
    }
    assert_ne!(now["status"], "succeeded", "{now}");
    // The worker meets the cancel while the disk is still full; what it writes then may
    // be refused too. Whatever it managed is honest: a final status is `cancelled`.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(3);
    let mut seen = now;
    while !crate::helpers::is_final(&seen) && std::time::Instant::now() < deadline {
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        seen = small.job(&link).await;
    }
    assert!(
        !crate::helpers::is_final(&seen) || seen["status"] == "cancelled",
        "{seen}"
    );
    eprintln!(
        "the cancel of the running sweep on the full disk answered {status}; the job was then {}",
        seen["status"]
    );
    // Space returns; a refused cancel is sent again. The sweep then ends cancelled by
    // itself: it neither stays running nor needs the server restarted.
    small.grow("64m");
    if status == 507 {
        let r = client.delete(url(&link)).send().await.unwrap();
        assert!(
            matches!(r.status().as_u16(), 200 | 202),
            "DELETE once space returned: {}",
            r.status()
        );
    }
    let done = crate::helpers::follow_url(client, &url(&link)).await;
    assert_eq!(done["status"], "cancelled", "{done}");
    let mut db = small.killed_and_opened().await;
    let (status, check): (String, String) = (
        sqlx::query_scalar("select status from jobs where kind = 'sweep'")
            .fetch_one(&mut db)
            .await
            .unwrap(),
        sqlx::query_scalar("pragma integrity_check")
            .fetch_one(&mut db)
            .await
            .unwrap(),
    );
    assert_eq!((status.as_str(), check.as_str()), ("cancelled", "ok"));
    db.close().await.unwrap();
}
