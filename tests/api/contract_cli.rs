//! The command line as a class meets it: `modal` in every format, its messages, the
//! column order of `sweep`, and settings read from `.env`.

use crate::helpers::table1;
use serde_json::{Value, json};
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn quartercar(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let out = quartercar(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn reference() -> Value {
    serde_json::from_str(include_str!("../fixtures/reference.json")).unwrap()
}

#[test]
fn modal_writes_the_whole_frequency_response_as_csv_and_json() {
    let dir = tempfile::tempdir().unwrap();
    // scipy's grid: 200 log-spaced points from 0.1 to 20 Hz.
    let spec = json!({"params": table1(), "f_min_hz": 0.1, "f_max_hz": 20, "points": 200});
    std::fs::write(dir.path().join("modal.json"), spec.to_string()).unwrap();
    let want = &reference()["cases"]["table1_k2_200"]["transmissibility_y_over_u"];
    let (f, mag, phase) = (
        want["f_hz"].as_array().unwrap(),
        want["mag"].as_array().unwrap(),
        want["phase_deg"].as_array().unwrap(),
    );

    let csv = ok(dir.path(), &["modal", "modal.json", "--format", "csv"]);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("f_hz,z_s_mag,z_s_phase_deg,z_u_mag,z_u_phase_deg,travel_mag,travel_phase_deg")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 200);
    // The reference's tolerances: magnitude rel 1e-9 (its grid is rounded to 12
    // digits), phase abs 1e-6°.
    for (k, row) in rows.iter().enumerate() {
        let (f, mag, phase) = (
            f[k].as_f64().unwrap(),
            mag[k].as_f64().unwrap(),
            phase[k].as_f64().unwrap(),
        );
        assert!((row[0] / f - 1.0).abs() < 1e-9, "f[{k}] {} vs {f}", row[0]);
        assert!(
            (row[1] / mag - 1.0).abs() < 1e-9,
            "mag[{k}] {} vs {mag}",
            row[1]
        );
        assert!(
            (row[2] - phase).abs() < 1e-6,
            "phase[{k}] {} vs {phase}",
            row[2]
        );
    }

    let json_out: Value = serde_json::from_str(&ok(
        dir.path(),
        &["modal", "modal.json", "--format", "json"],
    ))
    .unwrap();
    let response = &json_out["frequency_response"];
    assert_eq!(response["f_hz"].as_array().unwrap().len(), 200);
    assert_eq!(response["z_s"]["mag"][0].as_f64(), Some(rows[0][1]));
    assert!(json_out["modal"]["body"]["f_undamped_hz"].is_number());

    // The table stays the default, with the peak.
    let table = ok(dir.path(), &["modal", "modal.json"]);
    assert!(table.contains("peak |z_s/z_r|"), "{table}");
    assert_eq!(
        table,
        ok(dir.path(), &["modal", "modal.json", "--format", "table"])
    );
}

#[test]
fn modal_names_the_missing_parameter_of_a_bare_set() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.json"), r#"{"m_s": 1.6}"#).unwrap();
    let out = quartercar(dir.path(), &["modal", "p.json"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing field `m_u`"), "{err}");
    assert!(!err.contains("unknown field"), "{err}");
    // A body with `params` reports within it.
    std::fs::write(dir.path().join("p.json"), r#"{"params": {"m_s": 1.6}}"#).unwrap();
    let err = String::from_utf8(quartercar(dir.path(), &["modal", "p.json"]).stderr).unwrap();
    assert!(
        err.contains("/params") && err.contains("missing field `m_u`"),
        "{err}"
    );
    // And a bare set with a mistyped name says so.
    std::fs::write(dir.path().join("p.json"), r#"{"m_s": 1.6, "mu": 0.6}"#).unwrap();
    let err = String::from_utf8(quartercar(dir.path(), &["modal", "p.json"]).stderr).unwrap();
    assert!(err.contains("unknown field `mu`"), "{err}");
}

#[test]
fn sweep_columns_are_the_varied_parameters_as_given_then_the_documented_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let base = json!({
        "params": table1(),
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
        "duration_s": 1, "sample_rate_hz": 200
    });
    std::fs::write(
        dir.path().join("sweep.json"),
        format!(r#"{{"base": {base}, "vary": {{"m_s": [1.6, 2], "c_s": [4, 8], "k_s": [200]}}}}"#),
    )
    .unwrap();
    let csv = ok(dir.path(), &["sweep", "sweep.json"]);
    let metrics = "body_f_hz,body_zeta,wheel_hop_f_hz,wheel_hop_zeta,a_s_rms_m_s2,\
        a_s_wk_rms_m_s2,travel_max_m,travel_rms_m,z_s_rms_m,z_s_max_m,tire_load_rms_ratio,\
        lift_off_fraction";
    assert_eq!(
        csv.lines().next(),
        Some(format!("m_s,c_s,k_s,{metrics}").as_str())
    );
    assert_eq!(
        csv.lines()
            .nth(2)
            .unwrap()
            .split(',')
            .take(3)
            .collect::<Vec<_>>(),
        ["1.6", "8.0", "200.0"]
    );
    // Metrics asked for in another order still come in the documented one.
    std::fs::write(
        dir.path().join("sweep.json"),
        format!(
            r#"{{"base": {base}, "vary": {{"k_s": [200], "c_s": [8]}},
                "metrics": ["z_s_max_m", "body_f_hz", "travel_rms_m"]}}"#
        ),
    )
    .unwrap();
    let json_out = ok(dir.path(), &["sweep", "sweep.json", "--format", "json"]);
    let keys: Vec<&str> = json_out
        .trim_start_matches('{')
        .split("],")
        .map(|part| part.split(':').next().unwrap().trim_matches('"'))
        .collect();
    assert_eq!(
        keys,
        ["k_s", "c_s", "body_f_hz", "travel_rms_m", "z_s_max_m"]
    );
}

/// Starts `serve` in `dir` and returns the child and the address it printed.
fn serve(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> (std::process::Child, String) {
    use std::io::{BufRead, BufReader};
    let mut command = Command::new(env!("CARGO_BIN_EXE_quartercar"));
    command
        .current_dir(dir)
        .arg("serve")
        .args(args)
        .env_remove("QUARTERCAR_BIND")
        .env_remove("QUARTERCAR_DATABASE")
        .env_remove("QUARTERCAR_WORKERS")
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    for (k, v) in env {
        command.env(k, v);
    }
    let mut child = command.spawn().expect("serve starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .expect("serve prints its address");
    let addr = line
        .trim()
        .strip_prefix("listening on http://")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    (child, addr)
}

#[test]
fn serve_reads_dot_env_and_the_environment_and_flags_win_over_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join(".env"),
        "# settings of this bench\nQUARTERCAR_BIND=127.0.0.1:0\nQUARTERCAR_DATABASE=from-env-file.db\nQUARTERCAR_WORKERS=1\n",
    )
    .unwrap();
    for (args, env, database) in [
        (&[][..], &[][..], "from-env-file.db"),
        (
            &[],
            &[("QUARTERCAR_DATABASE", "from-environment.db")][..],
            "from-environment.db",
        ),
        (
            &["--database", "from-flag.db"][..],
            &[("QUARTERCAR_DATABASE", "from-environment.db")][..],
            "from-flag.db",
        ),
    ] {
        let (mut child, addr) = serve(dir.path(), args, env);
        // Bound where `.env` said: a free loopback port.
        assert!(
            addr.starts_with("127.0.0.1:") && !addr.ends_with(":8080"),
            "{addr}"
        );
        let exists = dir.path().join(database).exists();
        child.kill().unwrap();
        child.wait().unwrap();
        assert!(exists, "{database} was not created");
    }
}
