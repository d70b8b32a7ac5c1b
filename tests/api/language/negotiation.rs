//! The language of a problem follows `Accept-Language`: pt-BR and pt give Portuguese,
//! English is the default and the fallback, qualities are respected; the code, title,
//! status and pointers never change, and the headers say which language the detail is in.

use super::case::{Case, Problem, post};
use crate::helpers::{TestApp, harmonic_request, spawn_app, table1};
use quartercar::i18n::{Language, translate};
use serde_json::json;

/// A simulation with two fields at fault: a negative spring rate and duration.
fn bad_simulation() -> Case {
    let mut body = harmonic_request();
    body["params"]["k_s"] = json!(-200);
    body["duration_s"] = json!(-1);
    post("/api/v1/simulations", &body)
}

async fn answer(app: &TestApp, case: &Case, accept_language: Option<&str>) -> Problem {
    match accept_language {
        Some(value) => case.send(app, value).await,
        None => {
            // `send` always names a language; an empty value names none.
            case.send(app, "").await
        }
    }
}

const ENGLISH: &str = "/params/k_s: must be a finite number > 0, got -200; \
    /duration_s: must be a finite number > 0, got -1";
const PORTUGUESE: &str = "/params/k_s: deve ser um número finito > 0; recebido -200; \
    /duration_s: deve ser um número finito > 0; recebido -1";

#[tokio::test]
async fn a_bad_simulation_is_explained_in_the_language_asked_for() {
    let app = spawn_app().await;
    let case = bad_simulation();
    let english = answer(&app, &case, None).await;
    assert_eq!(english.status, 422, "{}", english.body);
    assert_eq!(english.body["code"], "invalid_parameters");
    assert_eq!(english.body["title"], "Invalid parameters");
    assert_eq!(english.body["pointer"], "/params/k_s");
    assert_eq!(english.detail(), ENGLISH);
    assert_eq!(english.language, "en");
    assert!(
        english
            .vary
            .to_ascii_lowercase()
            .contains("accept-language")
    );

    let portuguese = answer(&app, &case, Some("pt-BR")).await;
    assert_eq!(portuguese.detail(), PORTUGUESE, "{}", portuguese.body);
    assert_eq!(portuguese.language, "pt-BR");
    assert!(
        portuguese
            .vary
            .to_ascii_lowercase()
            .contains("accept-language")
    );
    assert_eq!(
        portuguese.field_details(),
        [
            "deve ser um número finito > 0; recebido -200",
            "deve ser um número finito > 0; recebido -1"
        ]
    );
    assert_eq!(
        (portuguese.status, portuguese.invariant()),
        (english.status, english.invariant()),
        "code, title, status, pointer and field pointers are the same"
    );
    let pointers: Vec<&str> = portuguese.body["errors"]
        .as_array()
        .expect("errors")
        .iter()
        .map(|e| e["pointer"].as_str().expect("pointer"))
        .collect();
    assert_eq!(pointers, ["/params/k_s", "/duration_s"]);

    for (value, language) in [
        ("en", "en"),
        ("en-US", "en"),
        ("pt", "pt-BR"),
        ("pt-PT", "pt-BR"),
        ("de-DE", "en"),
        ("fr, ja;q=0.5", "en"),
        ("*", "en"),
        ("pt-BR;q=0.9, en;q=0.8", "pt-BR"),
        ("en;q=0.8, pt-BR;q=0.9", "pt-BR"),
        ("pt-BR;q=0.5, en", "en"),
        ("de, pt;q=0.1", "pt-BR"),
        ("pt;q=0, en;q=0.1", "en"),
        ("pt-BR;q=nonsense", "en"),
    ] {
        let a = answer(&app, &case, Some(value)).await;
        assert_eq!(a.language, language, "Accept-Language: {value}");
        let expected = if language == "en" {
            ENGLISH
        } else {
            PORTUGUESE
        };
        assert_eq!(a.detail(), expected, "Accept-Language: {value}");
    }
}

#[tokio::test]
async fn a_problem_is_translated_whole_or_left_in_english() {
    let app = spawn_app().await;
    // One field the catalogue translates, one it does not.
    assert!(
        translate("must be 2 to 10000", Language::PtBr).is_none(),
        "this test needs a message without a translation"
    );
    let case = post(
        "/api/v1/modal",
        &json!({"params": table1(), "f_min_hz": -1, "points": 1}),
    );
    let a = answer(&app, &case, Some("pt-BR")).await;
    assert_eq!(a.status, 422, "{}", a.body);
    assert_eq!(a.language, "en", "{}", a.body);
    assert_eq!(
        a.field_details(),
        [
            "must be between 0.000001 and 1000000, got -1",
            "must be 2 to 10000"
        ]
    );
}

#[tokio::test]
async fn answers_that_are_not_problems_carry_no_language() {
    let app = spawn_app().await;
    let r = app
        .client
        .get(app.url("/api/v1/runs"))
        .header("accept-language", "pt-BR")
        .send()
        .await
        .expect("runs");
    assert_eq!(r.status().as_u16(), 200);
    assert!(r.headers().get("content-language").is_none());
}
