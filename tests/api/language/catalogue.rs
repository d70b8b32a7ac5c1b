//! Every entry of the pt-BR catalogue translates a message the server writes.
//!
//! Batteries of requests (a personal server, one without workers and with small limits, a
//! class) are each sent in English and in Portuguese: the two answers must agree in all
//! but their words, the Portuguese one must be translated, and the entry the catalogue
//! chose for each English message is noted. Messages no request can provoke (a locked
//! database, a full disk, a fault of the server, a request or body out of time) are
//! rendered from the errors the server makes of them. Every entry must have been chosen for some message: an entry whose English
//! drifted from what the code writes fails here.

use super::case::{Case, Problem};
use crate::helpers::TestApp;
use quartercar::api::error::ApiError;
use quartercar::api::{extract, health};
use quartercar::i18n::Language;
use quartercar::i18n::catalogue::PT_BR;
use quartercar::i18n::lookup::find;
use quartercar::store::StoreError;
use std::collections::BTreeSet;

/// What the batteries found: the English messages, and what was wrong.
#[derive(Default)]
pub struct Report {
    pub messages: Vec<String>,
    pub failures: Vec<String>,
}

impl Report {
    /// Checks that `pt` is `en` translated, and notes the English messages.
    pub fn compare(&mut self, what: &str, en: &Problem, pt: &Problem) {
        let short = |p: &Problem| p.body.to_string().chars().take(400).collect::<String>();
        let mut fail = |why: &str| {
            self.failures.push(format!(
                "{what}: {why}\n  en: {}\n  pt: {}",
                short(en),
                short(pt)
            ));
        };
        if en.status < 400 || en.content_type != "application/problem+json" {
            fail("not a problem");
            return;
        }
        if en.language != "en" || pt.language != "pt-BR" {
            fail(&format!(
                "Content-Language {} and {}",
                en.language, pt.language
            ));
        }
        if ![en, pt]
            .iter()
            .all(|p| p.vary.to_ascii_lowercase().contains("accept-language"))
        {
            fail("no Vary: Accept-Language");
        }
        if (pt.status, pt.invariant()) != (en.status, en.invariant()) {
            fail("not the same problem in both languages");
        }
        let (pt_fields, en_fields) = (pt.field_details(), en.field_details());
        if pt.detail() == en.detail()
            || pt_fields.len() != en_fields.len()
            || pt_fields.iter().zip(&en_fields).any(|(p, e)| p == e)
        {
            fail("a detail left untranslated");
        }
        self.messages.extend(en.messages());
    }
}

/// Sends each case in English and in Portuguese and compares the answers.
pub async fn check_cases(app: &TestApp, cases: &[Case], report: &mut Report) {
    for case in cases {
        let en = case.send(app, "en").await;
        let pt = case.send(app, "pt-BR").await;
        report.compare(&format!("{} {}", case.method, case.path), &en, &pt);
    }
}

/// The problem document the server renders for `error` in `language`.
async fn rendered(error: ApiError, language: Language) -> Problem {
    use axum::response::IntoResponse as _;
    let response = error.render(language).into_response();
    let header = |name: &str| {
        response
            .headers()
            .get_all(name)
            .iter()
            .map(|v| v.to_str().expect("ascii").to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (content_type, language, vary) = (
        header("content-type"),
        header("content-language"),
        header("vary"),
    );
    let status = response.status().as_u16();
    let bytes = axum::body::to_bytes(response.into_body(), usize::MAX)
        .await
        .expect("a body");
    Problem {
        status,
        content_type,
        language,
        vary,
        body: serde_json::from_slice(&bytes).expect("JSON"),
    }
}

/// Makes an error the server answers with.
type MakeError = fn() -> ApiError;

#[tokio::test]
async fn every_catalogue_entry_translates_a_message_the_server_writes() {
    let mut report = Report::default();
    super::personal_cases::check(&mut report).await;
    super::limits_cases::check(&mut report).await;
    super::class_cases::check(&mut report).await;
    super::connection_cases::check(&mut report).await;
    super::job_cases::check(&mut report).await;
    let unprovoked: [(&str, MakeError); 9] = [
        ("a locked database", || ApiError::from(StoreError::Busy)),
        ("a database out of reach", || {
            ApiError::from(StoreError::Unavailable)
        }),
        ("a commit cut off", || {
            ApiError::from(StoreError::Unconfirmed)
        }),
        ("a missing row", || ApiError::from(StoreError::NotFound)),
        ("a fault of the server", ApiError::internal),
        ("a full disk", || ApiError::from(StoreError::Full)),
        ("not ready on a full disk", health::not_ready_while_full),
        ("a request not answered in time", quartercar::api::timed_out),
        ("a body that stopped arriving", extract::body_timeout),
    ];
    for (what, error) in unprovoked {
        let (en, pt) = (
            rendered(error(), Language::En).await,
            rendered(error(), Language::PtBr).await,
        );
        report.compare(what, &en, &pt);
    }
    let chosen: BTreeSet<usize> = report
        .messages
        .iter()
        .filter_map(|m| find(m).map(|(index, _)| index))
        .collect();
    let unused: Vec<&str> = PT_BR
        .iter()
        .enumerate()
        .filter(|(index, _)| !chosen.contains(index))
        .map(|(_, entry)| entry.en)
        .collect();
    assert!(
        report.failures.is_empty(),
        "{} answers are not as they should be:\n{}",
        report.failures.len(),
        report.failures.join("\n")
    );
    assert!(
        unused.is_empty(),
        "entries chosen for no message the server wrote (has the English changed?): {unused:#?}"
    );
}
