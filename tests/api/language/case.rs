//! One request of the catalogue's battery, sent once per language, and the problem
//! documents it is answered with.

use crate::helpers::TestApp;
use reqwest::Method;
use reqwest::multipart::{Form, Part};
use serde_json::Value;

/// What a case sends as its body.
#[derive(Debug, Clone)]
pub enum Body {
    Empty,
    /// Bytes declared as a media type (`None`: no `Content-Type`).
    Bytes(Option<String>, Vec<u8>),
    /// A multipart form of text fields, with the file part if any.
    Form(Vec<(String, String)>, Option<Vec<u8>>),
}

/// A request expected to be refused with a problem document.
#[derive(Debug, Clone)]
pub struct Case {
    pub method: Method,
    pub path: String,
    pub headers: Vec<(String, String)>,
    pub body: Body,
}

pub fn get(path: impl Into<String>) -> Case {
    Case {
        method: Method::GET,
        path: path.into(),
        headers: Vec::new(),
        body: Body::Empty,
    }
}

pub fn delete(path: impl Into<String>) -> Case {
    Case {
        method: Method::DELETE,
        ..get(path)
    }
}

pub fn post(path: impl Into<String>, body: &Value) -> Case {
    raw(
        Method::POST,
        path,
        Some("application/json"),
        body.to_string().into_bytes(),
    )
}

pub fn raw(
    method: Method,
    path: impl Into<String>,
    content_type: Option<&str>,
    bytes: impl Into<Vec<u8>>,
) -> Case {
    Case {
        method,
        body: Body::Bytes(content_type.map(str::to_string), bytes.into()),
        ..get(path)
    }
}

/// An upload of `bytes` as a `text/plain` body, with a query.
pub fn upload(query: &str, bytes: impl Into<Vec<u8>>) -> Case {
    let path = if query.is_empty() {
        "/api/v1/experiments".to_string()
    } else {
        format!("/api/v1/experiments?{query}")
    };
    raw(Method::POST, path, Some("text/plain"), bytes)
}

/// A multipart upload of the fields and the file, if any.
pub fn form(fields: &[(&str, &str)], file: Option<Vec<u8>>) -> Case {
    Case {
        method: Method::POST,
        body: Body::Form(
            fields
                .iter()
                .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
                .collect(),
            file,
        ),
        ..get("/api/v1/experiments")
    }
}

impl Case {
    pub fn header(mut self, name: &str, value: &str) -> Self {
        self.headers.push((name.to_string(), value.to_string()));
        self
    }

    /// With `Authorization: value`.
    pub fn auth(self, value: &str) -> Self {
        self.header("authorization", value)
    }

    /// The answer to the case sent with `Accept-Language: language`.
    pub async fn send(&self, app: &TestApp, language: &str) -> Problem {
        let mut request = app
            .client
            .request(self.method.clone(), app.url(&self.path))
            .header("accept-language", language);
        for (name, value) in &self.headers {
            request = request.header(name, value);
        }
        request = match &self.body {
            Body::Empty => request,
            Body::Bytes(content_type, bytes) => {
                let request = request.body(bytes.clone());
                match content_type {
                    Some(ct) => request.header("content-type", ct),
                    None => request,
                }
            }
            Body::Form(fields, file) => {
                let mut form = Form::new();
                for (name, value) in fields {
                    form = form.text(name.clone(), value.clone());
                }
                if let Some(bytes) = file {
                    form = form.part(
                        "file",
                        Part::bytes(bytes.clone())
                            .file_name("track.txt")
                            .mime_str("text/plain")
                            .expect("a media type"),
                    );
                }
                request.multipart(form)
            }
        };
        let response = request.send().await.expect("the server answers");
        let header = |name: &str| {
            response
                .headers()
                .get_all(name)
                .iter()
                .map(|v| v.to_str().expect("ascii").to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let (content_type, language, vary) = (
            header("content-type"),
            header("content-language"),
            header("vary"),
        );
        let status = response.status().as_u16();
        let text = response.text().await.expect("a body");
        let body = serde_json::from_str(&text).unwrap_or(Value::String(text));
        Problem {
            status,
            content_type,
            language,
            vary,
            body,
        }
    }
}

/// A problem document and the headers about it.
#[derive(Debug)]
pub struct Problem {
    pub status: u16,
    pub content_type: String,
    pub language: String,
    pub vary: String,
    pub body: Value,
}

impl Problem {
    pub fn detail(&self) -> &str {
        self.body["detail"].as_str().unwrap_or("")
    }

    /// The `detail` of each entry of `errors`.
    pub fn field_details(&self) -> Vec<&str> {
        self.body["errors"]
            .as_array()
            .map(|e| e.iter().filter_map(|f| f["detail"].as_str()).collect())
            .unwrap_or_default()
    }

    /// The messages the server wrote: those of `errors` where there are some (the detail
    /// then sums them up), otherwise the detail.
    pub fn messages(&self) -> Vec<String> {
        let fields = self.field_details();
        if fields.is_empty() {
            vec![self.detail().to_string()]
        } else {
            fields.into_iter().map(str::to_string).collect()
        }
    }

    /// The members that are the same in every language: all but the details.
    pub fn invariant(&self) -> Value {
        let mut body = self.body.clone();
        if let Some(map) = body.as_object_mut() {
            map.remove("detail");
            if let Some(Value::Array(errors)) = map.get_mut("errors") {
                for e in errors {
                    if let Some(e) = e.as_object_mut() {
                        e.remove("detail");
                    }
                }
            }
        }
        body
    }
}
