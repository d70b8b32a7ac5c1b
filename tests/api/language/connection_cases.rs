//! The refusals the connection guard writes before any handler runs, sent byte by byte
//! over TCP with the language in the head: a head that stops arriving, one too large,
//! one with too many fields, one hyper cannot parse, and a request line too long.

use super::case::Problem;
use super::catalogue::Report;
use crate::connections::{Raw, send};
use crate::helpers::spawn_app_with;
use std::time::Duration;

/// The problem of a raw answer, as the catalogue's report reads one.
fn problem(raw: &Raw) -> Problem {
    let header = |name: &str| raw.header(name).unwrap_or("").to_string();
    Problem {
        status: raw.status,
        content_type: header("content-type"),
        language: header("content-language"),
        vary: header("vary"),
        body: serde_json::from_str(&raw.body).unwrap_or_else(|_| raw.body.clone().into()),
    }
}

/// A request head of `fields` after its `Accept-Language` field, and what ends it.
fn head(language: &str, fields: &str, end: &str) -> Vec<u8> {
    format!(
        "GET /healthz HTTP/1.1\r\nhost: localhost\r\naccept-language: {language}\r\n{fields}{end}"
    )
    .into_bytes()
}

/// Checks each refusal in both languages.
pub async fn check(report: &mut Report) {
    let app = spawn_app_with(|c| c.connections.header_timeout = Duration::from_secs(1)).await;
    let many: String = (0..150).map(|i| format!("x-h{i}: 1\r\n")).collect();
    let big = format!("x-big: {}\r\n", "b".repeat(80_000));
    let cases: [(&str, &str, &str); 4] = [
        ("a head that stops arriving", "x-slow: ", ""),
        ("a head too large", &big, "\r\n"),
        ("too many fields", &many, "\r\n"),
        ("a field hyper cannot parse", "no colon here\r\n", "\r\n"),
    ];
    for (what, fields, end) in cases {
        let en = problem(&send(&app, &head("en", fields, end)).await);
        let pt = problem(&send(&app, &head("pt-BR", fields, end)).await);
        report.compare(what, &en, &pt);
    }
    // A request line of 100 kB: refused once the fields after it have arrived.
    let long_line = |language: &str| {
        format!(
            "GET /api/v1/runs?name={} HTTP/1.1\r\nhost: localhost\r\naccept-language: {language}\r\n\r\n",
            "a".repeat(100_000)
        )
        .into_bytes()
    };
    let en = problem(&send(&app, &long_line("en")).await);
    let pt = problem(&send(&app, &long_line("pt-BR")).await);
    report.compare("a request line too long", &en, &pt);
    app.stop().await;
}
