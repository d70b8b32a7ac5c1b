//! The SQLite database file as backups see it: whole after a clean stop, copied
//! consistently while the server serves, and checked for damage.

use crate::helpers::{TestApp, harmonic_request, spawn_sqlite_app_with};
use std::path::Path;
use std::process::{Command, Output};

fn quartercar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(args)
        .env_remove("QUARTERCAR_DATABASE")
        .output()
        .expect("the binary runs")
}

/// Stores `n` finished simulations.
async fn simulate(app: &TestApp, n: usize) {
    let mut request = harmonic_request();
    request["duration_s"] = serde_json::json!(2);
    for _ in 0..n {
        let (status, run) = app.post_json("/api/v1/simulations", &request).await;
        assert_eq!(status, 202, "{run}");
        let done = app
            .follow(&format!("/api/v1/runs/{}", run["id"].as_str().unwrap()))
            .await;
        assert_eq!(done["status"], "succeeded");
    }
}

/// The number of runs a server on `database` lists.
async fn runs_in(database: &Path) -> usize {
    let db = database.to_str().unwrap().to_string();
    let app = spawn_sqlite_app_with(|c| c.database = db).await;
    let n = app.runs().await.len();
    app.stop().await;
    n
}

#[tokio::test]
async fn after_a_clean_stop_the_main_file_alone_holds_every_run() {
    let app = spawn_sqlite_app_with(|_| {}).await;
    simulate(&app, 3).await;
    let db = app.db_path.clone();
    let dir = app.stop().await;
    let wal = db.with_extension("db-wal");
    assert!(
        !wal.exists() || std::fs::metadata(&wal).unwrap().len() == 0,
        "the WAL still holds {} bytes",
        std::fs::metadata(&wal).unwrap().len()
    );
    let copy = dir.path().join("copy.db");
    std::fs::copy(&db, &copy).unwrap();
    assert_eq!(runs_in(&copy).await, 3);
}

#[tokio::test]
async fn a_backup_taken_while_serving_opens_with_every_run_and_never_overwrites() {
    let app = spawn_sqlite_app_with(|_| {}).await;
    simulate(&app, 2).await;
    let out = tempfile::tempdir().unwrap();
    let backup = out.path().join("backup.db");
    let db = app.db_path.to_str().unwrap().to_string();
    let args = ["db", "backup", backup.to_str().unwrap(), "--database", &db];
    let result = quartercar(&args);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    // Still serving, and the original keeps its runs.
    assert_eq!(app.runs().await.len(), 2);
    let size = std::fs::metadata(&backup).unwrap().len();
    let again = quartercar(&args);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("exists"));
    assert_eq!(std::fs::metadata(&backup).unwrap().len(), size);
    app.stop().await;
    let check = quartercar(&["db", "check", "--database", backup.to_str().unwrap()]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    assert_eq!(runs_in(&backup).await, 2);
}

#[tokio::test]
async fn db_check_fails_on_a_damaged_copy() {
    let app = spawn_sqlite_app_with(|_| {}).await;
    simulate(&app, 2).await;
    let db = app.db_path.clone();
    let dir = app.stop().await;
    let good = quartercar(&["db", "check", "--database", db.to_str().unwrap()]);
    assert!(
        good.status.success(),
        "{}",
        String::from_utf8_lossy(&good.stderr)
    );
    // Overwrite every page but the first (the header and schema) with noise.
    let damaged = dir.path().join("damaged.db");
    let mut bytes = std::fs::read(&db).unwrap();
    let page = usize::from(u16::from_be_bytes([bytes[16], bytes[17]]));
    for (i, b) in bytes.iter_mut().enumerate().skip(page) {
        *b = (i.wrapping_mul(2_654_435_761) >> 13) as u8;
    }
    std::fs::write(&damaged, &bytes).unwrap();
    let bad = quartercar(&["db", "check", "--database", damaged.to_str().unwrap()]);
    assert!(!bad.status.success());
    assert!(!String::from_utf8_lossy(&bad.stderr).is_empty());
}
