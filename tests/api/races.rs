//! Reads racing deletes: a run's samples are served from one snapshot of the database,
//! whole (200, every channel as long as the run) or not at all (404), never in part and
//! never as a 500. A run stored with a road profile while the last other run with it is
//! deleted keeps its profile.

use crate::helpers::{TestApp, release_track, spawn_app, spawn_app_with, table1};
use serde_json::{Value, json};

/// Rounds of the race, and downloads racing each delete.
const ROUNDS: usize = 40;
const DOWNLOADS: usize = 10;

/// A finished simulation of `n` samples (waited for), returning its id.
async fn simulated(app: &TestApp, n: usize) -> String {
    let request = json!({
        "name": "race",
        "params": table1(),
        "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.0},
        "duration_s": (n - 1) as f64 / 100.0,
        "sample_rate_hz": 100,
    });
    let (status, run) = app.post_json("/api/v1/simulations?wait=60", &request).await;
    assert_eq!(status, 201, "{run}");
    assert_eq!(run["n_samples"], n, "{run}");
    run["id"].as_str().unwrap().to_string()
}

/// An uploaded experiment of `n` samples, returning its id.
async fn uploaded(app: &TestApp, n: usize) -> String {
    let (t, z_s) = release_track(0.0, 0.0, 1);
    app.upload_track(&t[..n], &z_s[..n]).await
}

/// Checks one answer of the race: 404, or 200 with every channel holding `n` values.
fn check(status: u16, body: &Value, n: usize, channels: &[&str], round: usize) {
    match status {
        404 => assert_eq!(body["code"], "not_found", "round {round}: {body}"),
        200 => {
            for c in channels {
                let values = body[*c]
                    .as_array()
                    .unwrap_or_else(|| panic!("round {round}: no {c} in {body}"));
                assert_eq!(values.len(), n, "round {round}: {c} is partial");
            }
        }
        other => panic!("round {round}: {other} {body}"),
    }
}

/// Every round makes a run (simulations and experiments in turn), then downloads it
/// `DOWNLOADS` times while deleting it and storing another run (whose row may take the
/// deleted one's place in SQLite's rowid order).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn samples_downloaded_while_their_run_is_deleted_are_whole_or_not_found() {
    let app = spawn_app().await;
    let mut answered = 0;
    for round in 0..ROUNDS {
        let simulation = round % 2 == 0;
        let n = 101 + round;
        let (id, channels): (String, &[&str]) = if simulation {
            (
                simulated(&app, n).await,
                &["t", "z_r", "z_s", "a_s", "tire_force"],
            )
        } else {
            (uploaded(&app, n).await, &["t", "z_s"])
        };
        let url = app.url(&format!(
            "/api/v1/runs/{id}/samples?channels={}",
            channels.join(",")
        ));
        let mut downloads = tokio::task::JoinSet::new();
        for _ in 0..DOWNLOADS {
            let (client, url) = (app.client.clone(), url.clone());
            downloads.spawn(async move {
                let r = client.get(&url).send().await.expect("the server answers");
                let status = r.status().as_u16();
                (status, r.json::<Value>().await.unwrap_or(Value::Null))
            });
        }
        let delete = async {
            let (status, body) = app.delete(&format!("/api/v1/runs/{id}")).await;
            assert_eq!(status, 204, "round {round}: {body}");
        };
        let another = async {
            if simulation {
                uploaded(&app, 40 + round).await;
            } else {
                simulated(&app, 51 + round).await;
            }
        };
        tokio::join!(delete, another);
        while let Some(joined) = downloads.join_next().await {
            let (status, body) = joined.expect("a download task");
            check(status, &body, n, channels, round);
            answered += 1;
        }
    }
    assert_eq!(answered, ROUNDS * DOWNLOADS);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_profile_stored_while_its_last_other_run_is_deleted_stays() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    for round in 0..ROUNDS {
        let amplitude = 0.001 * (round + 1) as f64;
        let request = json!({
            "name": "profile race",
            "params": table1(),
            "excitation": {"kind": "profile", "t_s": [0.0, 0.5, 1.0], "z_r_m": [0.0, amplitude, 0.0]},
            "duration_s": 1,
            "sample_rate_hz": 100,
        });
        let (status, first) = app.post_json("/api/v1/simulations", &request).await;
        assert_eq!(status, 202, "{first}");
        let first = format!("/api/v1/runs/{}", first["id"].as_str().unwrap());
        let (deleted, (status, second)) = tokio::join!(
            app.delete(&first),
            app.post_json("/api/v1/simulations", &request),
        );
        assert_eq!(deleted.0, 204, "round {round}: {}", deleted.1);
        assert_eq!(status, 202, "round {round}: {second}");
        let (status, run) = app
            .get_json(&format!("/api/v1/runs/{}", second["id"].as_str().unwrap()))
            .await;
        assert_eq!(status, 200, "round {round}: {run}");
        assert_eq!(run["excitation"]["z_r_m"], json!([0.0, amplitude, 0.0]));
    }
    let orphans = "select count(*) from profiles p \
                   where not exists (select 1 from runs r where r.profile_digest = p.digest)";
    assert_eq!(app.count(orphans).await, 0);
    assert_eq!(
        app.count("select count(*) from profiles").await,
        ROUNDS as i64
    );
}
