//! Credentials from first link to revocation: setting a password, signing in and out, the
//! session cookie and cross-site refusals, the sign-in rate limit, a token created and
//! revoked through the API, the refusal to serve an open database beyond loopback, and a
//! scan of the database, its WAL and the logs for every secret used.

use super::class::{Caller, small_simulation, write_class};
use crate::helpers::start_app_on;
use quartercar::app::{App, ServeConfig, StartError};
use quartercar::auth::Secret;
use quartercar::store::Store;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};
use std::time::Duration;

const PASSWORD: &str = "correct horse battery staple";

/// Stores a set-password link for `username`; returns the link's secret.
pub(crate) async fn link_for(db: &str, username: &str) -> String {
    let store = Store::open(db).await.expect("store");
    let person = store.person_by_username(username).await.expect("person");
    let secret = Secret::generate();
    store
        .create_password_link(&secret.sha256_hex(), &person.id, Duration::from_secs(600))
        .await
        .expect("link");
    store.close().await;
    secret.expose_secret().to_string()
}

pub(crate) fn session_cookie(response: &reqwest::Response) -> String {
    let set = response
        .headers()
        .get("set-cookie")
        .expect("a cookie is set")
        .to_str()
        .expect("ascii");
    for attribute in ["HttpOnly", "SameSite=Lax", "Path=/"] {
        assert!(set.contains(attribute), "{set} lacks {attribute}");
    }
    set.split(';').next().expect("name=value").to_string()
}

#[tokio::test]
async fn a_student_sets_a_password_signs_in_and_out_and_cross_site_changes_are_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let db_text = db.to_str().expect("utf-8").to_string();
    write_class(&db_text).await;
    let link = link_for(&db_text, "ana").await;
    let app = start_app_on(dir, db, |_| {}).await;
    let c = &app.client;

    // A used link cannot be used again; a short password is refused.
    let short = c
        .post(app.url("/api/v1/account/password"))
        .json(&json!({"link": link, "password": "short"}))
        .send()
        .await
        .expect("post");
    assert_eq!(short.status().as_u16(), 422);
    let set = c
        .post(app.url("/api/v1/account/password"))
        .json(&json!({"link": link, "password": PASSWORD}))
        .send()
        .await
        .expect("post");
    assert_eq!(set.status().as_u16(), 204);
    let again = c
        .post(app.url("/api/v1/account/password"))
        .json(&json!({"link": link, "password": PASSWORD}))
        .send()
        .await
        .expect("post");
    assert_eq!(again.status().as_u16(), 404);

    let wrong = c
        .post(app.url("/api/v1/session"))
        .json(&json!({"username": "ana", "password": "not the password"}))
        .send()
        .await
        .expect("login");
    assert_eq!(wrong.status().as_u16(), 401);
    let login = c
        .post(app.url("/api/v1/session"))
        .json(&json!({"username": "ANA", "password": PASSWORD}))
        .send()
        .await
        .expect("login");
    assert_eq!(login.status().as_u16(), 200);
    let cookie = session_cookie(&login);
    let me: Value = login.json().await.expect("json");
    assert_eq!(me["username"], "ana", "{me}");
    assert_eq!(me["courses"][0]["role"], "student", "{me}");

    // The cookie reads; a change it carries must be same-origin.
    let list = c
        .get(app.url("/api/v1/runs"))
        .header("cookie", &cookie)
        .send()
        .await
        .expect("list");
    assert_eq!(list.status().as_u16(), 200);
    let jobs_before = app.job_count().await;
    for headers in [
        vec![],
        vec![("sec-fetch-site", "cross-site")],
        vec![("origin", "http://evil.example")],
    ] {
        let mut request = c
            .post(app.url("/api/v1/simulations"))
            .header("cookie", &cookie)
            .json(&small_simulation("csrf"));
        for (k, v) in &headers {
            request = request.header(*k, *v);
        }
        let refused = request.send().await.expect("post");
        assert_eq!(refused.status().as_u16(), 403, "{headers:?}");
        let problem: Value = refused.json().await.expect("problem");
        assert_eq!(problem["code"], "cross_site");
    }
    let same = c
        .post(app.url("/api/v1/simulations"))
        .header("cookie", &cookie)
        .header("sec-fetch-site", "same-origin")
        .json(&small_simulation("mine"))
        .send()
        .await
        .expect("post");
    assert_eq!(same.status().as_u16(), 202);
    let run: Value = same.json().await.expect("run");
    assert_eq!(run["owner"]["team"], "Team A", "{run}");
    assert_eq!(run["owner"]["author"], "ANA", "{run}");
    assert_eq!(app.job_count().await, jobs_before + 1);

    // Signing out ends the session.
    let out = c
        .delete(app.url("/api/v1/session"))
        .header("cookie", &cookie)
        .header("sec-fetch-site", "same-origin")
        .send()
        .await
        .expect("logout");
    assert_eq!(out.status().as_u16(), 204);
    let after = c
        .get(app.url("/api/v1/runs"))
        .header("cookie", &cookie)
        .send()
        .await
        .expect("list");
    assert_eq!(after.status().as_u16(), 401);
    assert!(after.headers().get("www-authenticate").is_some());
}

#[tokio::test]
async fn sign_in_attempts_beyond_the_limit_wait_with_retry_after() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    write_class(db.to_str().expect("utf-8")).await;
    let app = start_app_on(dir, db, |_| {}).await;
    let mut statuses = Vec::new();
    for _ in 0..12 {
        let r = app
            .client
            .post(app.url("/api/v1/session"))
            .json(&json!({"username": "bruno", "password": "guess guess guess"}))
            .send()
            .await
            .expect("login");
        let status = r.status().as_u16();
        if status == 429 {
            let wait: u64 = r
                .headers()
                .get("retry-after")
                .expect("Retry-After")
                .to_str()
                .expect("ascii")
                .parse()
                .expect("seconds");
            assert!((1..=30).contains(&wait), "{wait}");
        }
        statuses.push(status);
    }
    assert_eq!(&statuses[..10], &[401; 10], "{statuses:?}");
    assert_eq!(&statuses[10..], &[429, 429], "{statuses:?}");
}

#[tokio::test]
async fn a_token_made_through_the_api_works_until_revoked_and_never_exceeds_its_scopes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let class = write_class(db.to_str().expect("utf-8")).await;
    let app = start_app_on(dir, db, |_| {}).await;
    let c = &app.client;
    let ines = &class.auth[&Caller::Instructor];
    let created = c
        .post(app.url("/api/v1/account/tokens"))
        .header("authorization", ines)
        .json(&json!({"name": "notebook", "scopes": "runs:read"}))
        .send()
        .await
        .expect("create");
    assert_eq!(created.status().as_u16(), 201);
    let created: Value = created.json().await.expect("json");
    let secret = created["token"].as_str().expect("shown once").to_string();
    assert!(
        secret.starts_with("qc_")
            && secret.starts_with(created["prefix"].as_str().expect("prefix"))
    );
    let bearer = format!("Bearer {secret}");
    let read = c
        .get(app.url("/api/v1/runs"))
        .header("authorization", &bearer)
        .send()
        .await
        .expect("read");
    assert_eq!(read.status().as_u16(), 200);
    let write = c
        .post(app.url("/api/v1/simulations"))
        .header("authorization", &bearer)
        .json(&small_simulation("read-only"))
        .send()
        .await
        .expect("write");
    assert_eq!(write.status().as_u16(), 403);
    // The list never shows a secret.
    let list: Value = c
        .get(app.url("/api/v1/account/tokens"))
        .header("authorization", ines)
        .send()
        .await
        .expect("list")
        .json()
        .await
        .expect("json");
    assert!(!list.to_string().contains(&secret));
    let id = created["id"].as_str().expect("id");
    let revoked = c
        .delete(app.url(&format!("/api/v1/account/tokens/{id}")))
        .header("authorization", ines)
        .send()
        .await
        .expect("revoke");
    assert_eq!(revoked.status().as_u16(), 200);
    let after = c
        .get(app.url("/api/v1/runs"))
        .header("authorization", &bearer)
        .send()
        .await
        .expect("read");
    assert_eq!(after.status().as_u16(), 401);
    // Another person cannot revoke it (it is not theirs: 404).
    let other = c
        .delete(app.url(&format!("/api/v1/account/tokens/{id}")))
        .header("authorization", &class.auth[&Caller::StudentA])
        .send()
        .await
        .expect("revoke");
    assert_eq!(other.status().as_u16(), 404);
}

#[tokio::test]
async fn a_database_without_accounts_is_not_served_beyond_loopback() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("open.db");
    let mut config = ServeConfig::for_database(db.to_str().expect("utf-8"));
    // Refused before anything binds.
    config.bind = "0.0.0.0:0".into();
    match App::build(&config).await {
        Err(e @ StartError::OpenWithoutAccounts { .. }) => {
            assert!(e.to_string().contains("quartercar admin init"), "{e}");
        }
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(_) => panic!("a database without accounts was served on 0.0.0.0"),
    }
}

/// Everything the server and the database files hold after a session of use must not
/// contain the password, the session cookie's value, a token or a set-password link.
#[tokio::test]
async fn no_secret_is_stored_or_logged_in_plain_text() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let db_text = db.to_str().expect("utf-8").to_string();
    let class = write_class(&db_text).await;
    let link = link_for(&db_text, "ana").await;
    let mut child = Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(["serve", "--bind", "127.0.0.1:0", "--database", &db_text])
        .env("RUST_LOG", "debug")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let mut stdout = BufReader::new(child.stdout.take().expect("stdout"));
    let mut line = String::new();
    stdout.read_line(&mut line).expect("its address");
    let base = line.trim().trim_start_matches("listening on ").to_string();
    let c = reqwest::Client::new();
    let set = c
        .post(format!("{base}/api/v1/account/password"))
        .json(&json!({"link": link, "password": PASSWORD}))
        .send()
        .await
        .expect("set");
    assert_eq!(set.status().as_u16(), 204);
    let login = c
        .post(format!("{base}/api/v1/session"))
        .json(&json!({"username": "ana", "password": PASSWORD}))
        .send()
        .await
        .expect("login");
    let cookie = session_cookie(&login);
    let session = cookie.split_once('=').expect("name=value").1.to_string();
    let created: Value = c
        .post(format!("{base}/api/v1/account/tokens"))
        .header("cookie", &cookie)
        .header("sec-fetch-site", "same-origin")
        .json(&json!({"name": "scan"}))
        .send()
        .await
        .expect("token")
        .json()
        .await
        .expect("json");
    let token = created["token"].as_str().expect("token").to_string();
    for auth in [
        format!("Bearer {token}"),
        class.auth[&Caller::Instructor].clone(),
    ] {
        let r = c
            .get(format!("{base}/api/v1/runs"))
            .header("authorization", auth)
            .send()
            .await
            .expect("read");
        assert_eq!(r.status().as_u16(), 200);
    }
    let _ = child.kill();
    let _ = child.wait();
    let mut logs = String::new();
    stdout.read_to_string(&mut logs).expect("stdout");
    child
        .stderr
        .take()
        .expect("stderr")
        .read_to_string(&mut logs)
        .expect("stderr");
    assert!(
        logs.contains("request"),
        "the logs were captured: {logs:.300}"
    );
    let instructor_token = class.auth[&Caller::Instructor]
        .trim_start_matches("Bearer ")
        .to_string();
    let secrets = [
        PASSWORD,
        session.as_str(),
        token.as_str(),
        link.as_str(),
        instructor_token.as_str(),
    ];
    let mut haystacks = vec![("logs".to_string(), logs.into_bytes())];
    for suffix in ["", "-wal", "-shm"] {
        let path = format!("{db_text}{suffix}");
        if let Ok(bytes) = std::fs::read(&path) {
            haystacks.push((path, bytes));
        }
    }
    for (name, bytes) in &haystacks {
        for secret in secrets {
            assert!(
                !bytes.windows(secret.len()).any(|w| w == secret.as_bytes()),
                "{name} holds a secret in plain text"
            );
        }
    }
}

#[tokio::test]
async fn the_server_deletes_ended_sessions_and_keeps_live_ones() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let db_text = db.to_str().expect("utf-8").to_string();
    let class = write_class(&db_text).await;
    let store = Store::open(&db_text).await.expect("store");
    let ana = &class.people[&Caller::StudentA];
    let (live, ended) = (Secret::generate(), Secret::generate());
    for secret in [&live, &ended] {
        store
            .create_session(&secret.sha256_hex(), ana, Duration::from_secs(3600))
            .await
            .expect("session");
    }
    sqlx::query("update sessions set expires_at = '2000-01-01T00:00:00.000Z' where hash = ?")
        .bind(ended.sha256_hex())
        .execute(
            &sqlx::SqlitePool::connect(&format!("sqlite://{db_text}"))
                .await
                .expect("pool"),
        )
        .await
        .expect("age the session");
    store.close().await;

    let app = start_app_on(dir, db, |_| {}).await;
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", app.db_path.display()))
        .await
        .expect("pool");
    let count = |hash: String| {
        let pool = pool.clone();
        async move {
            sqlx::query_scalar::<_, i64>("select count(*) from sessions where hash = ?")
                .bind(hash)
                .fetch_one(&pool)
                .await
                .expect("count")
        }
    };
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    while count(ended.sha256_hex()).await > 0 {
        assert!(
            std::time::Instant::now() < deadline,
            "the ended session was not deleted"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!(count(live.sha256_hex()).await, 1, "the live session stays");
}
