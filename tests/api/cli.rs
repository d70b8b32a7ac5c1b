//! The offline commands of the binary: `simulate`, `modal`, `sweep` and `fit`.

use crate::helpers::{harmonic_request, table1};
use std::process::Command;

fn quartercar(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the binary and asserts that it succeeded, showing its standard error if not.
fn quartercar_ok(args: &[&str]) -> std::process::Output {
    let result = quartercar(args);
    assert!(
        result.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    result
}

#[test]
fn simulate_writes_every_channel_as_csv_matching_the_lsim_value_at_10_s() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.json");
    let out = dir.path().join("run.csv");
    std::fs::write(&spec, harmonic_request().to_string()).unwrap();
    quartercar_ok(&[
        "simulate",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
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
    let result = quartercar_ok(&["simulate", spec.to_str().unwrap(), "--format", "json"]);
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
    let result = quartercar_ok(&["modal", params.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&result.stdout);
    let body = text.lines().find(|l| l.starts_with("body")).unwrap();
    assert!(body.contains("1.7617"), "{body}");
}

/// `tolerances.eigenvalues_frequencies_damping` of the scipy reference.
const MODAL_RTOL: f64 = 1e-9;

#[test]
fn sweep_prints_one_row_per_point_with_the_scipy_body_frequencies() {
    let reference: serde_json::Value =
        serde_json::from_str(include_str!("../fixtures/reference.json")).unwrap();
    let f_n = |case: &str| {
        reference["cases"][case]["modes"]["sprung_body"]["f_natural_hz"]
            .as_f64()
            .unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("sweep.json");
    let out = dir.path().join("sweep.csv");
    let body = serde_json::json!({
        "base": {
            "params": table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 2, "sample_rate_hz": 1000
        },
        "vary": {"k_s": [200, 400], "c_s": [8, 16]}
    });
    std::fs::write(&spec, body.to_string()).unwrap();
    quartercar_ok(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (k_s, c_s, f) = (col("k_s"), col("c_s"), col("body_f_hz"));
    for row in &rows {
        if row[c_s] == 8.0 {
            let case = if row[k_s] == 200.0 {
                "table1_k2_200"
            } else {
                "variant_k2_400"
            };
            let expected = f_n(case);
            assert!(
                (row[f] / expected - 1.0).abs() < MODAL_RTOL,
                "{case}: {} vs {expected}",
                row[f]
            );
        }
    }
    // A bad spec names the field at fault and fails.
    std::fs::write(&spec, r#"{"base": {}, "vary": {"k_s": [1]}}"#).unwrap();
    let result = quartercar(&["sweep", spec.to_str().unwrap()]);
    assert!(!result.status.success());
    assert!(String::from_utf8_lossy(&result.stderr).contains("/base"));
}

fn fit_spec(dir: &std::path::Path) -> std::path::PathBuf {
    // The model of the shared Tracker samples (not the Table 1 bench), lifted by the body.
    let spec = dir.join("fit.json");
    let body = serde_json::json!({
        "model": {"m_s": 2.5, "m_u": 0.6, "k_s": 250, "c_s": 10, "k_t": 1660},
        "lift": "body",
        "free": ["k_s", "c_s", "offset", "t0"]
    });
    std::fs::write(&spec, body.to_string()).unwrap();
    spec
}

#[test]
fn fit_reads_both_shared_tracker_exports_and_recovers_the_samples_model() {
    let dir = tempfile::tempdir().unwrap();
    let spec = fit_spec(dir.path());
    let mut results = Vec::new();
    for file in ["sample_tracker_tab.txt", "sample_tracker_comma_decimal.csv"] {
        let track = format!(
            "{}/tests/fixtures/tracker/{file}",
            env!("CARGO_MANIFEST_DIR")
        );
        let result = quartercar_ok(&["fit", spec.to_str().unwrap(), "--track", &track, "--json"]);
        let out: serde_json::Value = serde_json::from_slice(&result.stdout).unwrap();
        let value = |name: &str| out["fit"]["estimates"][name]["value"].as_f64().unwrap();
        // The samples were made with k_s = 332 N/m and c_s = 15.3 N·s/m (within 2 %).
        assert!((value("k_s") / 332.0 - 1.0).abs() < 0.02, "{file}: {out}");
        assert!((value("c_s") / 15.3 - 1.0).abs() < 0.02, "{file}: {out}");
        assert!((value("offset") - 0.370).abs() < 1e-3, "{file}: {out}");
        // The friction candidate contains the viscous one: it may not fit worse.
        let candidates = out["model_choice"]["candidates"].as_array().unwrap();
        let rms = |model: &str| {
            candidates
                .iter()
                .find(|c| c["model"] == model)
                .and_then(|c| c["rms_m"].as_f64())
                .unwrap()
        };
        assert!(
            rms("viscous_coulomb") <= rms("viscous") * 1.001,
            "{file}: {candidates:?}"
        );
        results.push(out["fit"]["estimates"].clone());
    }
    // The two exports hold the same y values.
    assert_eq!(results[0], results[1]);
}

#[test]
fn fit_reports_the_line_and_column_of_a_bad_track_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let spec = fit_spec(dir.path());
    let track = dir.path().join("bad.txt");
    std::fs::write(
        &track,
        "\tmass A\t\t\nt\tx\ty\t\n0.000\t0.1\t0.55\n0.017\t0.1\tabc\n",
    )
    .unwrap();
    let result = quartercar(&[
        "fit",
        spec.to_str().unwrap(),
        "--track",
        track.to_str().unwrap(),
    ]);
    assert!(!result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("Line 4, column 3"), "{stderr}");
    assert!(stderr.contains("invalid_number"), "{stderr}");
}
