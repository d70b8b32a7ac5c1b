//! Why a use case did not do what was asked, in terms of the request (the API maps each
//! to a status and a stable problem code; the CLI prints it).

use crate::access::Denial;
use crate::ingest::{ImplausibleUnit, IngestError};
use crate::model::validation::ValidationError;
use crate::store::{RunStatus, StoreError};

/// The failures of the use cases.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// No resource of that kind with that id (or one the actor may not see).
    #[error("no {what} with that id")]
    NotFound {
        what: &'static str,
        /// The id at fault, where a request names several.
        id: Option<String>,
    },
    /// Fields of a body that failed validation, with their JSON pointers.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// A query parameter (or one member of a request naming runs) at fault.
    #[error("{detail}")]
    BadParameter {
        parameter: &'static str,
        detail: String,
        /// The run at fault, where a request names several.
        run: Option<String>,
    },
    /// The run has no samples yet.
    #[error("the run is {}; samples exist once it has succeeded", status.name())]
    NotReady { status: RunStatus },
    /// A sweep's table asked for before the sweep succeeded.
    #[error("the sweep is {}; its table exists once it has succeeded", status.name())]
    NoTable { status: RunStatus },
    /// The job has already finished, so it cannot be cancelled.
    #[error("the job has already {}", status.name())]
    JobFinished { status: RunStatus },
    /// Compared runs share no time span.
    #[error("{0}")]
    NoOverlap(String),
    /// A channel whose spectrum cannot be computed.
    #[error("channel {channel}: {detail}")]
    NoSpectrum {
        channel: &'static str,
        detail: String,
        code: &'static str,
    },
    /// An uploaded file the parser refused.
    #[error(transparent)]
    Ingest(#[from] IngestError),
    /// A position column that does not fit the bench in the unit assumed, with no unit
    /// stated and no `force`: nothing was stored.
    #[error(
        "{}. State the unit (`units`, e.g. units={}), or send force=true to store the numbers as they are",
        .0[0].message(),
        .0[0].likely_unit.map_or("m", |u| u.symbol())
    )]
    ImplausibleUnits(Vec<ImplausibleUnit>),
    /// A roster that was refused, with its line at fault: nothing was stored.
    #[error(transparent)]
    Roster(#[from] crate::access::roster::RosterError),
    /// A sign-in with an unknown username or a wrong password (never saying which).
    #[error("unknown username or wrong password")]
    BadCredentials,
    /// The caller sees the resource (or the use case) but may not do this.
    #[error("{0}")]
    Forbidden(String),
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A fault of the server itself (logged, answered generically).
    #[error("internal: {0}")]
    Internal(String),
}

impl ServiceError {
    /// A bad query parameter.
    pub(crate) fn parameter(parameter: &'static str, detail: impl Into<String>) -> Self {
        Self::BadParameter {
            parameter,
            detail: detail.into(),
            run: None,
        }
    }

    /// Maps a refusal of the access policy: what the caller may not see is "no `what`".
    pub(crate) fn denied(what: &'static str) -> impl Fn(Denial) -> Self {
        move |d| match d {
            Denial::Hidden => Self::NotFound { what, id: None },
            Denial::Forbidden(reason) => Self::Forbidden(reason),
        }
    }

    /// Maps the store's `NotFound` to "no `what`".
    pub(crate) fn not_found(what: &'static str) -> impl Fn(StoreError) -> Self {
        move |e| match e {
            StoreError::NotFound => Self::NotFound { what, id: None },
            other => Self::Store(other),
        }
    }
}
