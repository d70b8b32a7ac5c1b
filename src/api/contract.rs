//! The statuses every operation can answer beyond its own, added to the generated
//! OpenAPI document so that it is complete: what the layers in front of every handler
//! answer (the HTTP guard, the host check, the body limits, the time limit, the
//! authentication), each as an `application/problem+json` [`Problem`](PROBLEM_SCHEMA).
//!
//! - every operation: 400 (`bad_request`, and `invalid_json` where it takes a body), 408
//!   (head or body too slow), 414 (request line too long), 421 (`unknown_host`), 431
//!   (headers too large), 500 (`internal`), 503 (`unavailable`, `timeout`);
//! - with a request body: 413 (body over `--max-body-bytes`) and 415 (not its media type);
//! - with a path parameter: 404; with query parameters or a body: 422;
//! - every operation that writes: 507 (`storage_full`) and 403 (`cross_site`, a change a
//!   browser says another site's page made);
//! - behind a sign-in ([`super::rules`]): 401, and 403 for a caller without the right;
//! - every error response the handlers document without a body gets the problem schema.

use super::rules::{API_RULES, Rule, changes_state};
use axum::http::Method;
use serde_json::{Map, Value, json};

/// The name of the problem document's schema under `#/components/schemas/`.
pub const PROBLEM_SCHEMA: &str = "Problem";

/// The members of every problem document (RFC 9457, and the server's extensions).
fn problem_schema() -> Value {
    json!({
        "type": "object",
        "description": "A problem document (RFC 9457): a stable machine `code` whose `type` is \
            `/docs/problems#CODE`, a `title`, the HTTP `status`, a `detail` for humans, and \
            where it applies the `pointer` (JSON pointer of the field at fault), the query \
            `parameter`, the `line` and `column` of a syntax error, or `errors`, one per \
            field at fault.",
        "required": ["type", "code", "title", "status", "detail"],
        "properties": {
            "type": {"type": "string"},
            "code": {"type": "string"},
            "title": {"type": "string"},
            "status": {"type": "integer", "minimum": 400, "maximum": 599},
            "detail": {"type": "string"},
            "pointer": {"type": "string"},
            "parameter": {"type": "string"},
            "line": {"type": "integer"},
            "column": {"type": "integer"},
            "errors": {
                "type": "array",
                "items": {
                    "type": "object",
                    "properties": {"pointer": {"type": "string"}, "detail": {"type": "string"}}
                }
            }
        }
    })
}

fn problem_content() -> Value {
    json!({
        "application/problem+json": {
            "schema": {"$ref": format!("#/components/schemas/{PROBLEM_SCHEMA}")}
        }
    })
}

/// The statuses `op` (at `path`, with `method`) can answer beyond its own, with their
/// descriptions.
fn added_statuses(
    method: &str,
    path: &str,
    op: &Map<String, Value>,
) -> Vec<(&'static str, &'static str)> {
    let body = op.contains_key("requestBody");
    let query = op
        .get("parameters")
        .and_then(Value::as_array)
        .is_some_and(|ps| ps.iter().any(|p| p["in"] == "query"));
    let changes =
        Method::from_bytes(method.to_ascii_uppercase().as_bytes()).is_ok_and(|m| changes_state(&m));
    let mut out = vec![
        (
            "400",
            if body {
                "not valid HTTP/1.1, or a body that is not valid JSON (`invalid_json`, with its line and column)"
            } else {
                "not valid HTTP/1.1 (`bad_request`)"
            },
        ),
        ("408", "the head or the body did not arrive in time"),
        ("414", "the request line is too long"),
        (
            "421",
            "a `Host` the server does not answer to (`unknown_host`)",
        ),
        ("431", "the headers are too large"),
        ("500", "a fault of the server, logged (`internal`)"),
        (
            "503",
            "the database stayed busy or cannot be reached (`unavailable`, with `Retry-After`), or no answer in time (`timeout`)",
        ),
    ];
    if body {
        out.push(("413", "the body is larger than the server accepts"));
        out.push((
            "415",
            "the body is not of the media type the operation takes",
        ));
    }
    if path.contains('{') {
        out.push(("404", "no such resource (or one the caller may not see)"));
    }
    if changes {
        out.push((
            "507",
            "the disk is full: nothing was stored (`storage_full`, with `Retry-After`)",
        ));
    }
    if body || query {
        out.push((
            "422",
            "a bad field or parameter, named by `pointer` or `parameter`",
        ));
    }
    let rule = API_RULES
        .iter()
        .find(|(m, p, _)| m.eq_ignore_ascii_case(method) && path.ends_with(p))
        .map(|(_, _, r)| *r);
    let needs_caller = matches!(rule, Some(Rule::Caller | Rule::Person));
    if needs_caller {
        out.push((
            "401",
            "on a class server, no valid session or API token (`unauthenticated`)",
        ));
    }
    match (needs_caller, changes) {
        (true, true) => out.push((
            "403",
            "the caller may not do this (`forbidden`), or a browser says another site's page made the change (`cross_site`)",
        )),
        (true, false) => out.push(("403", "the caller may not do this (`forbidden`)")),
        (false, true) => out.push((
            "403",
            "a browser says another site's page made the change (`cross_site`)",
        )),
        (false, false) => {}
    }
    out
}

/// Adds the statuses every operation can answer and the problem schema to `doc` (the
/// generated document as JSON).
pub fn complete(doc: &mut Value) {
    if let Some(paths) = doc.get_mut("paths").and_then(Value::as_object_mut) {
        for (path, item) in paths.iter_mut() {
            let Some(item) = item.as_object_mut() else {
                continue;
            };
            for (method, op) in item.iter_mut() {
                let Some(op) = op.as_object_mut() else {
                    continue;
                };
                let added = added_statuses(method, path, op);
                let responses = op
                    .entry("responses")
                    .or_insert_with(|| json!({}))
                    .as_object_mut();
                let Some(responses) = responses else {
                    continue;
                };
                for (status, description) in added {
                    responses
                        .entry(status)
                        .or_insert_with(|| json!({"description": description}));
                }
                for (status, response) in responses.iter_mut() {
                    if status.starts_with(['4', '5'])
                        && let Some(r) = response.as_object_mut()
                    {
                        r.entry("content").or_insert_with(problem_content);
                    }
                }
            }
        }
    }
    if let Some(root) = doc.as_object_mut() {
        let schemas = root
            .entry("components")
            .or_insert_with(|| json!({}))
            .as_object_mut()
            .map(|c| c.entry("schemas").or_insert_with(|| json!({})));
        if let Some(Value::Object(schemas)) = schemas {
            schemas.insert(PROBLEM_SCHEMA.into(), problem_schema());
        }
    }
}
