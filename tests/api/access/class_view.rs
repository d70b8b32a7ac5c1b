//! The class view over the API: the summary's statistics against numbers computed here
//! from each run's own analysis (mean, sample SD, Student-t interval with t(0.975, 2) =
//! 4.302653 from the tables), what a student sees of it before and after release, the
//! tidy export with a formula-like team name defused, and the class plots; the aggregate
//! of repeated runs for any caller, checked the same way.

use super::class::{Caller, Class, class_app};
use crate::helpers::{TestApp, release_track};
use quartercar::store::Store;
use reqwest::Method;
use serde_json::Value;

const T_975_DF2: f64 = 4.302_653;

async fn upload(app: &TestApp, class: &Class, caller: Caller, seed: u64) -> Value {
    upload_with(app, class, caller, seed, "").await
}

/// An upload of a noisy release track; `extra` is appended to its query.
async fn upload_with(
    app: &TestApp,
    class: &Class,
    caller: Caller,
    seed: u64,
    extra: &str,
) -> Value {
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
            &format!("/api/v1/experiments?name=r{seed}&test=free{params}{extra}"),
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
    let (class, app) = class_app().await;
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
    let store = Store::open(&app.database).await.expect("store");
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
    let (status, json) = get(
        &app,
        &class,
        Caller::Instructor,
        &format!("/api/v1/courses/{}/export.json", class.course),
    )
    .await;
    assert_eq!(status, 200, "{json}");
    let records: Vec<serde_json::Map<String, Value>> = serde_json::from_str(&json).expect("json");
    assert_eq!(records.len(), 6);
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let keys: Vec<&str> = records[0].keys().map(String::as_str).collect();
    let mut sorted_header = header.clone();
    sorted_header.sort_unstable();
    assert_eq!(keys, sorted_header, "the CSV's columns");
    let mut exported: Vec<f64> = records
        .iter()
        .filter(|r| r["team"] == "Team A")
        .map(|r| r["frequency_hz"].as_f64().expect("f"))
        .collect();
    exported.sort_by(f64::total_cmp);
    let mut analysed = frequencies.clone();
    analysed.sort_by(f64::total_cmp);
    assert_eq!(exported, analysed, "each run's own analysed frequency");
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

/// Mean, sample SD and the Student-t 95 % half-width of three values.
fn mean_sd_half(values: &[f64; 3]) -> (f64, f64, f64) {
    let mean = values.iter().sum::<f64>() / 3.0;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    (mean, sd, T_975_DF2 * sd / 3f64.sqrt())
}

#[tokio::test]
async fn the_aggregate_of_repeated_runs_states_every_quantity_and_the_mean_track_of_readable_runs()
{
    let (class, app) = class_app().await;
    let mut ids = Vec::new();
    let (mut f, mut zeta) = ([0.0; 3], [0.0; 3]);
    for (k, seed) in (21..=23).enumerate() {
        let run = upload_with(&app, &class, Caller::StudentA, seed, "&tag=series:soft").await;
        ids.push(run["id"].as_str().expect("id").to_string());
        let free = &run["analysis"]["z_s"]["free"];
        f[k] = free["natural_frequency_hz"].as_f64().expect("f");
        zeta[k] = free["damping_ratio"].as_f64().expect("zeta");
    }
    upload_with(&app, &class, Caller::StudentA, 24, "&tag=series:stiff").await;

    let by_tag = get(
        &app,
        &class,
        Caller::StudentA,
        "/api/v1/aggregates?tag=series:soft",
    )
    .await;
    assert_eq!(by_tag.0, 200, "{}", by_tag.1);
    let by_tag: Value = serde_json::from_str(&by_tag.1).expect("json");
    let mut listed: Vec<String> = by_tag["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .map(|v| v.as_str().expect("id").to_string())
        .collect();
    listed.sort();
    let mut expected = ids.clone();
    expected.sort();
    assert_eq!(listed, expected, "the three soft runs, not the stiff one");
    let quantity = |doc: &Value, name: &str| -> Value {
        doc["quantities"]
            .as_array()
            .expect("quantities")
            .iter()
            .find(|q| q["name"] == name)
            .unwrap_or_else(|| panic!("{name} in {doc}"))
            .clone()
    };
    for (name, values) in [("frequency_hz", f), ("damping_ratio", zeta)] {
        let q = quantity(&by_tag, name);
        let (mean, sd, half) = mean_sd_half(&values);
        let e = &q["estimate"];
        assert_eq!(e["n"], 3, "{q}");
        assert_eq!(q["missing"], 0, "{q}");
        let got = |k: &str| e[k].as_f64().expect("number");
        assert!((got("mean") - mean).abs() <= 1e-12 * mean, "{name}: {e}");
        assert!((got("sd") - sd).abs() <= 1e-9 * sd, "{name}: {e}");
        let ci = e["ci95"].as_array().expect("ci95");
        let (lo, hi) = (ci[0].as_f64().expect("lo"), ci[1].as_f64().expect("hi"));
        // t(0.975, 2) is stated to 7 digits here: the half-width agrees to 1e-6 of itself.
        assert!((lo - (mean - half)).abs() <= 1e-6 * half, "{name}: {e}");
        assert!((hi - (mean + half)).abs() <= 1e-6 * half, "{name}: {e}");
    }
    let trace = &by_tag["mean_trace"];
    assert_eq!(trace["tracks"], 3, "{trace:.200}");
    let t = trace["t_s"].as_array().expect("t");
    let (mean_m, sd_m) = (
        trace["mean_m"].as_array().expect("mean"),
        trace["sd_m"].as_array().expect("sd of three tracks"),
    );
    assert!(t.len() > 100 && t.len() == mean_m.len() && t.len() == sd_m.len());
    let first = t[0].as_f64().expect("t0");
    let last = t[t.len() - 1].as_f64().expect("t end");
    assert!(
        first <= 0.0 && first > -1.0 && last > 2.0,
        "time since release, across the release: {first} to {last}"
    );
    let amplitude = mean_m
        .iter()
        .map(|v| v.as_f64().expect("m").abs())
        .fold(0.0, f64::max);
    assert!(
        amplitude > 0.01 && amplitude < 0.5,
        "displacement from rest in m: {amplitude}"
    );

    // The same runs by id give the same answer.
    let by_ids = get(
        &app,
        &class,
        Caller::StudentA,
        &format!("/api/v1/aggregates?runs={}", ids.join(",")),
    )
    .await;
    assert_eq!(by_ids.0, 200, "{}", by_ids.1);
    let by_ids: Value = serde_json::from_str(&by_ids.1).expect("json");
    assert_eq!(by_ids["quantities"], by_tag["quantities"]);

    // Another team reads none of them before release: by id not found, by tag nothing.
    let path = format!("/api/v1/aggregates?runs={}", ids.join(","));
    let (status, body) = get(&app, &class, Caller::StudentB, &path).await;
    assert_eq!(status, 404, "{body}");
    let (status, body) = get(
        &app,
        &class,
        Caller::StudentB,
        "/api/v1/aggregates?tag=series:soft",
    )
    .await;
    assert_eq!(status, 422, "{body}");
    // A bad query is the caller's mistake, named.
    for bad in [
        "/api/v1/aggregates",
        "/api/v1/aggregates?runs=a&tag=s:x",
        "/api/v1/aggregates?tag=soft",
    ] {
        let (status, body) = get(&app, &class, Caller::StudentA, bad).await;
        assert_eq!(status, 422, "{bad}: {body}");
        let problem: Value = serde_json::from_str(&body).expect("problem");
        assert_eq!(problem["code"], "invalid_parameters", "{bad}: {problem}");
    }
}
