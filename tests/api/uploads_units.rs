//! A track in cm read as metres: warned at preview, refused on upload unless the unit is
//! stated or `force` is sent, and kept with its warning when forced.

use crate::helpers::spawn_app;
use serde_json::Value;
use std::f64::consts::TAU;

/// A pt-BR table copy (full precision, comma decimals) in cm of a free decay: 4 s at
/// 60 fps, rest 41.91 cm, released 15 cm above it, f_n = 1.7 Hz, ζ = 0.1.
fn table_copy_in_cm(header: &str) -> Vec<u8> {
    let (omega, zeta) = (TAU * 1.7, 0.1);
    let (sigma, omega_d) = (zeta * omega, omega * (1.0f64 - zeta * zeta).sqrt());
    let mut text = format!("\tmassa_A\r\nt\t{header}\r\n");
    for n in 0..=240 {
        let t = f64::from(n) / 60.0;
        let y = 41.91
            + 15.0
                * (-sigma * t).exp()
                * ((omega_d * t).cos() + sigma / omega_d * (omega_d * t).sin());
        text.push_str(&format!("{t:.6E}\t{y:.6E}\r\n").replace('.', ","));
    }
    text.into_bytes()
}

#[tokio::test]
async fn the_preview_warns_of_centimetres_read_as_metres_and_names_the_likely_unit() {
    let app = spawn_app().await;
    let preview = app
        .post_raw(
            "/api/v1/experiments/preview",
            "",
            "text/plain",
            &table_copy_in_cm("y"),
        )
        .await;
    assert_eq!(preview.status, 200, "{}", preview.body);
    let found = &preview.body["diagnostics"]["implausible_units"];
    assert_eq!(found.as_array().unwrap().len(), 1, "{found}");
    assert_eq!(found[0]["track"], "massa_A");
    assert_eq!(found[0]["column"], "y");
    assert_eq!(found[0]["assumed_unit"], "m");
    assert_eq!(found[0]["likely_unit"], "cm");
    let warnings = preview.body["diagnostics"]["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("looks like cm")),
        "{warnings:?}"
    );
    assert_eq!(app.runs().await.len(), 0);
}

#[tokio::test]
async fn a_script_upload_in_an_unstated_wrong_unit_is_refused_and_nothing_is_stored() {
    let app = spawn_app().await;
    let refused = app
        .post_raw(
            "/api/v1/experiments",
            "name=group+2",
            "text/plain",
            &table_copy_in_cm("y"),
        )
        .await;
    assert_eq!(refused.status, 422, "{}", refused.body);
    assert_eq!(refused.headers["content-type"], "application/problem+json");
    let body = &refused.body;
    assert_eq!(body["code"], "implausible_units");
    assert_eq!(body["parameter"], "units");
    assert_eq!(body["track"], "massa_A");
    assert_eq!(body["likely_unit"], "cm");
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("`y`") && detail.contains("units=cm"),
        "{detail}"
    );
    assert_eq!(app.runs().await.len(), 0);
}

#[tokio::test]
async fn a_stated_unit_or_force_stores_the_track() {
    let bytes = table_copy_in_cm("y");
    let app = spawn_app().await;
    let in_cm = app
        .post_raw("/api/v1/experiments", "units=cm", "text/plain", &bytes)
        .await;
    assert_eq!(in_cm.status, 201, "{}", in_cm.body);
    assert_eq!(
        in_cm.body["diagnostics"]["implausible_units"],
        Value::Array(vec![])
    );
    let z_s = &in_cm.body["analysis"]["z_s"];
    let f_n = z_s["free"]["natural_frequency_hz"].as_f64().unwrap();
    assert!((f_n / 1.7 - 1.0).abs() < 0.005, "{z_s}");
    assert!((z_s["rest_value_m"].as_f64().unwrap() - 0.4191).abs() < 0.005);

    // Stated as metres, the numbers are taken at their word.
    let app = spawn_app().await;
    let in_m = app
        .post_raw("/api/v1/experiments", "units=m", "text/plain", &bytes)
        .await;
    assert_eq!(in_m.status, 201, "{}", in_m.body);
    assert_eq!(
        in_m.body["diagnostics"]["implausible_units"],
        Value::Array(vec![])
    );

    // Forced, they are stored as read, and the stored diagnostics keep the warning.
    let app = spawn_app().await;
    let forced = app
        .post_raw("/api/v1/experiments", "force=true", "text/plain", &bytes)
        .await;
    assert_eq!(forced.status, 201, "{}", forced.body);
    let id = forced.body["id"].as_str().unwrap();
    let run = app.get_answer(&format!("/api/v1/runs/{id}")).await;
    assert_eq!(
        run.body["diagnostics"]["implausible_units"][0]["likely_unit"],
        "cm"
    );

    // A unit in the header is stated too.
    let app = spawn_app().await;
    let headed = table_copy_in_cm("y (cm)");
    let stored = app
        .post_raw("/api/v1/experiments", "", "text/plain", &headed)
        .await;
    assert_eq!(stored.status, 201, "{}", stored.body);
}

#[tokio::test]
async fn force_must_be_a_boolean() {
    let app = spawn_app().await;
    let bad = app
        .post_raw(
            "/api/v1/experiments",
            "force=perhaps",
            "text/plain",
            &table_copy_in_cm("y"),
        )
        .await;
    assert_eq!(bad.status, 422, "{}", bad.body);
    assert_eq!(
        (bad.body["code"].as_str(), bad.body["parameter"].as_str()),
        (Some("invalid_parameters"), Some("force"))
    );
}
