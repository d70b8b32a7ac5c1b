//! The served OpenAPI document as a contract: a checked-in snapshot, so that any change of
//! the API's description shows up as a diff in review, and references that resolve.

use crate::helpers::spawn_app;
use serde_json::{Map, Value};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// The snapshot, relative to the package root.
const SNAPSHOT: &str = "tests/fixtures/openapi.json";

/// Set to `1` to rewrite the snapshot from the served document.
const UPDATE: &str = "UPDATE_SNAPSHOTS";

/// At most this many differences are listed when the document changed.
const SHOWN_DIFFERENCES: usize = 25;

/// Schemas the document references under `#/components/schemas/` without defining them:
/// a known gap, kept true in both directions. A new dangling reference fails the test, and
/// so does a name here that has become defined (then remove it), so the list only shrinks.
/// It is empty: every referenced schema is defined.
const KNOWN_DANGLING: &[&str] = &[];

fn snapshot_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(SNAPSHOT)
}

async fn served_document() -> Value {
    let app = spawn_app().await;
    let (status, doc) = app.get_json("/api/v1/openapi.json").await;
    assert_eq!(status, 200, "{doc}");
    assert!(doc.is_object(), "the document is a JSON object: {doc}");
    app.stop().await;
    doc
}

/// `value` with the keys of every object in sorted order.
fn sorted(value: &Value) -> Value {
    match value {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            let mut out = Map::new();
            for key in keys {
                out.insert(key.clone(), sorted(&map[key]));
            }
            Value::Object(out)
        }
        Value::Array(items) => Value::Array(items.iter().map(sorted).collect()),
        other => other.clone(),
    }
}

/// The snapshot's text of a document: pretty-printed, keys sorted, one final newline.
fn canonical(doc: &Value) -> String {
    let mut text = serde_json::to_string_pretty(&sorted(doc)).expect("a JSON document");
    text.push('\n');
    text
}

/// A readable location: `paths["/api/v1/runs"].get.responses["200"]`.
fn child(at: &str, key: &str) -> String {
    let plain = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '$');
    match (plain, at.is_empty()) {
        (true, true) => key.to_string(),
        (true, false) => format!("{at}.{key}"),
        (false, _) => format!("{at}[{key:?}]"),
    }
}

fn root(at: &str) -> &str {
    if at.is_empty() { "(the document)" } else { at }
}

/// A value as compact JSON, cut short when long.
fn clipped(value: &Value) -> String {
    const MAX: usize = 60;
    let text = value.to_string();
    match text.char_indices().nth(MAX) {
        Some((end, _)) => format!("{}…", &text[..end]),
        None => text,
    }
}

/// Where `served` differs from `snapshot`, one line per place.
fn differences(at: &str, snapshot: &Value, served: &Value, out: &mut Vec<String>) {
    match (snapshot, served) {
        (Value::Object(old), Value::Object(new)) => {
            let keys: BTreeSet<&String> = old.keys().chain(new.keys()).collect();
            for key in keys {
                let here = child(at, key);
                match (old.get(key), new.get(key)) {
                    (Some(a), Some(b)) => differences(&here, a, b, out),
                    (Some(_), None) => out.push(format!("removed {here}")),
                    (None, Some(_)) => out.push(format!("added   {here}")),
                    (None, None) => unreachable!("a key of either map"),
                }
            }
        }
        (Value::Array(old), Value::Array(new)) => {
            for (i, (a, b)) in old.iter().zip(new).enumerate() {
                differences(&format!("{at}[{i}]"), a, b, out);
            }
            if old.len() != new.len() {
                out.push(format!(
                    "changed {} from {} to {} items",
                    root(at),
                    old.len(),
                    new.len()
                ));
            }
        }
        (a, b) if a != b => out.push(format!(
            "changed {}: {} -> {}",
            root(at),
            clipped(a),
            clipped(b)
        )),
        _ => {}
    }
}

#[tokio::test]
async fn the_served_openapi_document_matches_its_checked_in_snapshot() {
    let served = served_document().await;
    let path = snapshot_path();
    if std::env::var(UPDATE).is_ok_and(|v| v == "1") {
        std::fs::write(&path, canonical(&served)).expect("the snapshot is written");
        eprintln!("{SNAPSHOT} rewritten from the served document");
    }
    let how_to_accept = format!(
        "If the change is intended, accept it with `{UPDATE}=1 cargo test --test api openapi` \
         and commit {SNAPSHOT} with it."
    );
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("no snapshot at {SNAPSHOT} ({e}). {how_to_accept}"));
    let snapshot: Value = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("{SNAPSHOT} is not JSON ({e}). {how_to_accept}"));
    let mut found = Vec::new();
    differences("", &snapshot, &served, &mut found);
    if !found.is_empty() {
        let mut summary: Vec<String> = found.iter().take(SHOWN_DIFFERENCES).cloned().collect();
        if found.len() > SHOWN_DIFFERENCES {
            summary.push(format!("… and {} more", found.len() - SHOWN_DIFFERENCES));
        }
        panic!(
            "the served OpenAPI document differs from {SNAPSHOT} in {} places:\n  {}\n{how_to_accept}",
            found.len(),
            summary.join("\n  ")
        );
    }
    assert!(
        text.replace("\r\n", "\n") == canonical(&snapshot),
        "{SNAPSHOT} holds the same document but not pretty-printed with sorted keys. \
         {how_to_accept}"
    );
}

/// Every `$ref` string in `value`.
fn references<'a>(value: &'a Value, out: &mut Vec<&'a str>) {
    match value {
        Value::Object(map) => {
            for (key, v) in map {
                match (key.as_str(), v) {
                    ("$ref", Value::String(r)) => out.push(r),
                    _ => references(v, out),
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|v| references(v, out)),
        _ => {}
    }
}

#[tokio::test]
async fn every_schema_the_openapi_document_references_is_defined_but_the_known_gaps() {
    let doc = served_document().await;
    let mut refs = Vec::new();
    references(&doc, &mut refs);
    assert!(
        refs.iter().any(|r| r.starts_with("#/components/schemas/")),
        "the document references no schema at all"
    );
    let schemas = doc["components"]["schemas"]
        .as_object()
        .expect("components.schemas");
    let dangling: BTreeSet<&str> = refs
        .iter()
        .filter_map(|r| r.strip_prefix("#/components/schemas/"))
        .filter(|name| !schemas.contains_key(*name))
        .collect();
    let known: BTreeSet<&str> = KNOWN_DANGLING.iter().copied().collect();
    let new: Vec<&&str> = dangling.difference(&known).collect();
    let fixed: Vec<&&str> = known.difference(&dangling).collect();
    assert!(
        new.is_empty() && fixed.is_empty(),
        "undefined schemas referenced beyond KNOWN_DANGLING: {new:?}; \
         listed in KNOWN_DANGLING but now defined (remove them): {fixed:?}"
    );
    // Any other local reference must resolve too.
    for r in refs
        .iter()
        .filter(|r| !r.starts_with("#/components/schemas/"))
    {
        let pointer = r
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("a reference outside the document: {r}"));
        assert!(doc.pointer(pointer).is_some(), "{r} does not resolve");
    }
}

/// Every operation of the document, as `(METHOD, path, operation)`.
fn operations(doc: &Value) -> Vec<(String, String, &Value)> {
    let paths = doc["paths"].as_object().expect("paths");
    paths
        .iter()
        .flat_map(|(path, item)| {
            item.as_object()
                .into_iter()
                .flatten()
                .filter(|(m, _)| ["get", "post", "put", "delete", "patch"].contains(&m.as_str()))
                .map(move |(m, op)| (m.to_uppercase(), path.clone(), op))
        })
        .collect()
}

#[tokio::test]
async fn every_operation_documents_the_statuses_the_server_can_answer_as_problems() {
    let doc = served_document().await;
    let ops = operations(&doc);
    assert!(ops.len() > 40, "{} operations", ops.len());
    for (method, path, op) in &ops {
        let responses = op["responses"].as_object().expect("responses");
        let has = |s: &str| responses.contains_key(s);
        let at = format!("{method} {path}");
        for status in ["400", "408", "414", "421", "431", "500", "503"] {
            assert!(has(status), "{at} lacks {status}");
        }
        if op.get("requestBody").is_some() {
            for status in ["413", "415", "422"] {
                assert!(has(status), "{at} takes a body but lacks {status}");
            }
        }
        if path.contains('{') {
            assert!(has("404"), "{at} lacks 404");
        }
        if method != "GET" {
            assert!(has("507"), "{at} writes but lacks 507");
        }
        for (status, response) in responses {
            if status.starts_with(['4', '5']) {
                assert_eq!(
                    response["content"]["application/problem+json"]["schema"]["$ref"],
                    "#/components/schemas/Problem",
                    "{at} {status}"
                );
            }
        }
    }
    // The gaps named when the contract was checked by a fuzzer.
    let status = |method: &str, path: &str, code: &str| {
        ops.iter()
            .find(|(m, p, _)| m == method && p == path)
            .unwrap_or_else(|| panic!("no {method} {path}"))
            .2["responses"]
            .get(code)
            .is_some()
    };
    for path in ["fits", "modal", "scale", "sweeps", "compare"] {
        assert!(
            status("POST", &format!("/api/v1/{path}"), "400"),
            "POST {path}"
        );
    }
    assert!(status("GET", "/api/v1/sweeps/{id}", "422"));
    assert!(
        status("GET", "/api/v1/runs", "401"),
        "class servers ask for a caller"
    );
    let problem = &doc["components"]["schemas"]["Problem"];
    assert_eq!(problem["required"][0], "type", "{problem}");
}

#[tokio::test]
async fn the_bounds_the_server_enforces_are_in_the_document() {
    let doc = served_document().await;
    let param = |path: &str, name: &str| -> Value {
        doc["paths"][path]["get"]["parameters"]
            .as_array()
            .unwrap_or_else(|| panic!("no parameters on {path}"))
            .iter()
            .find(|p| p["name"] == name)
            .unwrap_or_else(|| panic!("no {name} on {path}"))["schema"]
            .clone()
    };
    for path in ["/api/v1/runs", "/api/v1/fits", "/api/v1/sweeps"] {
        let limit = param(path, "limit");
        assert_eq!(
            (limit["minimum"].as_f64(), limit["maximum"].as_f64()),
            (Some(1.0), Some(500.0)),
            "{path}"
        );
    }
    let points = param("/api/v1/runs/{id}/samples", "max_points");
    assert_eq!(
        (points["minimum"].as_f64(), points["maximum"].as_f64()),
        (Some(10.0), Some(4e6))
    );
    let width = param("/api/v1/runs/{id}/plot.svg", "width");
    assert_eq!(
        (width["minimum"].as_f64(), width["maximum"].as_f64()),
        (Some(200.0), Some(4000.0))
    );
    let spectrum = param("/api/v1/runs/{id}/spectrum", "points");
    assert_eq!(spectrum["maximum"].as_f64(), Some(65536.0));
    let compare = param("/api/v1/compare", "points");
    assert_eq!(compare["maximum"].as_f64(), Some(100_000.0));
}
