//! Requests of the upload tests: raw and multipart uploads answered with status, headers
//! and body, and the Tracker fixtures.

use crate::helpers::TestApp;
use reqwest::multipart::{Form, Part};
use serde_json::Value;

/// Bytes of a file in `tests/fixtures/tracker`.
pub fn tracker_fixture(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/tests/fixtures/tracker/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A status, the headers and the body (JSON when it parses, else a string).
pub struct Reply {
    pub status: u16,
    pub headers: reqwest::header::HeaderMap,
    pub body: Value,
    pub bytes: Vec<u8>,
}

async fn reply(response: reqwest::Response) -> Reply {
    let status = response.status().as_u16();
    let headers = response.headers().clone();
    let bytes = response.bytes().await.expect("a body").to_vec();
    let body = serde_json::from_slice(&bytes)
        .unwrap_or_else(|_| Value::String(String::from_utf8_lossy(&bytes).into_owned()));
    Reply {
        status,
        headers,
        body,
        bytes,
    }
}

fn with_query(app: &TestApp, path: &str, query: &str) -> String {
    if query.is_empty() {
        app.url(path)
    } else {
        format!("{}?{query}", app.url(path))
    }
}

/// `POST path?query` with a raw body of `content_type`.
pub async fn raw(
    app: &TestApp,
    path: &str,
    query: &str,
    content_type: &str,
    bytes: &[u8],
) -> Reply {
    let request = app
        .client
        .post(with_query(app, path, query))
        .header("content-type", content_type)
        .body(bytes.to_vec());
    reply(request.send().await.expect("the server answers")).await
}

/// `POST path?query` as multipart: part `file` named `filename` with the media type
/// `media_type` (none when `None`), then the text `fields`.
pub async fn multipart(
    app: &TestApp,
    path: &str,
    query: &str,
    (filename, media_type, bytes): (&str, Option<&str>, &[u8]),
    fields: &[(&str, &str)],
) -> Reply {
    let mut part = Part::bytes(bytes.to_vec()).file_name(filename.to_string());
    if let Some(media_type) = media_type {
        part = part.mime_str(media_type).expect("a media type");
    }
    let mut form = Form::new().part("file", part);
    for (name, value) in fields {
        form = form.text((*name).to_string(), (*value).to_string());
    }
    let request = app
        .client
        .post(with_query(app, path, query))
        .multipart(form);
    reply(request.send().await.expect("the server answers")).await
}

/// `GET path`.
pub async fn fetch(app: &TestApp, path: &str) -> Reply {
    reply(app.get(path).await).await
}
