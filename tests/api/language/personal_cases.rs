//! The mistakes of a personal server's users: bodies and fields, queries, uploads the
//! parser refuses, and what does not exist.

use super::case::{Case, delete, form, get, post, raw, upload};
use super::catalogue::{Report, check_cases};
use crate::helpers::{fixture, harmonic_request, spawn_app, table1};
use reqwest::Method;
use serde_json::{Value, json};

/// `count` Tab rows of a falling track at 60 fps.
fn rows(count: usize) -> String {
    (0..count)
        .map(|n| format!("{:.3}\t{:.3}\r\n", n as f64 / 60.0, 0.5 - 0.01 * n as f64))
        .collect()
}

/// A one-track Tracker export of `body` under `header` (the column names).
fn export_with(header: &str, body: &str) -> Vec<u8> {
    format!("\tmass A\t\r\n{header}\r\n{body}").into_bytes()
}

fn export(body: &str) -> Vec<u8> {
    export_with("t\ty\t", body)
}

/// Ten rows with row `index` replaced.
fn with_row(index: usize, row: &str) -> Vec<u8> {
    let mut lines: Vec<String> = rows(10).lines().map(str::to_string).collect();
    lines[index] = row.to_string();
    export(&(lines.join("\r\n") + "\r\n"))
}

/// A simulation request with `change` applied.
fn simulation(change: impl FnOnce(&mut Value)) -> Value {
    let mut body = harmonic_request();
    change(&mut body);
    body
}

fn excitation(excitation: Value) -> Value {
    simulation(|b| b["excitation"] = excitation)
}

fn sweep(vary: Value) -> Value {
    json!({
        "base": {
            "params": table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 1, "sample_rate_hz": 100
        },
        "vary": vary
    })
}

fn fit(experiment: &str, change: impl FnOnce(&mut Value)) -> Value {
    let mut body = json!({
        "experiment": experiment,
        "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
        "free": ["k_s", "c_s", "offset", "t0", "z0"]
    });
    change(&mut body);
    body
}

fn json_text(text: &str) -> Case {
    raw(
        Method::POST,
        "/api/v1/simulations",
        Some("application/json"),
        text,
    )
}

/// A track in cm given without its unit: `y` runs from 37 to 55.
fn centimetres() -> Vec<u8> {
    let body: String = (0..40)
        .map(|n| format!("{:.3}\t{:.2}\r\n", n as f64 / 60.0, 55.0 - 0.45 * n as f64))
        .collect();
    export(&body)
}

/// A track no length unit fits: `y` in the tens of thousands.
fn far_off() -> Vec<u8> {
    let body: String = (0..40)
        .map(|n| format!("{:.3}\t{}\r\n", n as f64 / 60.0, 50_000 + 100 * n))
        .collect();
    export(&body)
}

/// Every case of a personal server.
fn cases(sim: &str, job: &str, exp: &str) -> Vec<Case> {
    let many_columns = export_with(
        &(0..70)
            .map(|i| if i == 0 { "t".into() } else { format!("y{i}") })
            .collect::<Vec<_>>()
            .join("\t"),
        &rows(10),
    );
    let two_tracks = String::from_utf8(fixture("export_multi_comma.csv"))
        .expect("text")
        .replace(",sprung,,unsprung,", ",left,,right,");
    let mut cases = vec![
        // Field checks and the run's metadata.
        post(
            "/api/v1/simulations",
            &simulation(|b| b["duration_s"] = json!(-1)),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["params"]["c_s"] = json!(-1)),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["params"]["m_s"] = json!(1e7)),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "cam", "rpm": 60, "lift_m": 0.01, "lobes": 0})),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["name"] = json!("")),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["notes"] = json!("n".repeat(20_001))),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| {
                b["tags"] = (0..40).map(|i| (format!("k{i}"), json!("v"))).collect();
            }),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["tags"] = json!({"a:b": "c"})),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["tags"] = json!({"a": "v".repeat(500)})),
        ),
        // The JSON parser's words about the shape.
        post("/api/v1/simulations", &json!({})),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["bogus"] = json!(1)),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "none", "x": 1})),
        ),
        post(
            "/api/v1/sweeps",
            &json!({"base": sweep(json!({}))["base"], "vary": {"k_s": [100]}, "metrics": ["bogus"]}),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "release", "displacement_m": 0.05, "lift": "x"})),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["params"]["k_s"] = json!("200")),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["params"] = json!([1, 2])),
        ),
        post("/api/v1/simulations", &simulation(|b| b["name"] = json!(5))),
        post(
            "/api/v1/simulations",
            &simulation(|b| b["params"]["k_s"] = json!(true)),
        ),
        post("/api/v1/simulations", &simulation(|b| b["tags"] = json!(5))),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "cam", "rpm": 60, "lift_m": 0.01, "lobes": -1})),
        ),
        post("/api/v1/modal", &json!({"params": table1(), "points": -1})),
        // Bodies that are not JSON.
        json_text("{"),
        json_text(""),
        json_text("x"),
        json_text(&format!("{} x", harmonic_request())),
        json_text("{\"name\": \"x\" \"notes\": \"y\"}"),
        json_text("{\"name\": \"x\",}"),
        json_text("{a: 1}"),
        json_text("{\"name\" 1}"),
        json_text("{\"duration_s\": 1e400}"),
        json_text("{\"name\": \"\u{1}\"}"),
        // Simulations and their excitations.
        post(
            "/api/v1/simulations",
            &simulation(|b| {
                b["duration_s"] = json!(1e6);
                b["sample_rate_hz"] = json!(1e4);
            }),
        ),
        post(
            "/api/v1/simulations",
            &simulation(|b| {
                b["excitation"] = json!({"kind": "release", "displacement_m": 0.05});
                b["initial"] = json!({"z_s": 0.01});
            }),
        ),
        post("/api/v1/simulations", &excitation(json!({"kind": "none"}))),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 600})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "release", "displacement_m": 0.05, "from_height_m": 0.5})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "release", "from_height_m": 0.5})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "release", "rest_height_m": 0.37})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "release"})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "profile", "t_s": [0, 1, 2], "z_r_m": [0, 0]})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "profile", "t_s": [0], "z_r_m": [0]})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "profile", "t_s": [0, 0], "z_r_m": [0, 0]})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "profile", "t_s": [0, 1], "z_r_m": [0, 50]})),
        ),
        post("/api/v1/simulations", &excitation(json!(5))),
        post("/api/v1/simulations", &excitation(json!({"kind": 5}))),
        post(
            "/api/v1/simulations",
            &excitation(json!({"amplitude_m": 0.01})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "wobble"})),
        ),
        post(
            "/api/v1/simulations",
            &excitation(json!({"kind": "release", "displacement_m": 0.05, "lift": "bench"})),
        ),
        // Uploads the parser refuses.
        upload("", Vec::new()),
        upload("", b"\tmass A\t\t\r\nt\tx\ty\t\r\n".to_vec()),
        upload("", export("0.000\t\r\n0.017\t\r\n0.033\t\r\n")),
        upload("", b"\xff\xfe\x00\xd8".to_vec()),
        upload("", b"0.000\t0.5\r\n0.017\t0.4\r\n".to_vec()),
        upload("", fixture("ambiguous_comma_comma.csv")),
        upload("", with_row(4, "0.067\tabc")),
        upload("", with_row(4, "0.067\tNaN")),
        upload("", with_row(4, "0.067\t5e9")),
        upload("", with_row(4, "0.033\t0.3")),
        upload("", export(&rows(3))),
        upload("", many_columns),
        upload("", with_row(4, "0.067\t0.3\t7\t8")),
        upload("", b"\tmass A\t\r\nx\ty\t\r\n0.0\t0.5\r\n".to_vec()),
        upload("", b"\tmass A\t\r\n".to_vec()),
        upload("", export_with("t\tx\t", &rows(10))),
        upload("sprung=roda", fixture("sample_tracker_tab.txt")),
        upload("", two_tracks.into_bytes()),
        upload("", export_with("t (s)\ty (in)\t", &rows(10))),
        upload("", centimetres()),
        upload("", far_off()),
        upload("rpm=60&test=free", fixture("sample_tracker_tab.txt")),
        upload(
            "sprung=mass+A&unsprung=MASS_A",
            fixture("sample_tracker_tab.txt"),
        ),
        upload("tracks=x", fixture("sample_tracker_tab.txt")),
        upload("copy=maybe", fixture("sample_tracker_tab.txt")),
        upload("force=maybe", fixture("sample_tracker_tab.txt")),
        upload("tag=group", fixture("sample_tracker_tab.txt")),
        form(&[("name", "no file")], None),
        form(
            &[("metadata", "[1]")],
            Some(fixture("sample_tracker_tab.txt")),
        ),
        raw(
            Method::POST,
            "/api/v1/experiments",
            Some("application/json"),
            "{}",
        ),
        // Fits, sweeps, design.
        post("/api/v1/fits", &fit("nope", |_| {})),
        post("/api/v1/fits", &fit(sim, |_| {})),
        post("/api/v1/fits", &fit(exp, |b| b["free"] = json!([]))),
        post(
            "/api/v1/fits",
            &fit(exp, |b| b["free"] = json!(["k_s", "k_s"])),
        ),
        post(
            "/api/v1/fits",
            &fit(exp, |b| b["channels"] = json!(["x", "z_s"])),
        ),
        post(
            "/api/v1/fits",
            &fit(exp, |b| b["bounds"] = json!({"m_s": [1, 2]})),
        ),
        post(
            "/api/v1/fits",
            &fit(exp, |b| b["bounds"] = json!({"k_s": [300, 100]})),
        ),
        post("/api/v1/sweeps", &sweep(json!({}))),
        post("/api/v1/sweeps", &sweep(json!({"bogus": [1]}))),
        post(
            "/api/v1/sweeps",
            &sweep(json!({
                "k_s": {"from": 100, "to": 1000, "steps": 1000},
                "c_s": {"from": 1, "to": 40, "steps": 1000}
            })),
        ),
        post(
            "/api/v1/sweeps",
            &json!({"base": sweep(json!({}))["base"], "vary": {"k_s": [100]}, "metrics": []}),
        ),
        post(
            "/api/v1/design",
            &json!({"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 1, "target_zeta": 2}),
        ),
        post(
            "/api/v1/design",
            &json!({"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 40, "target_zeta": 0.3}),
        ),
        // Query parameters.
        get("/api/v1/runs?limit=0"),
        get(format!("/api/v1/runs/{sim}/spectrum?points=1")),
        post("/api/v1/simulations?wait=1000", &harmonic_request()),
        get(format!("/api/v1/runs/{sim}/plot.svg?width=1")),
        get("/api/v1/runs?format=xml"),
        get("/api/v1/runs?format=csv&decimal=foo"),
        get("/api/v1/runs?kind=other"),
        get("/api/v1/runs?order=random"),
        get("/api/v1/runs?tag=group"),
        get("/api/v1/runs?param=mass:1:2"),
        get(format!(
            "/api/v1/runs?{}",
            (0..40)
                .map(|i| format!("tag=k{i}:v"))
                .collect::<Vec<_>>()
                .join("&")
        )),
        get("/api/v1/runs?cursor=nope"),
        get("/api/v1/runs?colour=red"),
        get("/api/v1/aggregates?colour=red"),
        get(format!("/api/v1/runs/{sim}/samples?format=xml")),
        post("/api/v1/simulations?wait=soon", &harmonic_request()),
        get(format!("/api/v1/runs/{sim}/samples?channels=t,nope")),
        get(format!("/api/v1/runs/{sim}/samples?t_from=nan")),
        get(format!("/api/v1/runs/{sim}/samples?t_from=2&t_to=1")),
        get(format!("/api/v1/runs/{sim}/samples?max_points=3")),
        get(format!("/api/v1/runs/{sim}/spectrum?channel=nope")),
        get(format!("/api/v1/compare?runs={sim},{exp}&channel=nope")),
        get("/api/v1/compare"),
        get(format!("/api/v1/compare?runs={sim}")),
        get(format!("/api/v1/compare?runs={sim},{exp}&reference=other")),
        get(format!("/api/v1/aggregates?runs={sim}&tag=group:3")),
        get("/api/v1/aggregates"),
        get("/api/v1/aggregates?tag=nobody:here"),
        // What does not exist.
        get("/api/v1/runs/nope"),
        get(format!("/api/v1/runs/{sim}/original")),
        get("/api/v1/jobs/nope"),
        get("/api/v1/fits/nope"),
        get("/api/v1/sweeps/nope"),
        get("/api/v1/nope"),
        raw(Method::PUT, "/api/v1/runs", None, ""),
        // Media types and conflicts.
        raw(
            Method::POST,
            "/api/v1/simulations",
            Some("text/plain"),
            "{}",
        ),
        raw(Method::POST, "/api/v1/simulations", None, "{}"),
        delete(job),
    ];
    // Every kind of file uploaded by mistake.
    for magic in [
        &b"\x1f\x8b\x08\x00"[..],
        b"PK\x03\x04\x14\x00",
        b"PK\x05\x06\x00\x00",
        b"\x89PNG\r\n",
        b"%PDF-1.4",
        b"\xff\xd8\xff\xe0",
        b"\xd0\xcf\x11\xe0\xa1\xb1",
        b"7z\xbc\xaf\x27\x1c",
        b"Rar!\x1a\x07",
        b"t\0y\0",
        b"t\ty\x01\r\n",
    ] {
        cases.push(upload("", magic.to_vec()));
    }
    cases
}

/// Checks every case against a personal server, adding the English messages.
pub async fn check(report: &mut Report) {
    let app = spawn_app().await;
    let (status, run) = app
        .post_json("/api/v1/simulations?wait=60", &harmonic_request())
        .await;
    assert_eq!(status, 201, "{run}");
    let sim = run["id"].as_str().expect("run id").to_string();
    let job = run["links"]["job"].as_str().expect("job link").to_string();
    let uploaded = app
        .post_raw(
            "/api/v1/experiments",
            "",
            "text/plain",
            &fixture("sample_tracker_tab.txt"),
        )
        .await;
    assert_eq!(uploaded.status, 201, "{}", uploaded.body);
    let exp = uploaded.body["id"].as_str().expect("run id").to_string();
    check_cases(&app, &cases(&sim, &job, &exp), report).await;
    // A host name the server was not started with (DNS rebinding).
    let misdirected = get("/api/v1/runs").header("host", "lab.evil.example");
    // A form another site's page posts to the student's own server.
    let cross_site =
        upload("", fixture("sample_tracker_tab.txt")).header("origin", "http://evil.example");
    // An Idempotency-Key that is no key, and one sent again with another request.
    let keyed = app
        .client
        .post(app.url("/api/v1/simulations"))
        .header("idempotency-key", "first-submission")
        .json(&harmonic_request())
        .send()
        .await
        .expect("post");
    assert_eq!(keyed.status().as_u16(), 202);
    let bad_key = post("/api/v1/simulations", &harmonic_request()).header("idempotency-key", "a b");
    let reused = post(
        "/api/v1/simulations",
        &simulation(|b| b["duration_s"] = json!(3)),
    )
    .header("idempotency-key", "first-submission");
    check_cases(&app, &[misdirected, cross_site, bad_key, reused], report).await;
    // 500 001 samples of every channel: more values than one answer may hold.
    let mut long = harmonic_request();
    long["duration_s"] = serde_json::json!(50);
    long["sample_rate_hz"] = serde_json::json!(10_000);
    let run = app.submit_and_follow("/api/v1/simulations", &long).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let path = format!("/api/v1/runs/{}/samples", run["id"].as_str().unwrap());
    check_cases(&app, &[get(path)], report).await;
}
