//! `decimal=comma` on every CSV route: semicolons between cells and decimal commas, read
//! back to the same cells and numbers as the default; cells holding a semicolon quoted;
//! `decimal=point` the same as the default; any other value refused with
//! `invalid_parameters` naming `decimal`.

use crate::access::class::{Caller, Class, write_class};
use crate::helpers::{TestApp, release_track, spawn_app, start_app_on, table1};
use reqwest::Method;
use serde_json::{Value, json};

/// The rows of a CSV text, each cell split at `delimiter` outside quotes, quotes undone.
fn parse(text: &str, delimiter: char) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let (mut row, mut cell, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            c if c == delimiter && !quoted => row.push(std::mem::take(&mut cell)),
            '\n' if !quoted => {
                row.push(std::mem::take(&mut cell));
                rows.push(std::mem::take(&mut row));
            }
            c => cell.push(c),
        }
    }
    assert!(
        !quoted && cell.is_empty(),
        "the text ends inside a row: {text}"
    );
    rows
}

/// Asserts that `comma` holds the table of `point` in the decimal-comma format; returns
/// how many numbers were compared.
fn assert_same_table(point: &str, comma: &str) -> usize {
    let (p, c) = (parse(point, ','), parse(comma, ';'));
    assert_eq!(p.len(), c.len(), "rows:\n{point}\n{comma}");
    let mut numbers = 0;
    for (p_row, c_row) in p.iter().zip(&c) {
        assert_eq!(p_row.len(), c_row.len(), "cells: {p_row:?} {c_row:?}");
        for (p_cell, c_cell) in p_row.iter().zip(c_row) {
            match p_cell.parse::<f64>() {
                Ok(value) => {
                    assert!(!c_cell.contains('.'), "{c_cell} has a decimal point");
                    assert_eq!(
                        p_cell.contains('.'),
                        c_cell.contains(','),
                        "{p_cell} {c_cell}"
                    );
                    let read: f64 = c_cell.replace(',', ".").parse().expect(c_cell);
                    assert_eq!(read.to_bits(), value.to_bits(), "{p_cell} {c_cell}");
                    numbers += 1;
                }
                Err(_) => assert_eq!(p_cell, c_cell),
            }
        }
    }
    numbers
}

/// The body of `GET path` as `caller` (any caller on a personal server).
async fn text(app: &TestApp, class: Option<&Class>, path: &str) -> (u16, String) {
    let request = match class {
        Some(class) => class.request(app, Caller::Instructor, Method::GET, path),
        None => app.client.get(app.url(path)),
    };
    let r = request.send().await.expect("get");
    let status = r.status().as_u16();
    if status == 200 {
        let media = r.headers()["content-type"]
            .to_str()
            .expect("ascii")
            .to_string();
        assert!(media.starts_with("text/csv"), "{path}: {media}");
    }
    (status, r.text().await.expect("body"))
}

/// `path` (which has a query) in the default format, with `decimal=point` and with
/// `decimal=comma`: the same table each time; and `decimal=foo` refused.
async fn check_route(app: &TestApp, class: Option<&Class>, path: &str) -> (String, usize) {
    let (status, point) = text(app, class, path).await;
    assert_eq!(status, 200, "{path}: {point}");
    let (status, explicit) = text(app, class, &format!("{path}&decimal=point")).await;
    assert_eq!((status, &explicit), (200, &point), "{path}");
    let (status, comma) = text(app, class, &format!("{path}&decimal=comma")).await;
    assert_eq!(status, 200, "{path}: {comma}");
    let numbers = assert_same_table(&point, &comma);
    let (status, refused) = text(app, class, &format!("{path}&decimal=foo")).await;
    assert_eq!(status, 422, "{path}: {refused}");
    let problem: Value = serde_json::from_str(&refused).expect("a problem");
    assert_eq!(problem["code"], "invalid_parameters", "{problem}");
    assert_eq!(problem["parameter"], "decimal", "{problem}");
    (comma, numbers)
}

#[tokio::test]
async fn samples_runs_and_sweeps_read_back_the_same_with_a_decimal_comma() {
    let app = spawn_app().await;
    let body = json!({
        "name": "a;b, c",
        "params": table1(),
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": 1, "sample_rate_hz": 200,
        "tags": {"group": "3", "note": "x;y"}
    });
    let (status, run) = app.post_json("/api/v1/simulations?wait=60", &body).await;
    assert_eq!(status, 201, "{run}");
    let id = run["id"].as_str().expect("id");
    let sweep = json!({
        "base": {
            "params": table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 1, "sample_rate_hz": 100
        },
        "vary": {"k_s": [150, 200, 250.5]}
    });
    let (status, done) = app.post_json("/api/v1/sweeps?wait=60", &sweep).await;
    assert_eq!(status, 201, "{done}");
    let sweep_id = done["id"].as_str().expect("id");

    let (_, numbers) = check_route(
        &app,
        None,
        &format!("/api/v1/runs/{id}/samples?format=csv&channels=t,z_s"),
    )
    .await;
    assert_eq!(numbers, 2 * 201, "every sample of t and z_s");
    let (comma, numbers) = check_route(&app, None, "/api/v1/runs?format=csv").await;
    assert!(numbers >= 6, "the parameters of the run: {comma}");
    // The name and the tags hold a semicolon: quoted, the comma inside left as it is.
    assert!(comma.contains(";\"a;b, c\";"), "{comma}");
    assert!(comma.contains("\"group=3;note=x;y\""), "{comma}");
    let (_, numbers) =
        check_route(&app, None, &format!("/api/v1/sweeps/{sweep_id}?format=csv")).await;
    assert!(numbers >= 3, "the grid's values and metrics");
    // The JSON answers do not mind the parameter, but still refuse a bad value.
    let (status, _) = app
        .get_json(&format!("/api/v1/sweeps/{sweep_id}?decimal=comma"))
        .await;
    assert_eq!(status, 200);
    let (status, problem) = app
        .get_json(&format!("/api/v1/runs/{id}/samples?decimal=foo"))
        .await;
    assert_eq!((status, &problem["parameter"]), (422, &json!("decimal")));
}

/// An upload of a noisy release track by `caller`, named `name`.
async fn upload(app: &TestApp, class: &Class, caller: Caller, seed: u64, name: &str) {
    let (t, z) = release_track(0.0, 0.0005, seed);
    let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(&z) {
        text.push_str(&format!("{t:.4}\t0.1\t{z:.6}\n"));
    }
    let query = form_urlencoded::Serializer::new(String::new())
        .extend_pairs([
            ("name", name),
            ("test", "free"),
            ("m_s", "1.6"),
            ("m_u", "0.6"),
            ("k_s", "200"),
            ("c_s", "8"),
            ("k_t", "10000"),
        ])
        .finish();
    let r = class
        .request(
            app,
            caller,
            Method::POST,
            &format!("/api/v1/experiments?{query}"),
        )
        .header("content-type", "text/plain")
        .body(text)
        .send()
        .await
        .expect("upload");
    assert_eq!(r.status().as_u16(), 201);
}

#[tokio::test]
async fn the_class_tables_and_the_roster_links_take_a_decimal_comma() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let class = write_class(db.to_str().expect("utf-8")).await;
    let app = start_app_on(dir, db, |_| {}).await;
    for seed in 1..=3 {
        upload(
            &app,
            &class,
            Caller::StudentA,
            seed,
            &format!("drop {seed}; take 1, 2"),
        )
        .await;
    }
    let course = class.course.to_string();
    let (comma, numbers) = check_route(
        &app,
        Some(&class),
        &format!("/api/v1/courses/{course}/summary?format=csv"),
    )
    .await;
    assert!(numbers >= 5, "the team's estimates: {comma}");
    let (comma, numbers) = check_route(
        &app,
        Some(&class),
        &format!("/api/v1/courses/{course}/export.csv?"),
    )
    .await;
    assert!(
        numbers >= 3 * 8,
        "each run's parameters and analysis: {comma}"
    );
    assert!(comma.contains(";\"drop 1; take 1, 2\";"), "{comma}");
    let (status, problem) = text(
        &app,
        Some(&class),
        &format!("/api/v1/courses/{course}/export.csv?format=csv"),
    )
    .await;
    assert_eq!(status, 422, "{problem}");

    // The roster's links: refused before anything is stored, then in each format.
    let post = |query: &str, roster: &str| {
        class
            .request(
                &app,
                Caller::Instructor,
                Method::POST,
                &format!("/api/v1/courses/{course}/roster?{query}"),
            )
            .header("content-type", "text/csv")
            .body(roster.to_string())
            .send()
    };
    let roster = "username,name,team,role\nedu,\"Edu; E., Jr\",Team C,student\n";
    let refused = post("format=csv&decimal=foo", roster).await.expect("post");
    assert_eq!(refused.status().as_u16(), 422);
    let problem: Value = refused.json().await.expect("problem");
    assert_eq!(problem["parameter"], "decimal", "{problem}");
    let r = post("format=csv&decimal=comma", roster)
        .await
        .expect("post");
    assert_eq!(r.status().as_u16(), 201);
    let links = r.text().await.expect("csv");
    let rows = parse(&links, ';');
    assert_eq!(rows[0], ["username", "name", "team", "link"], "{links}");
    assert_eq!(rows[1][..3], ["edu", "Edu; E., Jr", "Team C"], "{links}");
    assert!(rows[1][3].starts_with("/account/password?link="), "{links}");
    assert!(links.contains("edu;\"Edu; E., Jr\";Team C;"), "{links}");
    let r = post(
        "format=csv",
        "username,name,team,role\nfia,\"Fia; F.\",Team C,student\n",
    )
    .await
    .expect("post");
    assert_eq!(r.status().as_u16(), 201);
    let links = r.text().await.expect("csv");
    assert!(
        links.starts_with("username,name,team,link\nfia,Fia; F.,Team C,"),
        "{links}"
    );
}
