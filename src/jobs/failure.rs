//! Why a job did not succeed, and the text its row keeps for that.
//!
//! The stored text is what [`JobProblem::decode`] reads back: the English sentence for a
//! failure told in words alone, the problem document as JSON for one with members of its
//! own (the budget that ran out, the fields of a request that no longer passes its
//! checks). Every sentence written here has its pt-BR entry in the catalogue, so a job's
//! reason reads in the language of whoever asks; only the operator's part of an internal
//! fault (what failed inside the server) stays as the code wrote it.

use crate::analysis::identify::FitError;
use crate::model::budget::{Exceeded, Halted};
use crate::model::nonlinear::NonlinearError;
use crate::model::validation::ValidationError;
use crate::store::{CANCELLED_REASON, JobStatus};
use crate::wire::job_problem::JobProblem;

/// The kinds of job whose stored request is validated again when it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Study {
    Fit,
    Sweep,
}

impl Study {
    /// The sentence that leads the fields at fault.
    fn no_longer_applies(self) -> &'static str {
        match self {
            Self::Fit => "the fit no longer passes its checks",
            Self::Sweep => "the sweep no longer passes its checks",
        }
    }
}

/// Why a job did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// Its cancel was asked for.
    Cancelled,
    /// Stopped by the server's shutdown: queued again, to run after the next start.
    Interrupted,
    /// The job cannot be computed as asked, in words a student can act on.
    Failed(String),
    /// Its stored request no longer passes the checks it passed when it was queued (the
    /// server was restarted with lower limits, say): the fields at fault.
    Inapplicable(Study, ValidationError),
    /// A fault of the server, not of the request; the reason is for the operator.
    Internal(String),
    /// One of the job's budgets ran out.
    OverBudget(Exceeded),
}

impl Failure {
    /// A simulation whose samples left double precision.
    #[must_use]
    pub fn non_finite(channel: &str) -> Self {
        Self::Failed(format!(
            "the simulation produced non-finite {channel} values: the parameters are beyond \
             double precision"
        ))
    }

    /// The status and the text the job's row keeps; `None` for a job that goes back to
    /// the queue.
    #[must_use]
    pub fn record(&self) -> Option<(JobStatus, String)> {
        let failed = |text: String| Some((JobStatus::Failed, text));
        match self {
            Self::Cancelled => Some((JobStatus::Cancelled, CANCELLED_REASON.into())),
            Self::Interrupted => None,
            Self::Failed(reason) => failed(reason.clone()),
            Self::Inapplicable(study, errors) => {
                failed(JobProblem::with_fields(study.no_longer_applies(), errors).encode())
            }
            Self::Internal(reason) => failed(format!("internal error: {reason}")),
            Self::OverBudget(exceeded) => failed(JobProblem::budget_exceeded(exceeded).encode()),
        }
    }
}

impl From<Halted> for Failure {
    fn from(h: Halted) -> Self {
        match h {
            Halted::Cancelled => Self::Cancelled,
            Halted::OverBudget(e) => Self::OverBudget(e),
        }
    }
}

/// The nonlinear engine's reasons: the integrator's own are the student's to act on.
impl From<NonlinearError> for Failure {
    fn from(e: NonlinearError) -> Self {
        match e {
            NonlinearError::Cancelled => Self::Cancelled,
            NonlinearError::Integrator(e) => Self::Failed(e.to_string()),
            NonlinearError::OverBudget(e) => Self::OverBudget(e),
        }
    }
}

impl From<FitError> for Failure {
    fn from(e: FitError) -> Self {
        match e {
            FitError::Cancelled => Self::Cancelled,
            FitError::OverBudget(e) => Self::OverBudget(e),
            other @ (FitError::BadStart | FitError::Unsimulable) => Self::Failed(other.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::i18n::Language;
    use crate::model::budget::Resource;

    #[test]
    fn each_failure_is_recorded_with_its_status_and_read_back_as_its_problem() {
        let over = Exceeded {
            resource: Resource::Steps,
            limit: 10,
            needed: 11,
        };
        let cases = [
            (Failure::Cancelled, JobStatus::Cancelled, "job_cancelled"),
            (
                Failure::Failed("why".into()),
                JobStatus::Failed,
                "job_failed",
            ),
            (
                Failure::Internal("x".into()),
                JobStatus::Failed,
                "job_failed",
            ),
            (
                Failure::OverBudget(over),
                JobStatus::Failed,
                "budget_exceeded",
            ),
        ];
        for (failure, status, code) in cases {
            let (recorded, text) = failure.record().unwrap();
            assert_eq!(recorded, status);
            let problem = JobProblem::decode(&text, status == JobStatus::Cancelled);
            assert_eq!(problem.code, code, "{text}");
        }
        assert_eq!(Failure::Interrupted.record(), None);
        let (_, text) = Failure::Internal("the thread stopped".into())
            .record()
            .unwrap();
        assert_eq!(text, "internal error: the thread stopped");
    }

    #[test]
    fn a_request_that_no_longer_applies_keeps_its_fields_and_reads_in_portuguese() {
        let mut errors = ValidationError::single("/base/duration_s", "must be 1 to 10, got 12");
        errors
            .errors
            .push(crate::model::validation::FieldError::new(
                "/vary",
                "at most 3 tags",
            ));
        let (_, text) = Failure::Inapplicable(Study::Sweep, errors)
            .record()
            .unwrap();
        let problem = JobProblem::decode(&text, false);
        assert_eq!(problem.code, "job_failed");
        assert_eq!(
            problem.detail,
            "the sweep no longer passes its checks: /base/duration_s: must be 1 to 10, got 12; \
             /vary: at most 3 tags"
        );
        let pt = problem.clone().in_language(Language::PtBr);
        assert_eq!(
            pt.detail,
            "a varredura não passa mais nas verificações: /base/duration_s: deve ser de 1 a \
             10; recebido 12; /vary: no máximo 3 etiquetas"
        );
        let details: Vec<&str> = pt.errors.iter().map(|f| f.detail.as_str()).collect();
        assert_eq!(
            details,
            ["deve ser de 1 a 10; recebido 12", "no máximo 3 etiquetas"]
        );
        let pointers: Vec<&str> = pt.errors.iter().map(|f| f.pointer.as_str()).collect();
        assert_eq!(pointers, ["/base/duration_s", "/vary"]);
        // A field message the catalogue lacks leaves the whole problem in English.
        let mut odd = ValidationError::single("/x", "an untranslated message");
        odd.errors.push(crate::model::validation::FieldError::new(
            "/y",
            "at most 3 tags",
        ));
        let (_, text) = Failure::Inapplicable(Study::Fit, odd).record().unwrap();
        let english = JobProblem::decode(&text, false);
        assert_eq!(english.clone().in_language(Language::PtBr), english);
    }
}
