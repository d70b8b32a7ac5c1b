//! Uploads that succeed: both paths, the shared samples' numbers, preview, duplicates,
//! originals, samples and spectra of experiments.

use crate::helpers::{fixture, rel, spawn_app};
use serde_json::Value;
use sha2::{Digest, Sha256};

const TAB: &str = "sample_tracker_tab.txt";
const SEMICOLON: &str = "sample_tracker_comma_decimal.csv";

/// The run without what differs between two stored copies.
fn comparable(run: &Value) -> Value {
    let mut run = run.clone();
    if let Value::Object(map) = &mut run {
        for key in ["id", "created_at", "finished_at", "links", "duplicate"] {
            map.remove(key);
        }
    }
    run
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[tokio::test]
async fn raw_and_multipart_uploads_of_the_same_bytes_give_the_same_run() {
    let app = spawn_app().await;
    let bytes = fixture(TAB);
    let raw = app
        .post_raw(
            "/api/v1/experiments",
            "name=bench+1&tag=group:3&load_kg=2&filename=sample_tracker_tab.txt",
            "text/plain",
            &bytes,
        )
        .await;
    assert_eq!(raw.status, 201, "{}", raw.body);
    let multipart = app
        .post_multipart(
            "/api/v1/experiments",
            "copy=true",
            TAB,
            &bytes,
            &[(
                "metadata",
                r#"{"name": "bench 1", "tags": {"group": "3"}, "load_kg": 2}"#,
            )],
        )
        .await;
    assert_eq!(multipart.status, 201, "{}", multipart.body);
    assert_ne!(raw.body["id"], multipart.body["id"]);
    assert_eq!(comparable(&raw.body), comparable(&multipart.body));
    for run in [&raw.body, &multipart.body] {
        let id = run["id"].as_str().unwrap();
        let samples = app.get_answer(&format!("/api/v1/runs/{id}/samples")).await;
        assert_eq!(samples.status, 200);
        assert_eq!(samples.body["z_s"].as_array().unwrap().len(), 181);
        assert_eq!(samples.body["z_s"][0], 0.55);
    }
    let a = app
        .get_answer(&format!(
            "/api/v1/runs/{}/samples",
            raw.body["id"].as_str().unwrap()
        ))
        .await;
    let b = app
        .get_answer(&format!(
            "/api/v1/runs/{}/samples",
            multipart.body["id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(a.body, b.body);
}

#[tokio::test]
async fn both_shared_samples_give_the_ground_truth_through_both_paths() {
    let app = spawn_app().await;
    for name in [TAB, SEMICOLON] {
        let bytes = fixture(name);
        let raw = app
            .post_raw("/api/v1/experiments", "copy=true", "text/csv", &bytes)
            .await;
        let multipart = app
            .post_multipart("/api/v1/experiments", "copy=true", name, &bytes, &[])
            .await;
        for run in [raw, multipart] {
            assert_eq!(run.status, 201, "{name}: {}", run.body);
            let run = &run.body;
            assert_eq!(run["kind"], "experiment");
            let channels: Vec<&str> = run["channels"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["name"].as_str().unwrap())
                .collect();
            assert_eq!(channels, ["t", "z_s"], "{name}");
            assert_eq!(run["n_samples"], 181);
            assert!((run["sample_rate_hz"].as_f64().unwrap() - 60.0).abs() < 1e-9);
            let z_s = &run["analysis"]["z_s"];
            let fit = &z_s["free"]["damped_sine_fit"];
            let f_n = fit["natural_frequency_hz"].as_f64().unwrap();
            let zeta = fit["damping_ratio"].as_f64().unwrap();
            assert!(rel(f_n, 1.6997) < 0.005, "{name}: f_n {f_n}");
            assert!(rel(zeta, 0.2008) < 0.05, "{name}: ζ {zeta}");
            let rest = z_s["rest_value_m"].as_f64().unwrap();
            assert!((rest - 0.370).abs() < 0.002, "{name}: rest {rest}");
            assert!(run["analysis"].get("z_u").is_none());
            assert!(run["analysis"].get("modal").is_none());
            let d = &run["diagnostics"];
            assert_eq!(d["rows_kept"], 181);
            assert_eq!(d["line_ending"], "crlf");
        }
    }
    assert_eq!(app.runs().await.len(), 4);
}

#[tokio::test]
async fn preview_shows_what_would_be_stored_and_stores_nothing() {
    let app = spawn_app().await;
    let bytes = fixture(SEMICOLON);
    let p = app
        .post_multipart(
            "/api/v1/experiments/preview",
            "",
            SEMICOLON,
            &bytes,
            &[("name", "pt-BR"), ("units", "m")],
        )
        .await;
    assert_eq!(p.status, 200, "{}", p.body);
    assert_eq!(p.body["name"], "pt-BR");
    assert_eq!(p.body["diagnostics"]["decimal_separator"], ",");
    assert_eq!(p.body["channels"], serde_json::json!(["t", "z_s"]));
    assert_eq!(p.body["n_samples"], 181);
    assert_eq!(p.body["head"]["z_s"][0], 0.55);
    let names: Vec<&str> = p.body["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["y", "vy", "ay"]);
    assert_eq!(p.body["columns"][1]["head"][0], Value::Null);
    assert_eq!(p.body["sha256"], sha256_hex(&bytes));
    assert_eq!(p.body["duplicate_of"], Value::Null);
    assert!(p.body["analysis"]["z_s"]["free"].is_object());
    assert!(app.runs().await.is_empty());
}

#[tokio::test]
async fn a_second_upload_of_the_same_bytes_answers_the_existing_run_unless_a_copy_is_asked() {
    let app = spawn_app().await;
    let bytes = fixture(TAB);
    let first = app
        .post_raw("/api/v1/experiments", "", "text/plain", &bytes)
        .await;
    assert_eq!(
        (first.status, &first.body["duplicate"]),
        (201, &Value::Bool(false))
    );
    let again = app
        .post_multipart("/api/v1/experiments", "", TAB, &bytes, &[("name", "other")])
        .await;
    assert_eq!(again.status, 200, "{}", again.body);
    assert_eq!(again.body["duplicate"], true);
    assert_eq!(again.body["id"], first.body["id"]);
    let preview = app
        .post_raw("/api/v1/experiments/preview", "", "text/plain", &bytes)
        .await;
    assert_eq!(preview.body["duplicate_of"], first.body["id"]);
    let copy = app
        .post_multipart("/api/v1/experiments", "", TAB, &bytes, &[("copy", "true")])
        .await;
    assert_eq!(copy.status, 201);
    assert_ne!(copy.body["id"], first.body["id"]);
    let copy_by_metadata = app
        .post_raw(
            "/api/v1/experiments",
            "metadata=%7B%22copy%22%3Atrue%7D",
            "text/plain",
            &bytes,
        )
        .await;
    assert_eq!(copy_by_metadata.status, 201);
    assert_eq!(app.runs().await.len(), 3);
}

#[tokio::test]
async fn the_original_downloads_byte_exact_with_its_name_type_and_sha256() {
    let app = spawn_app().await;
    let bytes = fixture(SEMICOLON);
    let run = app
        .post_multipart("/api/v1/experiments", "", SEMICOLON, &bytes, &[])
        .await;
    assert_eq!(run.status, 201);
    let original = &run.body["experiment"]["original"];
    assert_eq!(original["sha256"], sha256_hex(&bytes));
    assert_eq!(original["size_bytes"], 5065);
    assert_eq!(run.body["name"], "sample_tracker_comma_decimal");
    let id = run.body["id"].as_str().unwrap();
    let (status, headers, body) = app.get_bytes(&format!("/api/v1/runs/{id}/original")).await;
    assert_eq!(status, 200);
    assert_eq!(body, bytes);
    assert_eq!(sha256_hex(&body), sha256_hex(&bytes));
    assert_eq!(headers["content-type"], "text/plain");
    assert!(
        headers["content-disposition"]
            .to_str()
            .unwrap()
            .contains("filename=\"sample_tracker_comma_decimal.csv\"")
    );
    assert_eq!(
        headers["etag"].to_str().unwrap(),
        format!("\"{}\"", sha256_hex(&bytes))
    );
}

#[tokio::test]
async fn a_simulation_has_no_original() {
    let app = spawn_app().await;
    let a = app
        .get_answer("/api/v1/runs/0123456789abcdef/original")
        .await;
    assert_eq!(
        (a.status, a.body["code"].as_str()),
        (404, Some("not_found"))
    );
}

#[tokio::test]
async fn a_two_track_upload_stores_z_u_and_analyses_both_masses() {
    let app = spawn_app().await;
    let run = app
        .post_raw(
            "/api/v1/experiments",
            "",
            "text/csv",
            &fixture("export_multi_comma.csv"),
        )
        .await;
    assert_eq!(run.status, 201, "{}", run.body);
    let channels: Vec<&str> = run.body["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(channels, ["t", "z_s", "z_u"]);
    assert!(run.body["analysis"]["z_u"].is_object());
    let id = run.body["id"].as_str().unwrap();
    let samples = app
        .get_answer(&format!("/api/v1/runs/{id}/samples?channels=z_u,t"))
        .await;
    assert_eq!(samples.status, 200);
    assert!((samples.body["z_u"][0].as_f64().unwrap() - 0.200).abs() < 1e-12);
}

#[tokio::test]
async fn experiment_samples_serve_stored_channels_and_refuse_derived_ones() {
    let app = spawn_app().await;
    let run = app
        .post_raw("/api/v1/experiments", "", "text/plain", &fixture(TAB))
        .await;
    let id = run.body["id"].as_str().unwrap();
    let csv = app
        .client
        .get(app.url(&format!("/api/v1/runs/{id}/samples?format=csv")))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,z_s"));
    assert_eq!(lines.next(), Some("0.0,0.55"));
    for channel in ["z_u", "a_s", "travel"] {
        let a = app
            .get_answer(&format!("/api/v1/runs/{id}/samples?channels={channel}"))
            .await;
        assert_eq!(a.status, 422, "{channel}");
        assert_eq!(a.body["code"], "invalid_parameters");
        assert_eq!(a.body["parameter"], "channels");
    }
}

#[tokio::test]
async fn the_spectrum_route_peaks_at_the_damped_frequency_and_refuses_missing_channels() {
    let app = spawn_app().await;
    let run = app
        .post_raw("/api/v1/experiments", "", "text/plain", &fixture(TAB))
        .await;
    let id = run.body["id"].as_str().unwrap();
    let s = app.get_answer(&format!("/api/v1/runs/{id}/spectrum")).await;
    assert_eq!(s.status, 200, "{}", s.body);
    assert_eq!(s.body["channel"], "z_s");
    assert_eq!(s.body["window"], "hann");
    let f = s.body["frequencies_hz"].as_array().unwrap();
    assert_eq!(f.len(), s.body["amplitudes_m"].as_array().unwrap().len());
    let peak = s.body["peak"]["frequency_hz"].as_f64().unwrap();
    assert!((peak - 1.665).abs() < 0.1, "{peak}");
    let missing = app
        .get_answer(&format!("/api/v1/runs/{id}/spectrum?channel=z_u"))
        .await;
    assert_eq!(
        (missing.status, missing.body["parameter"].as_str()),
        (422, Some("channel"))
    );
}

#[tokio::test]
async fn the_upload_page_is_served_offline_and_never_writes_html_from_data() {
    let app = spawn_app().await;
    for (path, media_type) in [
        ("/upload", "text/html; charset=utf-8"),
        ("/static/js/upload.js", "text/javascript; charset=utf-8"),
    ] {
        let (status, headers, body) = app.get_bytes(path).await;
        assert_eq!(status, 200, "{path}");
        assert_eq!(headers["content-type"], media_type);
        let text = String::from_utf8(body).unwrap();
        assert!(
            !text.contains("http://") && !text.contains("https://"),
            "{path} loads from elsewhere"
        );
        assert!(!text.contains("innerHTML"), "{path}");
    }
}

#[tokio::test]
async fn the_openapi_document_covers_the_experiment_routes() {
    let app = spawn_app().await;
    let doc = app.get_answer("/api/v1/openapi.json").await;
    assert_eq!(doc.status, 200);
    for (path, method) in [
        ("/api/v1/experiments", "post"),
        ("/api/v1/experiments/preview", "post"),
        ("/api/v1/runs/{id}/spectrum", "get"),
        ("/api/v1/runs/{id}/original", "get"),
    ] {
        assert!(
            doc.body["paths"][path][method].is_object(),
            "{method} {path}"
        );
    }
}
