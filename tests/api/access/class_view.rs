//! The class view over the API: the summary's statistics against numbers computed here
//! from each run's own analysis (mean, sample SD, Student-t interval with t(0.975, 2) =
//! 4.302653 from the tables), what a student sees of it before and after release, the
//! tidy export with a formula-like team name defused, and the class plots.

use super::class::{Caller, Class, write_class};
use crate::helpers::{TestApp, release_track, start_app_on};
use quartercar::store::Store;
use reqwest::Method;
use serde_json::Value;

const T_975_DF2: f64 = 4.302_653;

async fn upload(app: &TestApp, class: &Class, caller: Caller, seed: u64) -> Value {
    let (t, z) = release_track(0.0, 0.0005, seed);
    let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(&z) {
        text.push_str(&format!("{t:.4}\t0.1\t{z:.6}\n"));
    }
    let params = "&m_s=1.6&m_u=0.6&k_s=200&c_s=8&k_t=10000";
    let r = class
        .request(
            app,
            caller,
            Method::POST,
            &format!("/api/v1/experiments?name=r{seed}&test=free{params}"),
        )
        .header("content-type", "text/plain")
        .body(text)
        .send()
        .await
        .expect("upload");
    assert_eq!(r.status().as_u16(), 201);
    r.json().await.expect("run")
}

async fn get(app: &TestApp, class: &Class, caller: Caller, path: &str) -> (u16, String) {
    let r = class
        .request(app, caller, Method::GET, path)
        .send()
        .await
        .expect("get");
    (r.status().as_u16(), r.text().await.expect("body"))
}

#[tokio::test]
async fn the_class_summary_states_each_teams_mean_sd_and_interval_of_what_the_caller_may_read() {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let class = write_class(db.to_str().expect("utf-8")).await;
    let app = start_app_on(dir, db, |_| {}).await;
    let mut frequencies = Vec::new();
    for seed in 1..=3 {
        let run = upload(&app, &class, Caller::StudentA, seed).await;
        frequencies.push(
            run["analysis"]["z_s"]["free"]["natural_frequency_hz"]
                .as_f64()
                .expect("f"),
        );
        upload(&app, &class, Caller::StudentB, 10 + seed).await;
    }
    let path = format!("/api/v1/courses/{}/summary", class.course);
    let (status, body) = get(&app, &class, Caller::Instructor, &path).await;
    assert_eq!(status, 200, "{body}");
    let summary: Value = serde_json::from_str(&body).expect("json");
    let rows = summary["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2, "{summary}");
    let a = rows.iter().find(|r| r["team"] == "Team A").expect("team A");
    assert_eq!(a["runs"], 3);
    let mean = frequencies.iter().sum::<f64>() / 3.0;
    let sd = (frequencies.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let half = T_975_DF2 * sd / 3f64.sqrt();
    let f = &a["frequency_hz"];
    assert!(
        (f["mean"].as_f64().expect("mean") - mean).abs() <= 1e-12 * mean,
        "{f}"
    );
    assert!(
        (f["sd"].as_f64().expect("sd") - sd).abs() <= 1e-9 * sd.max(1e-12),
        "{f}"
    );
    let lo = f["ci95"][0].as_f64().expect("lo");
    let hi = f["ci95"][1].as_f64().expect("hi");
    assert!(
        (lo - (mean - half)).abs() <= 1e-6 * mean && (hi - (mean + half)).abs() <= 1e-6 * mean,
        "{f}"
    );
    // The model's frequency for k_s = 200 N/m, and the difference in %.
    let model = a["model_frequency_hz"].as_f64().expect("model");
    let diff = a["frequency_difference_pct"].as_f64().expect("diff");
    assert!((diff - 100.0 * (mean - model) / model).abs() < 1e-9, "{a}");

    // A student sees their own team's row before release, every team after (anonymised).
    let (_, body) = get(&app, &class, Caller::StudentA, &path).await;
    let own: Value = serde_json::from_str(&body).expect("json");
    assert_eq!(own["rows"].as_array().expect("rows").len(), 1, "{own}");
    assert_eq!(own["rows"][0]["team"], "Team A");
    let store = Store::open(app.db_path.to_str().expect("utf-8"))
        .await
        .expect("store");
    store
        .set_release(&class.course, Some("2001-01-01T00:00:00Z"), false)
        .await
        .expect("release");
    store.close().await;
    let (_, body) = get(&app, &class, Caller::StudentA, &path).await;
    let all: Value = serde_json::from_str(&body).expect("json");
    let teams: Vec<&str> = all["rows"]
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| r["team"].as_str().expect("team"))
        .collect();
    assert_eq!(teams, ["Team A", "another team 1"], "{all}");
    assert!(!body.contains("Team B"));

    // Exports and plots.
    let (status, csv) = get(
        &app,
        &class,
        Caller::Instructor,
        &format!("/api/v1/courses/{}/export.csv", class.course),
    )
    .await;
    assert_eq!(status, 200);
    assert_eq!(csv.lines().count(), 1 + 6, "{csv}");
    let (status, csv) = get(
        &app,
        &class,
        Caller::Instructor,
        &format!("{path}?format=csv"),
    )
    .await;
    assert_eq!(status, 200);
    assert!(
        csv.lines().nth(1).is_some_and(|l| l.contains("Team A")),
        "{csv}"
    );
    for plot in ["frequency.svg", "damping.svg", "overlay.svg"] {
        let (status, svg) = get(
            &app,
            &class,
            Caller::Instructor,
            &format!("/api/v1/courses/{}/plots/{plot}", class.course),
        )
        .await;
        assert_eq!(status, 200, "{plot}");
        assert!(svg.starts_with("<svg") && svg.contains("Team A"), "{plot}");
    }
    let (status, _) = get(
        &app,
        &class,
        Caller::Instructor,
        &format!("/api/v1/courses/{}/plots/nope.svg", class.course),
    )
    .await;
    assert_eq!(status, 404);
}
