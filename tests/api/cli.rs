//! The offline commands of the binary: `simulate` and `modal`.

use crate::helpers::{harmonic_request, table1};
use std::process::Command;

fn quartercar(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn simulate_writes_every_channel_as_csv_matching_the_lsim_value_at_10_s() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.json");
    let out = dir.path().join("run.csv");
    std::fs::write(&spec, harmonic_request().to_string()).unwrap();
    let result = quartercar(&[
        "simulate",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,z_r,z_u,z_s,v_u,v_s,a_u,a_s,travel,tire_force")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 10_001);
    let last: Vec<f64> = rows[10_000]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        (last[3] - -5.808_795_180_36e-3).abs() < 1e-10,
        "{}",
        last[3]
    );
}

#[test]
fn simulate_as_json_is_columnar() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.json");
    let mut request = harmonic_request();
    request["duration_s"] = serde_json::json!(1);
    std::fs::write(&spec, request.to_string()).unwrap();
    let result = quartercar(&["simulate", spec.to_str().unwrap(), "--format", "json"]);
    assert!(result.status.success());
    let v: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
    assert_eq!(v["z_s"].as_array().unwrap().len(), 1001);
    assert_eq!(v["t"][1000], 1.0);
}

#[test]
fn simulate_reports_the_pointer_of_a_bad_field_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.json");
    let mut request = harmonic_request();
    request["params"]["k_s"] = serde_json::json!(-1);
    std::fs::write(&spec, request.to_string()).unwrap();
    let result = quartercar(&["simulate", spec.to_str().unwrap()]);
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("/params/k_s"));
}

#[test]
fn modal_prints_the_papers_body_frequency_for_bare_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("params.json");
    std::fs::write(&params, table1().to_string()).unwrap();
    let result = quartercar(&["modal", params.to_str().unwrap()]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let text = String::from_utf8_lossy(&result.stdout);
    let body = text.lines().find(|l| l.starts_with("body")).unwrap();
    assert!(body.contains("1.7617"), "{body}");
}
