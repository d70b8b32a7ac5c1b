//! The connection level, spoken to byte by byte over TCP: the `Host` check, the head
//! limits and timeouts, the connection cap, and the problem documents of every refusal
//! the server makes before a handler runs.

use crate::helpers::{TestApp, spawn_app, spawn_app_with};
use quartercar::api::hosts::AllowedHosts;
use serde_json::Value;
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// Far beyond any answer of the suite: waiting this long means the server never answers.
const PATIENCE: Duration = Duration::from_secs(120);

/// A raw answer: the status, the head's lines and the body.
pub struct Raw {
    pub status: u16,
    head: String,
    pub body: String,
}

impl Raw {
    /// The value of the header field `name` (lower case), if the head has it.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.head.split("\r\n").find_map(|line| {
            let (field, value) = line.split_once(':')?;
            field.eq_ignore_ascii_case(name).then(|| value.trim())
        })
    }

    fn problem(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| {
            panic!("not a problem document ({e}): {}\n{}", self.head, self.body)
        })
    }

    /// Asserts a problem document of `status` and `code`, and returns it.
    fn assert_problem(&self, status: u16, code: &str) -> Value {
        assert_eq!(self.status, status, "{}\n{}", self.head, self.body);
        assert_eq!(
            self.header("content-type"),
            Some("application/problem+json"),
            "{}",
            self.head
        );
        let doc = self.problem();
        assert_eq!(doc["code"], code, "{doc}");
        assert_eq!(doc["status"], status, "{doc}");
        doc
    }
}

fn addr(app: &TestApp) -> String {
    app.base.trim_start_matches("http://").to_string()
}

/// Reads one whole answer (to the end of the connection, which every refusal closes, or
/// of its `Content-Length`).
async fn read_answer(stream: &mut TcpStream) -> Raw {
    let mut bytes = Vec::new();
    let mut chunk = [0u8; 8192];
    let deadline = Instant::now() + PATIENCE;
    loop {
        if let Some(raw) = parse(&bytes) {
            return raw;
        }
        let left = deadline.saturating_duration_since(Instant::now());
        match tokio::time::timeout(left, stream.read(&mut chunk)).await {
            Ok(Ok(0)) | Ok(Err(_)) => break,
            Ok(Ok(n)) => bytes.extend_from_slice(&chunk[..n]),
            Err(_) => panic!("no answer within {PATIENCE:?}"),
        }
    }
    parse(&bytes).unwrap_or_else(|| {
        panic!(
            "the connection closed without a whole answer: {:?}",
            String::from_utf8_lossy(&bytes)
        )
    })
}

/// An answer in `bytes` once complete.
fn parse(bytes: &[u8]) -> Option<Raw> {
    let text = String::from_utf8_lossy(bytes);
    let (head, body) = text.split_once("\r\n\r\n")?;
    let status = head.get(9..12)?.parse().ok()?;
    let length: usize = head.lines().find_map(|l| {
        l.to_ascii_lowercase()
            .strip_prefix("content-length: ")?
            .trim()
            .parse()
            .ok()
    })?;
    (body.len() >= length).then(|| Raw {
        status,
        head: format!("{head}\r\n"),
        body: body[..length].to_string(),
    })
}

/// Sends `request` on a new connection and reads the answer.
pub async fn send(app: &TestApp, request: &[u8]) -> Raw {
    let mut stream = TcpStream::connect(addr(app)).await.unwrap();
    // A refused request may be cut short by the server: the rest need not be sent.
    let _ = stream.write_all(request).await;
    read_answer(&mut stream).await
}

async fn get_with_host(app: &TestApp, host: &str) -> Raw {
    let request = format!("GET /healthz HTTP/1.1\r\nhost: {host}\r\nconnection: close\r\n\r\n");
    send(app, request.as_bytes()).await
}

#[tokio::test]
async fn a_request_naming_another_host_is_421_naming_the_flag() {
    let app = spawn_app().await;
    let port = addr(&app).rsplit_once(':').unwrap().1.to_string();
    for host in [
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        "LOCALHOST".to_string(),
        "[::1]:8080".to_string(),
        "192.168.1.20:8080".to_string(),
    ] {
        assert_eq!(get_with_host(&app, &host).await.status, 200, "{host}");
    }
    for host in [
        "evil.example",
        &format!("evil.example:{port}"),
        "127.0.0.1.evil.example",
    ] {
        let doc = get_with_host(&app, host)
            .await
            .assert_problem(421, "unknown_host");
        assert!(
            doc["detail"].as_str().unwrap().contains("--allowed-hosts"),
            "{doc}"
        );
    }
    // Pages, documents and unknown routes alike.
    let page = "GET /login HTTP/1.1\r\nhost: evil.example\r\nconnection: close\r\n\r\n";
    send(&app, page.as_bytes())
        .await
        .assert_problem(421, "unknown_host");
    app.stop().await;
}

#[tokio::test]
async fn names_given_to_allowed_hosts_are_answered() {
    let app = spawn_app_with(|c| {
        c.allowed_hosts = AllowedHosts::new(&["lab-server,Quartercar.Example.edu"]).unwrap();
    })
    .await;
    for host in [
        "lab-server:8080",
        "quartercar.example.edu",
        "localhost",
        "127.0.0.1",
    ] {
        assert_eq!(get_with_host(&app, host).await.status, 200, "{host}");
    }
    get_with_host(&app, "evil.example")
        .await
        .assert_problem(421, "unknown_host");
    app.stop().await;
}

#[tokio::test]
async fn a_100_kb_uri_and_oversized_headers_are_problems() {
    let app = spawn_app().await;
    for length in [20_000, 100_000] {
        let request = format!(
            "GET /api/v1/runs?name={} HTTP/1.1\r\nhost: localhost\r\n\r\n",
            "a".repeat(length)
        );
        send(&app, request.as_bytes())
            .await
            .assert_problem(414, "uri_too_long");
    }
    let big = format!(
        "GET /healthz HTTP/1.1\r\nhost: localhost\r\nx-big: {}\r\n\r\n",
        "b".repeat(80_000)
    );
    send(&app, big.as_bytes())
        .await
        .assert_problem(431, "headers_too_large");
    let many: String = (0..150).map(|i| format!("x-h{i}: 1\r\n")).collect();
    let request = format!("GET /healthz HTTP/1.1\r\nhost: localhost\r\n{many}\r\n");
    send(&app, request.as_bytes())
        .await
        .assert_problem(431, "headers_too_large");
    // Within the limits, the same kind of request is answered.
    let fine = format!(
        "GET /healthz HTTP/1.1\r\nhost: localhost\r\nx-big: {}\r\nconnection: close\r\n\r\n",
        "b".repeat(8_000)
    );
    assert_eq!(send(&app, fine.as_bytes()).await.status, 200);
    app.stop().await;
}

#[tokio::test]
async fn malformed_heads_unknown_routes_and_methods_are_problems() {
    let app = spawn_app().await;
    for malformed in [
        &b"GET /healthz HTTP/1.1\r\nhost: localhost\r\nno colon here\r\n\r\n"[..],
        b"GET /heal thz HTTP/1.1\r\nhost: localhost\r\n\r\n",
        b"GET /healthz HTTP/7.3\r\nhost: localhost\r\n\r\n",
    ] {
        send(&app, malformed)
            .await
            .assert_problem(400, "bad_request");
    }
    let unknown = b"GET /no/such/page HTTP/1.1\r\nhost: localhost\r\nconnection: close\r\n\r\n";
    send(&app, unknown).await.assert_problem(404, "not_found");
    let method = b"PATCH /healthz HTTP/1.1\r\nhost: localhost\r\nconnection: close\r\n\r\n";
    send(&app, method)
        .await
        .assert_problem(405, "method_not_allowed");
    app.stop().await;
}

#[tokio::test]
async fn a_head_or_body_that_stops_arriving_is_408_and_idle_connections_close() {
    let second = Duration::from_secs(1);
    let app = spawn_app_with(|c| {
        c.connections.header_timeout = second;
        c.connections.body_timeout = second;
        c.connections.idle_timeout = second;
    })
    .await;
    let started = Instant::now();
    let doc = send(&app, b"GET /healthz HTTP/1.1\r\nhost: local")
        .await
        .assert_problem(408, "header_timeout");
    assert!(started.elapsed() >= second, "{doc}");
    let body = "POST /api/v1/modal HTTP/1.1\r\nhost: localhost\r\n\
                content-type: application/json\r\ncontent-length: 100\r\n\r\n{\"params\":";
    send(&app, body.as_bytes())
        .await
        .assert_problem(408, "body_timeout");
    // An idle connection, new or kept alive after an answer, is closed without a word.
    for request in [
        &b""[..],
        b"GET /healthz HTTP/1.1\r\nhost: localhost\r\n\r\n",
    ] {
        let mut stream = TcpStream::connect(addr(&app)).await.unwrap();
        stream.write_all(request).await.unwrap();
        if !request.is_empty() {
            assert_eq!(read_answer(&mut stream).await.status, 200);
        }
        let mut rest = Vec::new();
        let closed = tokio::time::timeout(PATIENCE, stream.read_to_end(&mut rest)).await;
        assert!(matches!(closed, Ok(Ok(0))), "{closed:?} {rest:?}");
    }
    app.stop().await;
}

#[tokio::test]
async fn clients_beyond_the_connection_cap_wait_for_a_free_slot() {
    let app = spawn_app_with(|c| c.connections.max_connections = 2).await;
    let mut held = Vec::new();
    for _ in 0..2 {
        let mut stream = TcpStream::connect(addr(&app)).await.unwrap();
        stream
            .write_all(b"GET /healthz HTTP/1.1\r\nhost: localhost\r\n\r\n")
            .await
            .unwrap();
        assert_eq!(read_answer(&mut stream).await.status, 200);
        held.push(stream);
    }
    let third = tokio::spawn({
        let addr = addr(&app);
        async move {
            let mut stream = TcpStream::connect(addr).await.unwrap();
            stream
                .write_all(b"GET /healthz HTTP/1.1\r\nhost: localhost\r\nconnection: close\r\n\r\n")
                .await
                .unwrap();
            read_answer(&mut stream).await.status
        }
    });
    // Not answered while both slots are taken (a slow machine only makes this wait
    // longer)...
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert!(!third.is_finished(), "a third connection was served");
    // ... and answered once one is free.
    held.pop();
    assert_eq!(third.await.unwrap(), 200);
    app.stop().await;
}
