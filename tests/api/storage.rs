//! The on-disk cost of samples: at most 8.5 bytes per stored value on a 100-run database,
//! on either backend.

use crate::helpers::{harmonic_request, spawn_app};
use sqlx::Row;

/// The budget per stored sample value, including the engine's page overhead [bytes].
const MAX_BYTES_PER_VALUE: f64 = 8.5;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_hundred_runs_cost_at_most_8_5_bytes_per_stored_value() {
    let app = spawn_app().await;
    let mut runs = Vec::new();
    for i in 0..100 {
        let mut request = harmonic_request();
        request["name"] = serde_json::json!(format!("run {i}"));
        let (status, run) = app.post_json("/api/v1/simulations", &request).await;
        assert_eq!(status, 202, "{run}");
        runs.push(run["links"]["self"].as_str().unwrap().to_string());
    }
    for link in &runs {
        let run = app.follow(link).await;
        assert_eq!(run["status"], "succeeded", "{run}");
    }
    let (bytes, values) = if quartercar::store::is_postgres(&app.database) {
        let database = app.database.clone();
        let _dir = app.stop().await;
        postgres_bytes_and_values(&database).await
    } else {
        let db = app.db_path.clone();
        let _dir = app.stop().await;
        sqlite_bytes_and_values(&db).await
    };
    assert_eq!(values, 100 * 4 * 10_001);
    let per_value = bytes / values as f64;
    println!("{per_value:.4} bytes per stored value ({bytes} bytes, {values} values)");
    assert!(
        per_value <= MAX_BYTES_PER_VALUE,
        "{per_value:.3} bytes per value"
    );
}

/// The size of the vacuumed file and the number of stored values.
async fn sqlite_bytes_and_values(db: &std::path::Path) -> (f64, i64) {
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    sqlx::query("vacuum").execute(&pool).await.unwrap();
    sqlx::query("pragma wal_checkpoint(truncate)")
        .execute(&pool)
        .await
        .unwrap();
    let values: i64 = sqlx::query("select sum(length(data)) / 8 from run_channels")
        .fetch_one(&pool)
        .await
        .unwrap()
        .get(0);
    pool.close().await;
    (std::fs::metadata(db).unwrap().len() as f64, values)
}

/// The size on disk of the vacuumed tables of runs (rows, out-of-line values and
/// indexes: the database's fixed catalog is not the runs' cost) and the number of stored
/// values. The rows a run updates as it goes (its run and job rows: status, progress) are
/// rewritten compactly first, as SQLite's `vacuum` rewrites its whole file: otherwise the
/// pages their old versions spread over, which depend on when the updates met
/// autovacuum, would count as the samples' cost. The channels are written once.
async fn postgres_bytes_and_values(database: &str) -> (f64, i64) {
    let pool = sqlx::PgPool::connect(database).await.unwrap();
    for statement in ["vacuum full runs, jobs", "vacuum"] {
        sqlx::raw_sql(statement).execute(&pool).await.unwrap();
    }
    let values: i64 = sqlx::query("select sum(length(data))::bigint / 8 from run_channels")
        .fetch_one(&pool)
        .await
        .unwrap()
        .get(0);
    let bytes: i64 = sqlx::query(
        "select (pg_total_relation_size('run_channels') + pg_total_relation_size('runs') \
         + pg_total_relation_size('jobs'))::bigint",
    )
    .fetch_one(&pool)
    .await
    .unwrap()
    .get(0);
    pool.close().await;
    (bytes as f64, values)
}
