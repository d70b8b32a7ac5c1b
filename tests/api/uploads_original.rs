//! The original of an upload is served with the media type it was sent with, or one
//! inferred from its file name when the client sent none, and always with its file name.

use crate::helpers::spawn_app;
use crate::uploads_support::{fetch, multipart, raw, tracker_fixture};

const TAB: &str = "sample_tracker_tab.txt";

#[tokio::test]
async fn a_multipart_part_without_a_media_type_is_served_as_text_by_its_file_name() {
    let app = spawn_app().await;
    let bytes = tracker_fixture(TAB);
    for (filename, sent, served) in [
        ("massa A.csv", None, "text/csv"),
        ("bench.txt", None, "text/plain"),
        ("bench.txt", Some("application/octet-stream"), "text/plain"),
        ("bench.txt", Some("text/csv"), "text/csv"),
    ] {
        let run = multipart(
            &app,
            "/api/v1/experiments",
            "copy=true",
            (filename, sent, &bytes),
            &[],
        )
        .await;
        assert_eq!(run.status, 201, "{}", run.body);
        assert_eq!(run.body["experiment"]["original"]["media_type"], served);
        let id = run.body["id"].as_str().unwrap();
        let original = fetch(&app, &format!("/api/v1/runs/{id}/original")).await;
        assert_eq!(original.status, 200);
        assert_eq!(original.bytes, bytes);
        assert_eq!(
            original.headers["content-type"], served,
            "{filename} sent as {sent:?}"
        );
        let disposition = original.headers["content-disposition"].to_str().unwrap();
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
    let bytes = tracker_fixture(TAB);
    for (query, sent, filename) in [
        ("filename=bench%201.csv", "text/csv", "bench 1.csv"),
        ("copy=true", "text/csv", "upload.csv"),
        ("copy=true", "text/plain; charset=utf-8", "upload.txt"),
    ] {
        let run = raw(&app, "/api/v1/experiments", query, sent, &bytes).await;
        assert_eq!(run.status, 201, "{}", run.body);
        let id = run.body["id"].as_str().unwrap();
        let original = fetch(&app, &format!("/api/v1/runs/{id}/original")).await;
        assert_eq!(original.headers["content-type"], sent);
        let disposition = original.headers["content-disposition"].to_str().unwrap();
        assert!(
            disposition.contains(&format!("filename=\"{filename}\"")),
            "{query}: {disposition}"
        );
        assert_eq!(original.bytes, bytes);
    }
}
