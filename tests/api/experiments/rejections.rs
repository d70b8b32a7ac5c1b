//! Every rejection of an upload: its status, its stable `code`, the line and column where
//! they apply, and that nothing was stored (the runs list stays empty).

use crate::helpers::{TestApp, fixture, spawn_app, spawn_app_with};
use serde_json::Value;

/// `count` formatted Tab rows at 60 fps.
fn rows(count: usize) -> String {
    (0..count)
        .map(|n| format!("{:.3}\t{:.3}\r\n", n as f64 / 60.0, 0.5 - 0.01 * n as f64))
        .collect()
}

fn export(body: &str) -> Vec<u8> {
    format!("\tmass A\t\r\nt\ty\t\r\n{body}").into_bytes()
}

fn with_row(index: usize, row: &str) -> Vec<u8> {
    let mut lines: Vec<String> = rows(10).lines().map(str::to_string).collect();
    lines[index] = row.to_string();
    export(&(lines.join("\r\n") + "\r\n"))
}

/// Line and column of a problem, 1-based, where they apply.
type At = (Option<u64>, Option<u64>);

async fn assert_rejected(app: &TestApp, bytes: &[u8], status: u16, code: &str, at: At) {
    let raw = app
        .post_raw("/api/v1/experiments", "", "text/plain", bytes)
        .await;
    let multipart = app
        .post_multipart("/api/v1/experiments", "", "bad.txt", bytes, &[])
        .await;
    for a in [raw, multipart] {
        assert_eq!(a.status, status, "{code}: {}", a.body);
        assert_eq!(a.body["code"], code, "{}", a.body);
        assert_eq!(a.headers["content-type"], "application/problem+json");
        assert_eq!(a.body["line"].as_u64(), at.0, "{code}: line");
        assert_eq!(a.body["column"].as_u64(), at.1, "{code}: column");
    }
    assert!(app.runs().await.is_empty(), "{code}: something was stored");
}

#[tokio::test]
async fn bad_files_are_refused_with_their_code_and_position_and_nothing_is_stored() {
    let app = spawn_app().await;
    let cases: Vec<(Vec<u8>, u16, &str, At)> = vec![
        (Vec::new(), 422, "empty_file", (None, None)),
        (
            b"\tmass A\t\t\r\nt\tx\ty\t\r\n".to_vec(),
            422,
            "no_data_rows",
            (None, None),
        ),
        (
            b"\x1f\x8b\x08\x00\x00\x00\x00\x00".to_vec(),
            415,
            "binary_content",
            (None, None),
        ),
        (
            b"PK\x03\x04\x14\x00\x00\x00".to_vec(),
            415,
            "binary_content",
            (None, None),
        ),
        (
            fixture("ambiguous_comma_comma.csv"),
            422,
            "ambiguous_delimiter",
            (Some(3), Some(2)),
        ),
        (
            with_row(4, "0.067\tabc"),
            422,
            "invalid_number",
            (Some(7), Some(2)),
        ),
        (
            with_row(4, "0.067\tNaN"),
            422,
            "non_finite_value",
            (Some(7), Some(2)),
        ),
        (
            with_row(4, "0.067\t1e400"),
            422,
            "non_finite_value",
            (Some(7), Some(2)),
        ),
        (
            with_row(4, "0.067\t5e9"),
            422,
            "value_out_of_range",
            (Some(7), Some(2)),
        ),
        (
            with_row(4, "0.033\t0.3"),
            422,
            "time_not_increasing",
            (Some(7), Some(1)),
        ),
        (export(&rows(3)), 422, "too_few_rows", (None, None)),
    ];
    for (bytes, status, code, at) in cases {
        assert_rejected(&app, &bytes, status, code, at).await;
    }
}

#[tokio::test]
async fn upload_limits_answer_413_and_are_configurable() {
    let app = spawn_app_with(|c| {
        c.max_upload_rows = 50;
        c.max_upload_bytes = 4_000;
    })
    .await;
    let many_rows = export(&rows(60));
    assert!(many_rows.len() < 4_000);
    assert_rejected(&app, &many_rows, 413, "too_many_rows", (Some(53), None)).await;
    // Over the file limit but within the body limit: the parser's `too_large`.
    let mut big = export(&rows(40));
    big.resize(5_000, b'\n');
    assert_rejected(&app, &big, 413, "too_large", (None, None)).await;
    // Far over: the body limit of the upload routes, as a problem document.
    let huge = vec![b'0'; 2 << 20];
    for a in [
        app.post_raw("/api/v1/experiments", "", "text/plain", &huge)
            .await,
        app.post_multipart("/api/v1/experiments", "", "huge.txt", &huge, &[])
            .await,
    ] {
        assert_eq!(a.status, 413, "{}", a.body);
        assert_eq!(a.body["code"], "payload_too_large");
        assert_eq!(a.headers["content-type"], "application/problem+json");
    }
    assert!(app.runs().await.is_empty());
}

#[tokio::test]
async fn a_wrong_content_type_is_415_and_bad_metadata_is_422_with_its_pointer() {
    let app = spawn_app().await;
    let good = fixture("sample_tracker_tab.txt");
    let json = app
        .post_raw("/api/v1/experiments", "", "application/json", b"{}")
        .await;
    assert_eq!(
        (json.status, &json.body["code"]),
        (415, &Value::from("unsupported_media_type"))
    );
    for (query, pointer) in [
        ("rpm=fast", "/rpm"),
        ("fps=-60", "/fps"),
        ("units=inch", "/units"),
        ("test=free&rpm=90", "/rpm"),
        ("k_s=-1&m_s=1&m_u=1&c_s=1&k_t=1", "/params/k_s"),
        ("sprung=mass+A&unsprung=MASS_A", "/tracks/unsprung"),
    ] {
        let a = app
            .post_raw("/api/v1/experiments", query, "text/plain", &good)
            .await;
        assert_eq!(a.status, 422, "{query}: {}", a.body);
        assert_eq!(a.body["code"], "invalid_parameters", "{query}");
        assert_eq!(a.body["pointer"], pointer, "{query}: {}", a.body);
    }
    let broken = app
        .post_multipart(
            "/api/v1/experiments",
            "",
            "a.txt",
            &good,
            &[("metadata", "{\"name\": ")],
        )
        .await;
    assert_eq!(
        (broken.status, &broken.body["code"]),
        (400, &Value::from("invalid_json"))
    );
    // A JSON form field that is not a JSON object names the field, not the file.
    for (query, parameter) in [
        ("tracks=x", "tracks"),
        ("params=%5B1%2C2%5D", "params"),
        ("tags=%7B", "tags"),
    ] {
        let a = app
            .post_raw("/api/v1/experiments", query, "text/plain", &good)
            .await;
        assert_eq!(a.status, 422, "{query}: {}", a.body);
        assert_eq!(a.body["code"], "invalid_parameters", "{query}");
        assert_eq!(a.body["parameter"], parameter, "{query}: {}", a.body);
    }
    let unknown_track = app
        .post_raw("/api/v1/experiments", "sprung=roda", "text/plain", &good)
        .await;
    assert_eq!(
        (unknown_track.status, &unknown_track.body["code"]),
        (422, &Value::from("unknown_track"))
    );
    let no_file = app
        .client
        .post(app.url("/api/v1/experiments"))
        .multipart(reqwest::multipart::Form::new().text("name", "x"))
        .send()
        .await
        .unwrap();
    assert_eq!(no_file.status().as_u16(), 422);
    assert!(app.runs().await.is_empty());
}
