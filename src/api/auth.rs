//! Authentication: every request's credential becomes the [`Actor`] its handler acts as,
//! and every route's [`Rule`] is applied before the handler runs.
//!
//! - **Personal mode** (a database with no accounts, served on loopback only: see
//!   [`crate::app`]): every request acts as the local owner, as before accounts existed.
//! - **Class mode** (once the database has one account): `Authorization: Bearer qc_…`
//!   (an API token: format and checksum checked first, then one indexed lookup and a
//!   constant-time hash comparison) or the session cookie of the pages. A missing,
//!   malformed, unknown, expired or revoked credential is `401 unauthenticated` on any
//!   route that needs a caller; a cookie-borne change that is not same-origin is
//!   `403 cross_site`, and so is a personal server's change that a browser says another
//!   site's page made.
//!
//! The mode is read from the database at most once a second while it is personal, so the
//! first account created by `quartercar admin init` beside a running server takes effect
//! at once; a class database never goes back.

use super::AppState;
use super::error::ApiError;
use super::rules::{Rule, changes_state, rule_for};
use super::security::{is_cross_site, is_same_origin};
use crate::access::Actor;
use crate::service::IdentityError;
use crate::store::{Store, StoreError};
use axum::extract::{MatchedPath, Request, State};
use axum::http::{HeaderMap, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The session cookie's name over plain HTTP (loopback, or behind no TLS).
pub const SESSION_COOKIE: &str = "qc_session";
/// Its name when the server is reached over HTTPS: the `__Host-` prefix makes browsers
/// refuse it unless it is `Secure`, host-only and for `/`.
pub const SECURE_SESSION_COOKIE: &str = "__Host-qc_session";

/// Session lifetimes and the cookie's form.
#[derive(Debug, Clone)]
pub struct SessionConfig {
    /// A session unused this long ends.
    pub idle: Duration,
    /// A session ends this long after sign-in, however used.
    pub absolute: Duration,
    /// Whether the pages are served over HTTPS (`Secure` and `__Host-` cookie).
    pub secure: bool,
}

impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            idle: Duration::from_secs(2 * 3600),
            absolute: Duration::from_secs(12 * 3600),
            secure: false,
        }
    }
}

impl SessionConfig {
    #[must_use]
    pub fn cookie_name(&self) -> &'static str {
        if self.secure {
            SECURE_SESSION_COOKIE
        } else {
            SESSION_COOKIE
        }
    }
}

/// Whether the database has accounts, re-read at most once a second until it has.
#[derive(Debug)]
pub struct Mode {
    class: AtomicBool,
    checked: Mutex<Option<Instant>>,
}

const MODE_RECHECK: Duration = Duration::from_secs(1);

impl Mode {
    #[must_use]
    pub fn new(class: bool) -> Self {
        Self {
            class: AtomicBool::new(class),
            checked: Mutex::new(Some(Instant::now())),
        }
    }

    /// Whether the server is in class mode.
    ///
    /// # Errors
    /// Database errors.
    pub async fn is_class(&self, store: &Store) -> Result<bool, StoreError> {
        if self.class.load(Ordering::Relaxed) {
            return Ok(true);
        }
        let due = {
            let mut checked = self.checked.lock().unwrap_or_else(|e| e.into_inner());
            let due = checked.is_none_or(|at| at.elapsed() >= MODE_RECHECK);
            if due {
                *checked = Some(Instant::now());
            }
            due
        };
        if due && store.has_accounts().await? {
            self.class.store(true, Ordering::Relaxed);
            return Ok(true);
        }
        Ok(false)
    }
}

/// Why a credential was not accepted.
enum Refusal {
    /// No credential at all.
    Missing,
    /// A credential that is not one (malformed, unknown, expired, revoked).
    Invalid(&'static str),
    Store(StoreError),
}

impl From<StoreError> for Refusal {
    fn from(e: StoreError) -> Self {
        Self::Store(e)
    }
}

/// Applies the route's rule and resolves the caller into the request's extensions.
pub async fn authenticate(
    State(state): State<AppState>,
    matched: Option<MatchedPath>,
    mut request: Request,
    next: Next,
) -> Response {
    let Some(path) = matched.as_ref().map(MatchedPath::as_str) else {
        // No route matched: the fallback answers 404 or 405.
        return next.run(request).await;
    };
    let method = request.method().clone();
    let Some(rule) = rule_for(&method, path, super::pages::is_page(path)) else {
        tracing::error!(%method, path, "a route without an access rule was called");
        return ApiError::forbidden("this route has no access rule").into_response();
    };
    let resolved = resolve(&state, request.headers()).await;
    let actor = match resolved {
        Ok(actor) => actor,
        Err(Refusal::Store(e)) => return ApiError::from(e).into_response(),
        Err(_) if rule == Rule::Public => return next.run(request).await,
        Err(Refusal::Missing) => {
            return ApiError::unauthenticated("sign in, or send an API token").into_response();
        }
        Err(Refusal::Invalid(why)) => return ApiError::unauthenticated(why).into_response(),
    };
    if rule == Rule::Person && matches!(actor, Actor::Bench(_)) {
        return ApiError::forbidden("a team bench token cannot do this; sign in as a person")
            .into_response();
    }
    if changes_state(&method) {
        let headers = request.headers();
        let refusal = if actor.uses_cookie() && !is_same_origin(headers) {
            Some("a change carried by the session cookie must come from this server's own pages")
        } else if actor == Actor::LocalOwner && is_cross_site(headers) {
            Some(
                "a change must come from this server's own pages or from a script, not from \
                 another site's page",
            )
        } else {
            None
        };
        if let Some(detail) = refusal {
            let status = axum::http::StatusCode::FORBIDDEN;
            return ApiError::new(status, "cross_site", "Cross-site request", detail)
                .into_response();
        }
    }
    request.extensions_mut().insert(actor);
    next.run(request).await
}

/// The caller of a request with these headers.
async fn resolve(state: &AppState, headers: &HeaderMap) -> Result<Actor, Refusal> {
    let store = state.service.store();
    if !state.auth.mode.is_class(store).await? {
        return Ok(Actor::LocalOwner);
    }
    if let Some(value) = headers.get(header::AUTHORIZATION) {
        let text = value
            .to_str()
            .ok()
            .and_then(|v| v.strip_prefix("Bearer "))
            .ok_or(Refusal::Invalid(
                "the Authorization header must be `Bearer qc_…`",
            ))?;
        return state
            .service
            .token_actor(text.trim())
            .await
            .map_err(identity_refusal);
    }
    let config = &state.auth.sessions;
    if let Some(secret) = cookie(headers, config.cookie_name()) {
        return state
            .service
            .cookie_actor(secret, config.idle)
            .await
            .map_err(identity_refusal);
    }
    Err(Refusal::Missing)
}

fn identity_refusal(e: IdentityError) -> Refusal {
    match e {
        IdentityError::Refused(why) => Refusal::Invalid(why),
        IdentityError::Store(e) => Refusal::Store(e),
    }
}

/// The value of cookie `name` in the request's `Cookie` headers.
#[must_use]
pub fn cookie<'h>(headers: &'h HeaderMap, name: &str) -> Option<&'h str> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}
