//! Who may call each route: one explicit rule per route and method, checked before the
//! handler runs. A route without a rule answers `403` (and is logged): nothing is open by
//! accident, and the route × caller test fails for a route added without its rule.
//!
//! The rule only says what kind of caller may reach the handler; what that caller may do
//! to the resource it names (another team's run, a course it is not in) is the access
//! policy's, applied by the use case.

use axum::http::Method;

/// What a route requires of its caller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Anyone, with or without a credential: the pages' HTML and assets, the API
    /// documents, the health check, signing in.
    Public,
    /// An identified caller of any kind (in personal mode: the local owner); the use case
    /// decides per resource.
    Caller,
    /// A person (a page session or their own token), not a team bench token: the account
    /// and the course's administration.
    Person,
}

use Rule::{Caller, Person, Public};

/// Every route of `/api/v1` and the service with its rule, by method and the path as the
/// router matches it.
pub const API_RULES: &[(&str, &str, Rule)] = &[
    ("GET", "/healthz", Public),
    ("GET", "/readyz", Public),
    ("GET", "/api/v1/openapi.json", Public),
    ("POST", "/api/v1/simulations", Caller),
    ("GET", "/api/v1/runs", Caller),
    ("GET", "/api/v1/runs/{id}", Caller),
    ("DELETE", "/api/v1/runs/{id}", Caller),
    ("GET", "/api/v1/runs/{id}/samples", Caller),
    ("GET", "/api/v1/runs/{id}/spectrum", Caller),
    ("GET", "/api/v1/runs/{id}/original", Caller),
    ("GET", "/api/v1/runs/{id}/plot.svg", Caller),
    ("GET", "/api/v1/runs/{id}/plot.png", Caller),
    ("POST", "/api/v1/experiments", Caller),
    ("POST", "/api/v1/experiments/preview", Caller),
    ("GET", "/api/v1/jobs/{id}", Caller),
    ("DELETE", "/api/v1/jobs/{id}", Caller),
    ("POST", "/api/v1/modal", Caller),
    ("POST", "/api/v1/design", Caller),
    ("POST", "/api/v1/scale", Caller),
    ("GET", "/api/v1/fits", Caller),
    ("POST", "/api/v1/fits", Caller),
    ("GET", "/api/v1/fits/{id}", Caller),
    ("GET", "/api/v1/sweeps", Caller),
    ("POST", "/api/v1/sweeps", Caller),
    ("GET", "/api/v1/sweeps/{id}", Caller),
    ("GET", "/api/v1/compare", Caller),
    ("POST", "/api/v1/compare", Caller),
    ("GET", "/api/v1/aggregates", Caller),
    ("GET", "/api/v1/compare/plot.svg", Caller),
    ("GET", "/api/v1/compare/plot.png", Caller),
    ("GET", "/api/v1/session", Public),
    ("POST", "/api/v1/session", Public),
    ("DELETE", "/api/v1/session", Caller),
    ("POST", "/api/v1/account/password", Public),
    ("GET", "/api/v1/account/tokens", Person),
    ("POST", "/api/v1/account/tokens", Person),
    ("DELETE", "/api/v1/account/tokens/{id}", Person),
    ("GET", "/api/v1/courses/{id}", Caller),
    ("GET", "/api/v1/courses/{id}/roster", Person),
    ("POST", "/api/v1/courses/{id}/roster", Person),
    ("PUT", "/api/v1/courses/{id}/release", Person),
    ("GET", "/api/v1/courses/{id}/audit", Person),
    ("GET", "/api/v1/courses/{id}/tokens", Person),
    ("POST", "/api/v1/courses/{id}/bench-tokens", Person),
    ("DELETE", "/api/v1/courses/{id}/tokens/{token}", Person),
    ("GET", "/api/v1/courses/{id}/summary", Caller),
    ("GET", "/api/v1/courses/{id}/export.csv", Caller),
    ("GET", "/api/v1/courses/{id}/export.json", Caller),
    ("GET", "/api/v1/courses/{id}/plots/{plot}", Caller),
];

/// The rule of `method` on the matched `path`; pages and embedded assets (every other
/// `GET` the page router serves) are public.
#[must_use]
pub fn rule_for(method: &Method, path: &str, is_page: bool) -> Option<Rule> {
    if is_page && (method == Method::GET || method == Method::HEAD) {
        return Some(Public);
    }
    API_RULES
        .iter()
        .find(|(m, p, _)| {
            *p == path && (*m == method.as_str() || (*m == "GET" && method == Method::HEAD))
        })
        .map(|(_, _, rule)| *rule)
}

/// Whether a request of `method` can change state (and so must be same-origin when a
/// cookie carries it).
#[must_use]
pub fn changes_state(method: &Method) -> bool {
    !matches!(*method, Method::GET | Method::HEAD | Method::OPTIONS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn routes_without_a_rule_have_none_and_pages_are_public() {
        assert_eq!(rule_for(&Method::GET, "/api/v1/runs", false), Some(Caller));
        assert_eq!(rule_for(&Method::HEAD, "/api/v1/runs", false), Some(Caller));
        assert_eq!(rule_for(&Method::PUT, "/api/v1/runs", false), None);
        assert_eq!(rule_for(&Method::GET, "/api/v1/nowhere", false), None);
        assert_eq!(rule_for(&Method::GET, "/upload", true), Some(Public));
        assert_eq!(rule_for(&Method::POST, "/upload", true), None);
        assert!(changes_state(&Method::POST) && changes_state(&Method::DELETE));
        assert!(!changes_state(&Method::GET));
    }
}
