//! `quartercar db copy` between SQLite and PostgreSQL, both ways, on a class database
//! holding every kind of row: courses, teams, people with a password, enrollments, API
//! tokens (live, expired, revoked), a session, set-password links, audit entries,
//! simulated and uploaded runs with tags, channels and original bytes, and simulation, fit
//! and sweep jobs (the sweep in chunks, jobs that reference their sweep's job). The copy serves the class as the original did (same token, same
//! password, same session, same bytes), and a round trip SQLite → PostgreSQL → SQLite
//! gives back every row of every table, value for value (compared here by SQLite's own
//! typing, not by the copier's).

use crate::access::class::{Caller, write_class};
use crate::access::credentials::link_for;
use crate::helpers::{fixture, is_final, poll_until, release_track, start_app_on};
use reqwest::Method;
use serde_json::{Value, json};
use sqlx::{Column, Row, TypeInfo, ValueRef};
use std::path::Path;
use std::process::{Command, Output};

const PASSWORD: &str = "correct horse battery staple";

fn quartercar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Every row of every table of the SQLite file `db` (the migrations' own table left
/// out), each row rendered by its stored SQLite type, sorted: `{table: [rows]}`.
async fn dump(db: &Path) -> std::collections::BTreeMap<String, Vec<String>> {
    let pool = sqlx::SqlitePool::connect_with(
        quartercar::store::connect_options(db.to_str().unwrap()).unwrap(),
    )
    .await
    .expect("db");
    let tables: Vec<String> = sqlx::query_scalar(
        "select name from sqlite_master where type = 'table' \
         and name not like 'sqlite%' and name <> '_sqlx_migrations'",
    )
    .fetch_all(&pool)
    .await
    .unwrap();
    let mut dump = std::collections::BTreeMap::new();
    for table in tables {
        let rows = sqlx::query(&format!("select * from \"{table}\""))
            .fetch_all(&pool)
            .await
            .unwrap();
        let mut rendered: Vec<String> = rows
            .iter()
            .map(|row| {
                (0..row.len())
                    .map(|i| {
                        let raw = row.try_get_raw(i).unwrap();
                        let name = row.column(i).name().to_string();
                        let value = match raw.type_info().name() {
                            "NULL" => "null".to_string(),
                            "INTEGER" => format!("i{}", row.get::<i64, _>(i)),
                            "REAL" => format!("r{:x}", row.get::<f64, _>(i).to_bits()),
                            "TEXT" => format!("t{:?}", row.get::<String, _>(i)),
                            _ => format!("b{:?}", row.get::<Vec<u8>, _>(i)),
                        };
                        format!("{name}={value}")
                    })
                    .collect::<Vec<_>>()
                    .join(";")
            })
            .collect();
        rendered.sort();
        dump.insert(table, rendered);
    }
    pool.close().await;
    dump
}

/// A class, used: a password set and a session opened, runs simulated and uploaded with
/// tags, a fit and a sweep (on a road profile of its own, which its job refers to)
/// finished. Returns the folder, the file, the class and ana's
/// session cookie.
async fn used_class() -> (
    tempfile::TempDir,
    std::path::PathBuf,
    crate::access::class::Class,
    String,
) {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let db_text = db.to_str().unwrap().to_string();
    let class = write_class(&db_text).await;
    let link = link_for(&db_text, "ana").await;
    // A second link stays unused.
    link_for(&db_text, "bruno").await;
    // Small chunks, so that the sweep is stored as a parent and its chunk jobs.
    let app = start_app_on(dir, db.clone(), |c| c.sweep_chunk_work = 200).await;
    let c = &app.client;
    let set = c
        .post(app.url("/api/v1/account/password"))
        .json(&json!({"link": link, "password": PASSWORD}))
        .send()
        .await
        .unwrap();
    assert_eq!(set.status().as_u16(), 204);
    let login = c
        .post(app.url("/api/v1/session"))
        .json(&json!({"username": "ana", "password": PASSWORD}))
        .send()
        .await
        .unwrap();
    assert!(login.status().is_success(), "{}", login.status());
    let cookie = crate::access::credentials::session_cookie(&login);

    class.simulate(&app, Caller::Instructor, "staff run").await;
    class.simulate(&app, Caller::StudentA, "team A run").await;
    let profile = class
        .request(&app, Caller::StudentA, Method::POST, "/api/v1/simulations")
        .json(&json!({
            "name": "road profile",
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
            "excitation": {"kind": "profile", "t_s": [0, 0.25, 0.5, 1], "z_r_m": [0, 0.01, -0.005, 0]},
            "duration_s": 1, "sample_rate_hz": 200
        }))
        .send()
        .await
        .unwrap();
    assert_eq!(profile.status().as_u16(), 202);
    let upload = class
        .request(
            &app,
            Caller::StudentA,
            Method::POST,
            "/api/v1/experiments?name=copied%20track&tag=bench%3Ablue",
        )
        .header("content-type", "text/plain")
        .body(fixture("sample_tracker_tab.txt"))
        .send()
        .await
        .unwrap();
    assert_eq!(
        upload.status().as_u16(),
        201,
        "{}",
        upload.text().await.unwrap()
    );
    let (t, z) = release_track(0.0, 0.7e-3, 1);
    let mut track = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(&z) {
        track.push_str(&format!("{t:.3}\t0.1\t{z:.6}\n"));
    }
    let upload: Value = class
        .request(&app, Caller::StudentA, Method::POST, "/api/v1/experiments")
        .header("content-type", "text/plain")
        .body(track)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let fit: Value = class
        .request(&app, Caller::StudentA, Method::POST, "/api/v1/fits")
        .json(&json!({
            "experiment": upload["id"],
            "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
            "free": ["k_s", "c_s", "offset", "t0", "z0"]
        }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let sweep: Value = class
        .request(&app, Caller::StudentA, Method::POST, "/api/v1/sweeps")
        .json(&json!({
            "base": {
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                "excitation": {"kind": "profile", "t_s": [0, 0.5, 1], "z_r_m": [0, 0.005, 0]},
                "duration_s": 1, "sample_rate_hz": 200
            },
            "vary": {"k_s": [150, 200, 250]},
            "store_traces": [1]
        }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    for job in [&fit, &sweep] {
        let link = job["links"]["self"]
            .as_str()
            .expect("a job link")
            .to_string();
        poll_until("the job to finish", async || {
            let doc: Value = class
                .request(&app, Caller::StudentA, Method::GET, &link)
                .send()
                .await
                .ok()?
                .json()
                .await
                .ok()?;
            is_final(&doc).then_some(())
        })
        .await;
    }
    let dir = app.stop().await;
    (dir, db, class, cookie)
}

/// What the class sees of itself through a server on `database`: the runs an instructor
/// lists, the jobs ana lists, an upload's original bytes, and whether the password and
/// session still work.
async fn what_the_class_sees(
    database: &str,
    class: &crate::access::class::Class,
    cookie: &str,
) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let app = crate::helpers::start_app_at_database(dir, database, |_| {}).await;
    let get = |caller: Caller, path: &'static str| {
        let request = class.request(&app, caller, Method::GET, path);
        async move {
            let r = request.send().await.unwrap();
            assert_eq!(r.status().as_u16(), 200, "{path}");
            r.json::<Value>().await.unwrap()
        }
    };
    let runs = get(Caller::Instructor, "/api/v1/runs?limit=100").await;
    let (mut originals, mut profiles) = (Vec::new(), Vec::new());
    for run in runs["runs"].as_array().unwrap() {
        if run["kind"] == "experiment" {
            let id = run["id"].as_str().unwrap();
            let bytes = class
                .request(
                    &app,
                    Caller::Instructor,
                    Method::GET,
                    &format!("/api/v1/runs/{id}/original"),
                )
                .send()
                .await
                .unwrap()
                .bytes()
                .await
                .unwrap();
            originals.push(json!({"id": id, "bytes": bytes.len(), "sha256": format!("{:x}", <sha2::Sha256 as sha2::Digest>::digest(&bytes))}));
        }
        // A road profile, kept apart from its run, comes back whole.
        if run["excitation"]["kind"] == "profile" {
            let id = run["id"].as_str().unwrap();
            let whole: Value = class
                .request(
                    &app,
                    Caller::Instructor,
                    Method::GET,
                    &format!("/api/v1/runs/{id}"),
                )
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            // The simulation's, or the sweep's (on its trace).
            let heights = &whole["excitation"]["z_r_m"];
            assert!(
                *heights == json!([0.0, 0.01, -0.005, 0.0]) || *heights == json!([0.0, 0.005, 0.0]),
                "{heights}"
            );
            profiles.push(json!({"id": id, "excitation": whole["excitation"]}));
        }
    }
    let fits = get(Caller::StudentA, "/api/v1/fits").await;
    let sweeps = get(Caller::StudentA, "/api/v1/sweeps").await;
    let login = app
        .client
        .post(app.url("/api/v1/session"))
        .json(&json!({"username": "ana", "password": PASSWORD}))
        .send()
        .await
        .unwrap()
        .status()
        .as_u16();
    let with_session: Value = app
        .client
        .get(app.url("/api/v1/session"))
        .header("cookie", cookie)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let revoked = class
        .request(&app, Caller::Revoked, Method::GET, "/api/v1/runs")
        .send()
        .await
        .unwrap()
        .status()
        .as_u16();
    app.stop().await;
    json!({
        "runs": runs["runs"], "originals": originals, "profiles": profiles, "fits": fits, "sweeps": sweeps,
        "login": login, "session": with_session, "revoked": revoked,
    })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_class_copied_to_postgresql_and_back_is_the_same_class_row_for_row() {
    let postgres = match crate::postgres::server() {
        Ok(_) => crate::postgres::fresh_database().await,
        Err(why) => {
            println!("skipped: no PostgreSQL for the copy test: {why}");
            return;
        }
    };
    let (dir, db, class, cookie) = used_class().await;
    let db_text = db.to_str().unwrap();
    let before = dump(&db).await;
    for table in [
        "runs",
        "run_tags",
        "run_channels",
        "profiles",
        "experiments",
        "courses",
        "teams",
        "people",
        "enrollments",
        "api_tokens",
        "sessions",
        "password_links",
        "audit",
        "jobs",
    ] {
        assert!(!before[table].is_empty(), "the class has rows of {table}");
    }
    let chunks = before["jobs"]
        .iter()
        .filter(|row| row.contains("parent_seq=i"))
        .count();
    assert!(
        chunks >= 3,
        "the sweep went in chunks: {:#?}",
        before["jobs"]
    );
    // The sweep refers to its road profile; the simulation's is another.
    assert!(
        before["jobs"]
            .iter()
            .any(|row| row.contains("profile_digest=t")),
        "{:#?}",
        before["jobs"]
    );
    assert_eq!(before["profiles"].len(), 2);

    // SQLite → PostgreSQL: every table listed with its rows.
    let there = quartercar(&["db", "copy", "--from", db_text, "--to", &postgres]);
    assert!(
        there.status.success(),
        "{}",
        String::from_utf8_lossy(&there.stderr)
    );
    let listed = String::from_utf8_lossy(&there.stdout).to_string();
    for (table, rows) in &before {
        assert!(
            listed.contains(&format!("{table}\t{} rows\tsha256 ", rows.len())),
            "{table}: {listed}"
        );
    }
    // A second copy into the same, now full, database is refused.
    let again = quartercar(&["db", "copy", "--from", db_text, "--to", &postgres]);
    assert!(!again.status.success());
    let why = String::from_utf8_lossy(&again.stderr);
    assert!(why.contains("empty database only"), "{why}");

    // PostgreSQL → SQLite: a new file with exactly the rows of the original.
    let back = dir.path().join("back.db");
    let back_text = back.to_str().unwrap();
    let home = quartercar(&["db", "copy", "--from", &postgres, "--to", back_text]);
    assert!(
        home.status.success(),
        "{}",
        String::from_utf8_lossy(&home.stderr)
    );
    assert_eq!(dump(&back).await, before);
    assert!(
        quartercar(&["db", "check", "--database", back_text])
            .status
            .success()
    );

    // Each copy serves the class as the original does.
    let seen = what_the_class_sees(db_text, &class, &cookie).await;
    assert_eq!(seen["login"], 200);
    assert!(seen["session"].to_string().contains("\"ana\""), "{seen}");
    assert_eq!(seen["fits"]["studies"].as_array().map(Vec::len), Some(1));
    assert_eq!(seen["sweeps"]["studies"].as_array().map(Vec::len), Some(1));
    let names: Vec<&str> = seen["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|r| r["name"].as_str())
        .collect();
    assert!(names.contains(&"copied track"), "{names:?}");
    assert_eq!(seen["revoked"], 401);
    assert_eq!(seen["runs"].as_array().unwrap().len(), 7);
    assert_eq!(seen["originals"].as_array().unwrap().len(), 2);
    // The simulation's and the sweep's trace's.
    assert_eq!(seen["profiles"].as_array().unwrap().len(), 2);
    assert_eq!(what_the_class_sees(&postgres, &class, &cookie).await, seen);
    assert_eq!(what_the_class_sees(back_text, &class, &cookie).await, seen);

    // New rows on the PostgreSQL copy get numbers of their own (its generators continue
    // after the copied rows).
    let app =
        crate::helpers::start_app_at_database(tempfile::tempdir().unwrap(), &postgres, |_| {})
            .await;
    class
        .simulate(&app, Caller::StudentB, "after the copy")
        .await;
    app.stop().await;
}
