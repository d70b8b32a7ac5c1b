//! A two-track upload whose unsprung marker is missing in some frames (the release among
//! them): the sprung track keeps every row, the unsprung channel has gaps.

use crate::helpers::{fixture, spawn_app};
use serde_json::Value;

const TWO_TRACKS: &str = "export_two_tracks_unsprung_gaps.txt";

/// Frames 0–19, 90–95 and 150–155 have no unsprung mark.
fn unmarked(n: usize) -> bool {
    n < 20 || (90..96).contains(&n) || (150..156).contains(&n)
}

/// The same export with the sprung track alone (its columns t, x, y).
fn sprung_alone() -> Vec<u8> {
    let text = String::from_utf8(fixture(TWO_TRACKS)).unwrap();
    let mut out = String::from("\tsprung\t\t\r\nt\tx\ty\t\r\n");
    for line in text.split("\r\n").skip(3).filter(|l| !l.is_empty()) {
        let cells: Vec<&str> = line.split('\t').take(3).collect();
        out.push_str(&cells.join("\t"));
        out.push_str("\r\n");
    }
    out.into_bytes()
}

#[tokio::test]
async fn a_missing_unsprung_mark_leaves_a_gap_in_z_u_and_none_in_z_s() {
    let app = spawn_app().await;
    let run = app
        .post_raw(
            "/api/v1/experiments",
            "",
            "text/plain",
            &fixture(TWO_TRACKS),
        )
        .await;
    assert_eq!(run.status, 201, "{}", run.body);
    let id = run.body["id"].as_str().unwrap();
    let diagnostics = &run.body["diagnostics"];
    assert_eq!(diagnostics["rows_kept"], 181);
    assert_eq!(
        diagnostics["unsprung_gaps"],
        serde_json::json!({"rows": 32, "gaps": 3})
    );

    let samples = app.get_answer(&format!("/api/v1/runs/{id}/samples")).await;
    assert_eq!(samples.status, 200);
    let z_s = samples.body["z_s"].as_array().unwrap();
    let z_u = samples.body["z_u"].as_array().unwrap();
    assert_eq!((z_s.len(), z_u.len()), (181, 181));
    assert_eq!(z_s[0], 0.55);
    assert!(z_s.iter().all(Value::is_f64));
    for (n, z) in z_u.iter().enumerate() {
        assert_eq!(z.is_null(), unmarked(n), "frame {n}: {z}");
    }

    let (status, _, csv) = app
        .get_bytes(&format!(
            "/api/v1/runs/{id}/samples?format=csv&channels=t,z_s,z_u"
        ))
        .await;
    assert_eq!(status, 200);
    let text = String::from_utf8(csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "t,z_s,z_u");
    assert_eq!(rows[1], "0.0,0.55,");
    assert!(!rows[21].ends_with(','), "frame 20 is marked: {}", rows[21]);

    // z_u is analysed on its longest stretch without a gap: frames 20–89.
    let z_u_analysis = &run.body["analysis"]["z_u"];
    assert_eq!(
        z_u_analysis["gaps"]["missing_samples"], 32,
        "{z_u_analysis}"
    );
    assert_eq!(z_u_analysis["gaps"]["stretch_samples"], 70);
    assert_eq!(z_u_analysis["n_samples"], 70);
    assert_eq!(z_u_analysis["gaps"]["stretch_start_s"], 20.0 / 60.0);
}

#[tokio::test]
async fn the_sprung_analysis_is_that_of_the_sprung_track_uploaded_alone() {
    let app = spawn_app().await;
    let both = app
        .post_raw(
            "/api/v1/experiments",
            "",
            "text/plain",
            &fixture(TWO_TRACKS),
        )
        .await;
    let alone = app
        .post_raw("/api/v1/experiments", "", "text/plain", &sprung_alone())
        .await;
    assert_eq!((both.status, alone.status), (201, 201), "{}", alone.body);
    assert!(alone.body["analysis"]["z_u"].is_null());
    assert_eq!(both.body["analysis"]["z_s"], alone.body["analysis"]["z_s"]);
    let samples = |id: &Value| {
        format!(
            "/api/v1/runs/{}/samples?channels=t,z_s",
            id.as_str().unwrap()
        )
    };
    let (a, b) = (
        app.get_answer(&samples(&both.body["id"])).await,
        app.get_answer(&samples(&alone.body["id"])).await,
    );
    assert_eq!(a.body, b.body);
}
