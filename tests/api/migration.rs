//! A database written by the first release (migrations 1–4) is brought forward by the
//! migrations with nothing lost: `tests/fixtures/first_release.db` holds a finished
//! simulation, an upload of the shared Tracker sample, a finished fit and sweep, and a
//! simulation, a sweep and a fit still queued, written by that release's own binary: five
//! runs once the queued fit has stored its fitted run (sweeps store none).

use crate::helpers::{is_final, poll_until, spawn_app_on_first_release_db};

#[tokio::test]
async fn a_first_release_database_comes_forward_with_every_run_and_job() {
    let app = spawn_app_on_first_release_db().await;
    // The jobs left queued by the first release run now, from the specs it wrote.
    let runs = poll_until("every run to finish", async || {
        let (status, page) = app.get_json("/api/v1/runs?limit=50").await;
        assert_eq!(status, 200, "{page}");
        let runs = page["runs"].as_array().expect("runs").clone();
        (runs.len() == 5 && runs.iter().all(is_final)).then_some(runs)
    })
    .await;
    let names: Vec<&str> = runs.iter().filter_map(|r| r["name"].as_str()).collect();
    assert_eq!(
        names.iter().filter(|n| **n == "fit of bench track").count(),
        2,
        "{names:?}"
    );
    for name in ["release k_s=200", "queued release", "bench track"] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    for run in &runs {
        assert_eq!(run["status"], "succeeded", "{run}");
        let id = run["id"].as_str().unwrap();
        let (status, samples) = app
            .get_json(&format!("/api/v1/runs/{id}/samples?channels=t,z_s"))
            .await;
        assert_eq!(status, 200, "{samples}");
        assert!(samples["z_s"].as_array().unwrap().len() > 100);
        // Fitted runs carry the fit's offsets and the modes; the others the full analysis.
        let analysed = if run["tags"]["source"] == "fit" {
            "fit"
        } else {
            "z_s"
        };
        assert!(run["analysis"][analysed].is_object(), "{run}");
    }
    // The stored release keeps its rest height as the channels' offset.
    let release = runs
        .iter()
        .find(|r| r["name"] == "release k_s=200")
        .unwrap();
    let z_s = release["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "z_s")
        .unwrap();
    assert_eq!(z_s["offset_m"], 0.37);
    // Every study, finished before or queued, has its result.
    let db_jobs = study_ids(&app.db_path).await;
    assert_eq!(db_jobs.len(), 4);
    for (kind, id) in db_jobs {
        let doc = app.follow(&format!("/api/v1/{kind}s/{id}")).await;
        assert_eq!(doc["status"], "succeeded", "{doc}");
        let result = &doc["result"];
        match kind.as_str() {
            "fit" => {
                let k_s = result["fit"]["estimates"]["k_s"]["value"].as_f64().unwrap();
                // The shared sample's truth is 332 N/m (see the fit CLI's tests).
                assert!((k_s / 332.0 - 1.0).abs() < 0.02, "{result}");
            }
            _ => assert!(result["table"].is_object(), "{result}"),
        }
    }
}

/// The kinds and ids of the fits and sweeps, read from the database file.
async fn study_ids(db: &std::path::Path) -> Vec<(String, String)> {
    let pool = sqlx::SqlitePool::connect(&format!("sqlite://{}", db.display()))
        .await
        .expect("open");
    let rows = sqlx::query_as("select kind, id from jobs where kind != 'simulation'")
        .fetch_all(&pool)
        .await
        .expect("query");
    pool.close().await;
    rows
}
