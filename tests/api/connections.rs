//! The connection level, spoken to byte by byte over TCP: the `Host` check.

use crate::helpers::{TestApp, spawn_app, spawn_app_with};
use quartercar::api::hosts::AllowedHosts;
use serde_json::Value;
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// Far beyond any answer of the suite: waiting this long means the server never answers.
const PATIENCE: Duration = Duration::from_secs(120);

/// A raw answer: the status, the head's lines (lower case) and the body.
struct Raw {
    status: u16,
    head: String,
    body: String,
}

impl Raw {
    fn problem(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| {
            panic!("not a problem document ({e}): {}\n{}", self.head, self.body)
        })
    }

    /// Asserts a problem document of `status` and `code`, and returns it.
    fn assert_problem(&self, status: u16, code: &str) -> Value {
        assert_eq!(self.status, status, "{}\n{}", self.head, self.body);
        assert!(
            self.head
                .contains("\r\ncontent-type: application/problem+json"),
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
    let head = head.to_ascii_lowercase();
    let status = head.get(9..12)?.parse().ok()?;
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length: "))
        .and_then(|v| v.trim().parse().ok())?;
    (body.len() >= length).then(|| Raw {
        status,
        head: format!("{head}\r\n"),
        body: body[..length].to_string(),
    })
}

/// Sends `request` on a new connection and reads the answer.
async fn send(app: &TestApp, request: &[u8]) -> Raw {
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
