//! Why a job did not succeed, in the reader's language: jobs cancelled, over a budget,
//! left without their experiment and no longer passing their checks are read in English
//! and in Portuguese through every view that shows the reason (the job, its run, the fit,
//! the sweep), and the two documents must agree in all but the reason's words. Failures
//! no request can provoke on this server (the integrator's, non-finite samples, a fit
//! that cannot start, an internal fault) are recorded from the errors the code makes and
//! read back as a job's stored reason is.

use super::catalogue::Report;
use crate::helpers::{TestApp, harmonic_request, release_track, spawn_app_with, table1};
use quartercar::analysis::identify::FitError;
use quartercar::i18n::Language;
use quartercar::jobs::failure::{Failure, Study};
use quartercar::model::budget::Budget;
use quartercar::model::dopri::DopriError;
use quartercar::model::nonlinear::NonlinearError;
use quartercar::model::validation::{Checker, ValidationError};
use quartercar::wire::job_problem::JobProblem;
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
    let fields = |doc: &Value| -> Vec<String> {
        doc["problem"]["errors"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|f| f["detail"].as_str().map(str::to_string))
            .collect()
    };
    let (en_fields, pt_fields) = (fields(&en), fields(&pt));
    if en_fields.iter().zip(&pt_fields).any(|(e, p)| e == p) {
        fail("a field's message left untranslated");
    }
    let without_reason = |doc: &Value| {
        let mut doc = doc.clone();
        doc["error"] = Value::Null;
        doc["problem"]["detail"] = Value::Null;
        if let Some(errors) = doc["problem"]["errors"].as_array_mut() {
            for field in errors {
                field["detail"] = Value::Null;
            }
        }
        doc
    };
    if without_reason(&en) != without_reason(&pt) {
        fail("not the same document in both languages");
    }
    report.messages.extend(messages_of(&en_reason, en_fields));
}

/// The catalogue's messages in a reason: itself, or with fields at fault, the sentence
/// that leads them and each field's message.
fn messages_of(reason: &str, fields: Vec<String>) -> Vec<String> {
    if fields.is_empty() {
        return vec![reason.to_string()];
    }
    let lead = reason.split_once(": ").map_or(reason, |(lead, _)| lead);
    std::iter::once(lead.to_string()).chain(fields).collect()
}

/// Reads the text a job's row keeps for `failure` in both languages, as the views do.
fn compare_recorded(what: &str, failure: Failure, report: &mut Report) {
    let Some((status, text)) = failure.record() else {
        report.failures.push(format!("{what}: nothing recorded"));
        return;
    };
    let cancelled = status == quartercar::store::JobStatus::Cancelled;
    let en = JobProblem::decode(&text, cancelled).in_language(Language::En);
    let pt = JobProblem::decode(&text, cancelled).in_language(Language::PtBr);
    let field_details =
        |p: &JobProblem| -> Vec<String> { p.errors.iter().map(|f| f.detail.clone()).collect() };
    let (en_fields, pt_fields) = (field_details(&en), field_details(&pt));
    if en.detail == pt.detail || en_fields.iter().zip(&pt_fields).any(|(e, p)| e == p) {
        report.failures.push(format!(
            "{what}: left untranslated\n  en: {en:?}\n  pt: {pt:?}"
        ));
    }
    report.messages.extend(messages_of(&en.detail, en_fields));
}

/// A validation error as the request checks make it.
fn checked(pointer: &str, value: f64) -> ValidationError {
    let mut checker = Checker::new();
    checker.positive(pointer, value);
    checker.finish(()).expect_err("a field at fault")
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

    // A sweep queued for 10 001 samples a point, run by a server restarted with a limit
    // of 5 000: it fails naming the field at fault.
    let waiting = spawn_app_with(|c| c.workers = 0).await;
    let sweep = json!({
        "base": {
            "params": table1(),
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 10, "sample_rate_hz": 1000
        },
        "vary": {"k_s": [100, 200]}
    });
    let (status, queued) = waiting.post_json("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{queued}");
    let database = waiting.database.clone();
    let dir = waiting.stop().await;
    let strict = crate::helpers::start_app_at_database(dir, &database, |c| {
        c.max_samples = 5_000;
    })
    .await;
    let sweep_link = queued["links"]["self"].as_str().unwrap().to_string();
    let done = strict.follow(&sweep_link).await;
    assert_eq!(done["status"], "failed", "{done}");
    assert!(
        done["problem"]["errors"][0]["pointer"]
            .as_str()
            .is_some_and(|p| p.starts_with("/base")),
        "{done}"
    );
    compare(&strict, &sweep_link, report).await;
    compare(&strict, &job_link(&done), report).await;

    let unprovoked = [
        (
            "an integrator's step below round-off",
            Failure::from(NonlinearError::Integrator(DopriError::StepUnderflow {
                t_s: 0.25,
            })),
        ),
        (
            "an integrator out of steps",
            Failure::from(NonlinearError::Integrator(DopriError::TooManySteps {
                steps: 5_000_000,
            })),
        ),
        (
            "an integrator's state leaving the numbers",
            Failure::from(NonlinearError::Integrator(DopriError::NonFinite {
                t_s: 1.5,
            })),
        ),
        (
            "samples beyond double precision",
            Failure::non_finite("z_s"),
        ),
        ("a fit that cannot start", Failure::from(FitError::BadStart)),
        (
            "a fit that ends unsimulable",
            Failure::from(FitError::Unsimulable),
        ),
        (
            "a fit that no longer passes its checks",
            Failure::Inapplicable(Study::Fit, checked("/model/k_s", -1.0)),
        ),
        (
            "a fault of the server",
            Failure::Internal("the computing thread stopped".into()),
        ),
    ];
    for (what, failure) in unprovoked {
        compare_recorded(what, failure, report);
    }
}
