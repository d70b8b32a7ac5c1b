//! Why a job (or its run) did not succeed, as a problem document (RFC 9457 members).
//!
//! A job's stored `error` is either plain text (most failures) or, for a failure with a
//! code of its own such as `budget_exceeded`, this document encoded as JSON. Views read
//! both: `error` is always the human detail, `problem` the document, with the code
//! `job_failed` or `job_cancelled` when the stored text has none.
//!
//! A job whose stored request no longer passes its checks lists the fields at fault in
//! `errors`, as a `422` does; its detail is a leading sentence, `: `, and the fields'
//! messages each after its pointer (as [`summary`] joins them), and it is translated as
//! those pieces are.

use crate::i18n::{Language, translate};
use crate::model::budget::{Exceeded, Resource};
use crate::model::validation::{ValidationError, summary};
use serde::{Deserialize, Serialize};

/// One field at fault: its JSON pointer in the job's request and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct JobFieldProblem {
    pub pointer: String,
    /// In the request's language where the catalogue has the message, else in English.
    pub detail: String,
}

/// Why a job did not succeed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct JobProblem {
    /// `/docs/problems#CODE`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Stable machine code: `budget_exceeded`, `job_failed` or `job_cancelled`.
    pub code: String,
    pub title: String,
    /// In the request's language where the catalogue has the message, else in English.
    pub detail: String,
    /// The budget that ran out (`budget_exceeded`): `steps`, `evaluations`, `memory`
    /// or `wall_time`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<String>,
    /// Its limit, in its unit (steps, evaluations, bytes, seconds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<u64>,
    /// What the work needed at least, in the same unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub needed: Option<u64>,
    /// The server setting that raises the limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub setting: Option<String>,
    /// The fields at fault of a request that no longer passes its checks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<JobFieldProblem>,
}

/// The `serve` flag that sets the limit of `resource`.
fn setting(resource: Resource) -> &'static str {
    match resource {
        Resource::Steps => "--job-max-steps",
        Resource::Evaluations => "--job-max-evaluations",
        Resource::Memory => "--job-max-memory-mib",
        Resource::WallTime => "--job-max-seconds",
    }
}

impl JobProblem {
    fn plain(code: &str, title: &str, detail: &str) -> Self {
        Self {
            kind: format!("/docs/problems#{code}"),
            code: code.into(),
            title: title.into(),
            detail: detail.into(),
            budget: None,
            limit: None,
            needed: None,
            setting: None,
            errors: Vec::new(),
        }
    }

    /// A `job_failed` problem whose detail is `lead` followed by the fields of `errors`.
    #[must_use]
    pub fn with_fields(lead: &str, errors: &ValidationError) -> Self {
        Self {
            errors: errors
                .errors
                .iter()
                .map(|f| JobFieldProblem {
                    pointer: f.pointer.clone(),
                    detail: f.message.clone(),
                })
                .collect(),
            ..Self::plain("job_failed", "Job failed", &format!("{lead}: {errors}"))
        }
    }

    /// The fields' messages joined after their pointers, as the detail ends with them.
    fn fields(&self, messages: &[String]) -> String {
        summary(
            self.errors
                .iter()
                .zip(messages)
                .map(|(f, m)| (f.pointer.as_str(), m.as_str())),
        )
    }

    /// The problem of a job over one of its budgets.
    #[must_use]
    pub fn budget_exceeded(e: &Exceeded) -> Self {
        let flag = setting(e.resource);
        Self {
            budget: Some(e.resource.name().into()),
            limit: Some(e.limit),
            needed: Some(e.needed),
            setting: Some(flag.into()),
            ..Self::plain(
                "budget_exceeded",
                "Job budget exceeded",
                &format!(
                    "{e}; the job was stopped. Ask for less (a shorter run, fewer free \
                     parameters, tighter bounds or better start values), or raise the \
                     limit with `serve {flag}`"
                ),
            )
        }
    }

    /// The problem with its detail in `language`, where the catalogue has the message
    /// (the detail stays as written otherwise; codes, titles and numbers never change).
    #[must_use]
    pub fn in_language(mut self, language: Language) -> Self {
        if self.errors.is_empty() {
            if let Some(detail) = translate(&self.detail, language) {
                self.detail = detail;
            }
            return self;
        }
        // With fields, the lead and every field's message must translate, or nothing is.
        let english: Vec<String> = self.errors.iter().map(|f| f.detail.clone()).collect();
        let lead = self
            .detail
            .strip_suffix(self.fields(&english).as_str())
            .and_then(|lead| lead.strip_suffix(": "))
            .and_then(|lead| translate(lead, language));
        let messages: Option<Vec<String>> =
            english.iter().map(|m| translate(m, language)).collect();
        if let (Some(lead), Some(messages)) = (lead, messages) {
            self.detail = format!("{lead}: {}", self.fields(&messages));
            for (field, message) in self.errors.iter_mut().zip(messages) {
                field.detail = message;
            }
        }
        self
    }

    /// The text stored as the job's error.
    #[must_use]
    pub fn encode(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|_| self.detail.clone())
    }

    /// The problem of a stored error: its document when it is one, else a `job_failed`
    /// (or `job_cancelled`) problem whose detail is the text.
    #[must_use]
    pub fn decode(stored: &str, cancelled: bool) -> Self {
        if stored.starts_with('{')
            && let Ok(p) = serde_json::from_str::<Self>(stored)
        {
            return p;
        }
        if cancelled {
            Self::plain("job_cancelled", "Job cancelled", stored)
        } else {
            Self::plain("job_failed", "Job failed", stored)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_budget_problem_survives_storage_and_plain_text_becomes_job_failed() {
        let e = Exceeded {
            resource: Resource::Memory,
            limit: 512 << 20,
            needed: 3_566_000_000,
        };
        let p = JobProblem::budget_exceeded(&e);
        let back = JobProblem::decode(&p.encode(), false);
        assert_eq!(back, p);
        assert_eq!(back.code, "budget_exceeded");
        assert_eq!(back.budget.as_deref(), Some("memory"));
        assert!(
            back.detail.contains("--job-max-memory-mib"),
            "{}",
            back.detail
        );
        let plain = JobProblem::decode("the experiment is gone", false);
        assert_eq!(
            (plain.code.as_str(), plain.detail.as_str()),
            ("job_failed", "the experiment is gone")
        );
        assert_eq!(JobProblem::decode("{not json", true).code, "job_cancelled");
    }

    #[test]
    fn every_budget_problem_reads_in_portuguese_with_its_numbers_and_setting() {
        let resources = [
            (Resource::Steps, "passos do integrador"),
            (Resource::Evaluations, "avaliações do modelo"),
            (Resource::Memory, "bytes"),
            (Resource::WallTime, "segundos"),
        ];
        for (resource, unit) in resources {
            let e = Exceeded {
                resource,
                limit: 1_000,
                needed: 1_234,
            };
            let english = JobProblem::budget_exceeded(&e);
            let pt = english.clone().in_language(Language::PtBr);
            assert!(pt.detail.starts_with("a tarefa esgotou"), "{}", pt.detail);
            assert!(pt.detail.contains(&format!("1234 {unit}")), "{}", pt.detail);
            assert!(pt.detail.contains("o limite é 1000"), "{}", pt.detail);
            assert!(pt.detail.contains(setting(resource)), "{}", pt.detail);
            assert_eq!(
                (&pt.code, &pt.title, pt.needed),
                (&english.code, &english.title, english.needed)
            );
            assert_eq!(english.clone().in_language(Language::En), english);
        }
        // A message the catalogue lacks stays as written.
        let plain = JobProblem::decode("an unforeseen reason", false);
        assert_eq!(plain.clone().in_language(Language::PtBr), plain);
    }
}
