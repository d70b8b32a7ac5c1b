//! Why a job did not succeed, in the reader's language: jobs cancelled, over a budget and
//! left without their experiment are read in English and in Portuguese through every
//! view that shows the reason (the job, its run, the fit), and the two documents must
//! agree in all but the reason's words.

use super::catalogue::Report;
use crate::helpers::{TestApp, harmonic_request, release_track, spawn_app_with, table1};
use quartercar::model::budget::Budget;
use serde_json::{Value, json};

/// `GET path` with `Accept-Language: language`: the JSON document.
async fn read(app: &TestApp, path: &str, language: &str) -> Value {
    let response = app
        .client
        .get(app.url(path))
        .header("accept-language", language)
        .send()
        .await
        .expect("the server answers");
    assert_eq!(response.status().as_u16(), 200, "{path}");
    let vary: Vec<&str> = response
        .headers()
        .get_all("vary")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .collect();
    assert!(
        vary.iter().any(|v| v.contains("accept-language")),
        "{path}: Vary {vary:?}"
    );
    response.json().await.expect("JSON")
}

/// Reads `path` in both languages and checks that the Portuguese document is the English
/// one with its reason translated, noting the English reason.
async fn compare(app: &TestApp, path: &str, report: &mut Report) {
    let (en, pt) = (read(app, path, "en").await, read(app, path, "pt-BR").await);
    let mut fail = |why: &str| {
        report
            .failures
            .push(format!("GET {path}: {why}\n  en: {en}\n  pt: {pt}"));
    };
    let reason = |doc: &Value| doc["problem"]["detail"].as_str().map(str::to_string);
    let (Some(en_reason), Some(pt_reason)) = (reason(&en), reason(&pt)) else {
        fail("no problem");
        return;
    };
    if en["error"] != en_reason.as_str() || pt["error"] != pt_reason.as_str() {
        fail("`error` is not the problem's detail");
    }
    if en_reason == pt_reason {
        fail("the reason left untranslated");
    }
    let without_reason = |doc: &Value| {
        let mut doc = doc.clone();
        doc["error"] = Value::Null;
        doc["problem"]["detail"] = Value::Null;
        doc
    };
    if without_reason(&en) != without_reason(&pt) {
        fail("not the same document in both languages");
    }
    report.messages.push(en_reason);
}

/// The job's link, after `doc` ended.
fn job_link(doc: &Value) -> String {
    doc["links"]["job"]
        .as_str()
        .or(doc["links"]["self"].as_str())
        .expect("a link")
        .to_string()
}

pub async fn check(report: &mut Report) {
    // Cancelled while queued: the job and its run say why.
    let idle = spawn_app_with(|c| c.workers = 0).await;
    let (status, run) = idle
        .post_json("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(status, 202, "{run}");
    let job = job_link(&run);
    let (status, body) = idle.delete(&job).await;
    assert!(status == 200 || status == 202, "{status} {body}");
    let run_link = format!("/api/v1/runs/{}", run["id"].as_str().unwrap());
    compare(&idle, &job, report).await;
    compare(&idle, &run_link, report).await;

    // Over its step budget: the job and its run say which, and how to ask for less.
    let tight = spawn_app_with(|c| {
        c.job_budget = Budget {
            steps: 1_000,
            ..Budget::default()
        };
    })
    .await;
    let run = tight
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(run["status"], "failed", "{run}");
    compare(&tight, &job_link(&run), report).await;
    compare(
        &tight,
        &format!("/api/v1/runs/{}", run["id"].as_str().unwrap()),
        report,
    )
    .await;

    // A fit whose experiment was deleted while it waited.
    let (t, z) = release_track(0.0, 0.7e-3, 1);
    let experiment = idle.upload_track(&t, &z).await;
    let fit = json!({"experiment": experiment, "model": table1(),
        "free": ["k_s", "c_s", "offset", "t0", "z0"]});
    let (status, queued) = idle.post_json("/api/v1/fits", &fit).await;
    assert_eq!(status, 202, "{queued}");
    let (status, body) = idle.delete(&format!("/api/v1/runs/{experiment}")).await;
    assert_eq!(status, 204, "{body}");
    let database = idle.database.clone();
    let dir = idle.stop().await;
    let working = crate::helpers::start_app_at_database(dir, &database, |_| {}).await;
    let fit_link = queued["links"]["self"].as_str().unwrap().to_string();
    let done = working.follow(&fit_link).await;
    assert_eq!(done["status"], "failed", "{done}");
    compare(&working, &fit_link, report).await;
    compare(&working, &job_link(&done), report).await;
}
