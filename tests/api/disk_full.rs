//! A full disk is named as such: SQLite's SQLITE_FULL (here from a real database at its
//! page limit, `max_page_count`) is `StoreError::Full`, answered 507 `storage_full` with
//! `Retry-After`, never a 500 or a 404.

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
