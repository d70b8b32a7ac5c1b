//! What the experiments tests add to the shared test app (`tests/api/helpers.rs`): raw
//! and multipart uploads, answers with their headers, and the fixtures.

use reqwest::multipart::{Form, Part};
use serde_json::Value;

pub use crate::shared::{TestApp, spawn_app, spawn_app_with};

/// Bytes of a file in `tests/fixtures/tracker`.
pub fn fixture(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/tests/fixtures/tracker/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A status and a JSON body (problem documents included).
pub struct Answer {
    pub status: u16,
    pub headers: reqwest::header::HeaderMap,
    pub body: Value,
}

async fn answer(response: reqwest::Response) -> Answer {
    let status = response.status().as_u16();
    let headers = response.headers().clone();
    let text = response.text().await.expect("a body");
    let body = serde_json::from_str(&text).unwrap_or(Value::String(text));
    Answer {
        status,
        headers,
        body,
    }
}

/// Requests only these tests need, on the shared test app.
impl TestApp {
    /// `POST path?query` with a raw body of `content_type`.
    pub async fn post_raw(
        &self,
        path: &str,
        query: &str,
        content_type: &str,
        bytes: &[u8],
    ) -> Answer {
        let url = if query.is_empty() {
            self.url(path)
        } else {
            format!("{}?{query}", self.url(path))
        };
        answer(
            self.client
                .post(url)
                .header("content-type", content_type)
                .body(bytes.to_vec())
                .send()
                .await
                .expect("the server answers"),
        )
        .await
    }

    /// `POST path?query` as multipart: part `file` named `filename`, then `fields`.
    pub async fn post_multipart(
        &self,
        path: &str,
        query: &str,
        filename: &str,
        bytes: &[u8],
        fields: &[(&str, &str)],
    ) -> Answer {
        let mut form = Form::new().part(
            "file",
            Part::bytes(bytes.to_vec())
                .file_name(filename.to_string())
                .mime_str("text/plain")
                .expect("a media type"),
        );
        for (name, value) in fields {
            form = form.text((*name).to_string(), (*value).to_string());
        }
        let url = if query.is_empty() {
            self.url(path)
        } else {
            format!("{}?{query}", self.url(path))
        };
        answer(
            self.client
                .post(url)
                .multipart(form)
                .send()
                .await
                .expect("the server answers"),
        )
        .await
    }

    /// `GET path`, with the headers and the body as JSON (or as a string).
    pub async fn get_answer(&self, path: &str) -> Answer {
        answer(
            self.client
                .get(self.url(path))
                .send()
                .await
                .expect("the server answers"),
        )
        .await
    }

    pub async fn get_bytes(&self, path: &str) -> (u16, reqwest::header::HeaderMap, Vec<u8>) {
        let response = self
            .client
            .get(self.url(path))
            .send()
            .await
            .expect("the server answers");
        let status = response.status().as_u16();
        let headers = response.headers().clone();
        (
            status,
            headers,
            response.bytes().await.expect("a body").to_vec(),
        )
    }

    /// Every stored run (first page).
    pub async fn runs(&self) -> Vec<Value> {
        let a = self.get_answer("/api/v1/runs").await;
        assert_eq!(a.status, 200, "{}", a.body);
        a.body["runs"].as_array().cloned().unwrap_or_default()
    }
}

pub fn rel(value: f64, truth: f64) -> f64 {
    (value / truth - 1.0).abs()
}
