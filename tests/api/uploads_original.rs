//! The original of an upload is served with the media type it was sent with, or one
//! inferred from its file name when the client sent none, and always with its file name.

use crate::helpers::{TestApp, fixture, spawn_app};
use reqwest::multipart::{Form, Part};
use serde_json::Value;

const TAB: &str = "sample_tracker_tab.txt";

/// Uploads `bytes` as the multipart part `file` named `filename`, with the part's media
/// type `sent` or none; the status and the stored run.
async fn upload_part(
    app: &TestApp,
    filename: &str,
    sent: Option<&str>,
    bytes: &[u8],
) -> (u16, Value) {
    let mut part = Part::bytes(bytes.to_vec()).file_name(filename.to_string());
    if let Some(media_type) = sent {
        part = part.mime_str(media_type).expect("a media type");
    }
    let response = app
        .client
        .post(app.url("/api/v1/experiments?copy=true"))
        .multipart(Form::new().part("file", part))
        .send()
        .await
        .expect("the server answers");
    (
        response.status().as_u16(),
        response.json().await.expect("a run"),
    )
}

#[tokio::test]
async fn a_multipart_part_without_a_media_type_is_served_as_text_by_its_file_name() {
    let app = spawn_app().await;
    let bytes = fixture(TAB);
    for (filename, sent, served) in [
        ("massa A.csv", None, "text/csv"),
        ("bench.txt", None, "text/plain"),
        ("bench.txt", Some("application/octet-stream"), "text/plain"),
        ("bench.txt", Some("text/csv"), "text/csv"),
    ] {
        let (status, run) = upload_part(&app, filename, sent, &bytes).await;
        assert_eq!(status, 201, "{run}");
        assert_eq!(run["experiment"]["original"]["media_type"], served);
        let id = run["id"].as_str().unwrap();
        let (status, headers, original) =
            app.get_bytes(&format!("/api/v1/runs/{id}/original")).await;
        assert_eq!(status, 200);
        assert_eq!(original, bytes);
        assert_eq!(
            headers["content-type"], served,
            "{filename} sent as {sent:?}"
        );
        let disposition = headers["content-disposition"].to_str().unwrap();
        assert!(
            disposition.starts_with("attachment;")
                && disposition.contains(&format!("filename=\"{filename}\"")),
            "{disposition}"
        );
    }
}

#[tokio::test]
async fn a_raw_upload_keeps_its_media_type_and_gets_a_file_name() {
    let app = spawn_app().await;
    let bytes = fixture(TAB);
    for (query, sent, filename) in [
        ("filename=bench%201.csv", "text/csv", "bench 1.csv"),
        ("copy=true", "text/csv", "upload.csv"),
        ("copy=true", "text/plain; charset=utf-8", "upload.txt"),
    ] {
        let run = app
            .post_raw("/api/v1/experiments", query, sent, &bytes)
            .await;
        assert_eq!(run.status, 201, "{}", run.body);
        let id = run.body["id"].as_str().unwrap();
        let (_, headers, original) = app.get_bytes(&format!("/api/v1/runs/{id}/original")).await;
        assert_eq!(headers["content-type"], sent);
        let disposition = headers["content-disposition"].to_str().unwrap();
        assert!(
            disposition.contains(&format!("filename=\"{filename}\"")),
            "{query}: {disposition}"
        );
        assert_eq!(original, bytes);
    }
}
