//! The route × caller matrix: every route the router serves (read from its own OpenAPI
//! document, so a route added without a row here fails) against every kind of caller,
//! before and after the course's release instant. Each cell asserts the status class the
//! course's table of rights gives, and that a refused request changed nothing.
//!
//! The expectations are written here from the table (README, "Accounts and
//! permissions"), independently of the server's policy code.

use super::class::{Caller, Class, class_app, small_simulation};
use crate::helpers::{TestApp, release_track};
use reqwest::Method;
use serde_json::{Value, json};

/// What a route does to what, for the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// Anyone: never `unauthenticated` nor `forbidden`.
    Public,
    /// Any identified caller (creating, listing, free computations, signing out).
    AnyCaller,
    /// Reads team B's run, job, fit or sweep.
    ReadB,
    /// Deletes or cancels team B's run or job.
    ChangeB,
    /// A person's own account (not a bench token).
    Account,
    /// Reads the course (any member).
    Course,
    /// The course's roster (staff).
    Roster,
    /// The course's administration (instructors).
    Administer,
}

/// What a cell expects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    /// Reached the handler and found what it named: not 401, 403 nor 404.
    Allowed,
    /// Reached the handler (which may not find a made-up id): not 401 nor 403.
    Reached,
    Status(u16),
    NotRefused,
}

fn kind_of(method: &str, path: &str) -> Option<Kind> {
    use Kind::{Account, Administer, AnyCaller, ChangeB, Course, Public, ReadB, Roster};
    Some(match (method, path) {
        ("GET", "/healthz" | "/readyz" | "/api/v1/openapi.json" | "/api/v1/session")
        | ("POST", "/api/v1/session" | "/api/v1/account/password") => Public,
        ("POST", "/api/v1/simulations" | "/api/v1/experiments" | "/api/v1/experiments/preview")
        | ("POST", "/api/v1/fits" | "/api/v1/sweeps" | "/api/v1/modal" | "/api/v1/design")
        | ("POST", "/api/v1/scale")
        | ("GET", "/api/v1/runs" | "/api/v1/fits" | "/api/v1/sweeps")
        | ("DELETE", "/api/v1/session") => AnyCaller,
        ("GET", p) if p.starts_with("/api/v1/runs/{id}") || p.starts_with("/api/v1/compare") => {
            ReadB
        }
        ("POST", "/api/v1/compare") => ReadB,
        ("GET", "/api/v1/aggregates") => ReadB,
        ("GET", "/api/v1/jobs/{id}" | "/api/v1/fits/{id}" | "/api/v1/sweeps/{id}") => ReadB,
        ("DELETE", "/api/v1/runs/{id}" | "/api/v1/jobs/{id}") => ChangeB,
        (_, p) if p.starts_with("/api/v1/account/tokens") => Account,
        ("GET", "/api/v1/courses/{id}") => Course,
        // Everyone in the course reads the class view of what they may read.
        ("GET", "/api/v1/courses/{id}/summary" | "/api/v1/courses/{id}/export.csv") => Course,
        ("GET", "/api/v1/courses/{id}/export.json") => Course,
        ("GET", "/api/v1/courses/{id}/plots/{plot}") => Course,
        ("GET", "/api/v1/courses/{id}/roster") => Roster,
        (_, p) if p.starts_with("/api/v1/courses/{id}/") => Administer,
        _ => return None,
    })
}

fn expect(kind: Kind, caller: Caller, released: bool) -> Expect {
    use Caller::{BenchA, Instructor, OtherInstructor, SiteAdmin, StudentA, StudentB, Ta};
    use Expect::{Allowed, NotRefused, Reached, Status};
    if kind == Kind::Public {
        return NotRefused;
    }
    if caller.is_refused() {
        return Status(401);
    }
    match kind {
        Kind::Public => NotRefused,
        Kind::AnyCaller => Reached,
        Kind::ReadB => match caller {
            StudentA | BenchA if !released => Status(404),
            OtherInstructor => Status(404),
            _ => Allowed,
        },
        Kind::ChangeB => match caller {
            StudentA | BenchA => Status(if released { 403 } else { 404 }),
            StudentB if released => Status(403),
            OtherInstructor => Status(404),
            _ => Reached,
        },
        Kind::Account => match caller {
            BenchA => Status(403),
            _ => Reached,
        },
        Kind::Course => match caller {
            OtherInstructor => Status(404),
            _ => Allowed,
        },
        Kind::Roster => match caller {
            Ta | Instructor | SiteAdmin => Allowed,
            OtherInstructor => Status(404),
            _ => Status(403),
        },
        Kind::Administer => match caller {
            Instructor | SiteAdmin => Reached,
            OtherInstructor => Status(404),
            _ => Status(403),
        },
    }
}

/// What the database holds that a refused request must leave alone.
/// What a refused request must leave unchanged, read once every job an earlier, allowed
/// request started has finished (a sweep stores its runs when it ends, which would
/// otherwise land between two readings).
async fn fingerprint(app: &TestApp) -> Vec<i64> {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let busy = app
            .count("select count(*) from jobs where status in ('queued', 'running')")
            .await;
        if busy == 0 {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "{busy} jobs still busy after 120 s"
        );
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    let mut out = Vec::new();
    for q in [
        "select count(*) from runs",
        "select count(*) from jobs",
        "select count(*) from jobs where cancel_requested or status = 'cancelled'",
        "select count(*) from api_tokens",
        "select count(*) from api_tokens where revoked_at is not null",
        "select count(*) from sessions",
        "select count(*) from courses where results_release_at is not null",
    ] {
        out.push(app.count(q).await);
    }
    out
}

/// The ids the routes' `{id}`s stand for, all of team B's.
struct Targets {
    run: String,
    run2: String,
    experiment: String,
    sweep: String,
    fit: String,
}

async fn targets(app: &TestApp, class: &Class) -> Targets {
    let run = class.simulate(app, Caller::StudentB, "B one").await;
    let run2 = class.simulate(app, Caller::StudentB, "B two").await;
    let (t, z) = release_track(0.0, 0.0, 3);
    let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
    for (t, z) in t.iter().zip(&z) {
        text.push_str(&format!("{t:.3}\t0.1\t{z:.6}\n"));
    }
    let upload: Value = class
        .request(
            app,
            Caller::StudentB,
            Method::POST,
            "/api/v1/experiments?name=B%20track",
        )
        .header("content-type", "text/plain")
        .body(text)
        .send()
        .await
        .expect("upload")
        .json()
        .await
        .expect("run");
    let sweep_body = json!({
        "base": small_simulation("B sweep"),
        "vary": {"k_s": [150, 250]}
    });
    let sweep: Value = class
        .request(
            app,
            Caller::StudentB,
            Method::POST,
            "/api/v1/sweeps?wait=30",
        )
        .json(&sweep_body)
        .send()
        .await
        .expect("sweep")
        .json()
        .await
        .expect("sweep json");
    let experiment = upload["id"].as_str().expect("upload id").to_string();
    let fit: Value = class
        .request(app, Caller::StudentB, Method::POST, "/api/v1/fits")
        .json(&json!({
            "experiment": experiment,
            "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
            "free": ["k_s", "c_s", "offset", "t0", "z0"]
        }))
        .send()
        .await
        .expect("fit")
        .json()
        .await
        .expect("fit json");
    Targets {
        run,
        run2,
        fit: fit["id"]
            .as_str()
            .unwrap_or_else(|| panic!("fit: {fit}"))
            .to_string(),
        experiment,
        sweep: sweep["id"]
            .as_str()
            .unwrap_or_else(|| panic!("sweep: {sweep}"))
            .to_string(),
    }
}

/// The concrete request of a route for a cell.
fn concrete(
    method: &str,
    path: &str,
    class: &Class,
    t: &Targets,
    fresh_run: &str,
) -> (String, Option<Value>) {
    let path_filled = match path {
        "/api/v1/runs/{id}/original" => format!("/api/v1/runs/{}/original", t.experiment),
        "/api/v1/runs/{id}" if method == "DELETE" => format!("/api/v1/runs/{fresh_run}"),
        p if p.starts_with("/api/v1/runs/{id}") => p.replace("{id}", &t.run),
        "/api/v1/jobs/{id}" | "/api/v1/sweeps/{id}" => path.replace("{id}", &t.sweep),
        "/api/v1/fits/{id}" => path.replace("{id}", &t.fit),
        p if p.starts_with("/api/v1/compare") || p == "/api/v1/aggregates" => {
            format!("{p}?runs={},{}", t.run, t.run2)
        }
        p if p.starts_with("/api/v1/courses/{id}") => p
            .replace("{id}", class.course.as_str())
            .replace("{token}", "00000000000000000000000000000000")
            .replace("{plot}", "frequency.svg"),
        p => p.replace("{id}", "00000000000000000000000000000000"),
    };
    let body = match (method, path) {
        ("POST", "/api/v1/session") => {
            Some(json!({"username": "nobody", "password": "wrong password"}))
        }
        ("POST", "/api/v1/account/password") => {
            Some(json!({"link": "x", "password": "long enough password"}))
        }
        ("POST", "/api/v1/simulations") => Some(small_simulation("cell")),
        ("POST", "/api/v1/compare") => Some(json!({"runs": [t.run, t.run2]})),
        ("POST", "/api/v1/account/tokens") => Some(json!({"name": "cell"})),
        ("PUT", "/api/v1/courses/{id}/release") => Some(json!({"results_release_at": Value::Null})),
        ("POST", "/api/v1/courses/{id}/bench-tokens") => {
            Some(json!({"team": "Team A", "name": "cell"}))
        }
        ("POST", _) => Some(json!({})),
        _ => None,
    };
    (path_filled, body)
}

async fn run_matrix(app: &TestApp, class: &Class, released: bool) -> usize {
    let doc: Value = app.get_json("/api/v1/openapi.json").await.1;
    let paths = doc["paths"].as_object().expect("paths");
    let t = targets(app, class).await;
    let mut cells = 0;
    for (path, ops) in paths {
        for method in ["get", "post", "put", "delete"] {
            if ops.get(method).is_none() {
                continue;
            }
            let upper = method.to_uppercase();
            assert!(
                quartercar::api::rules::rule_for(&upper.parse().expect("method"), path, false)
                    .is_some(),
                "{upper} {path} has no access rule"
            );
            let kind = kind_of(&upper, path).unwrap_or_else(|| {
                panic!("{upper} {path} is missing from the access table of this test")
            });
            for caller in Caller::ALL {
                let fresh =
                    if kind == Kind::ChangeB && upper == "DELETE" && path == "/api/v1/runs/{id}" {
                        class.simulate(app, Caller::StudentB, "B to delete").await
                    } else {
                        String::new()
                    };
                let (url, body) = concrete(&upper, path, class, &t, &fresh);
                let mut body = body;
                if released && path == "/api/v1/courses/{id}/release" {
                    body = Some(json!({"results_release_at": "2001-01-01T00:00:00Z"}));
                }
                let before = fingerprint(app).await;
                let mut request = class.request(app, caller, upper.parse().expect("method"), &url);
                if let Some(body) = &body {
                    request = request.json(body);
                }
                let response = request.send().await.expect("request");
                let status = response.status().as_u16();
                let www = response.headers().get("www-authenticate").is_some();
                let text = response.text().await.unwrap_or_default();
                let code = serde_json::from_str::<Value>(&text)
                    .ok()
                    .and_then(|v| v["code"].as_str().map(str::to_string))
                    .unwrap_or_default();
                let cell = format!(
                    "{upper} {path} as {caller:?} (released: {released}): {status} {text:.200}"
                );
                match expect(kind, caller, released) {
                    Expect::Allowed => assert!(![401, 403, 404].contains(&status), "{cell}"),
                    Expect::Reached => assert!(![401, 403].contains(&status), "{cell}"),
                    Expect::Status(s) => assert_eq!(status, s, "{cell}"),
                    Expect::NotRefused => {
                        assert!(code != "unauthenticated" && code != "forbidden", "{cell}")
                    }
                }
                assert!(status < 500, "{cell}");
                if status == 401 {
                    assert!(www, "401 without WWW-Authenticate: {cell}");
                    assert!(
                        code == "unauthenticated" || code == "invalid_credentials",
                        "{cell}"
                    );
                }
                if status == 403 {
                    assert_eq!(code, "forbidden", "{cell}");
                }
                if [401, 403, 404].contains(&status) {
                    assert_eq!(
                        fingerprint(app).await,
                        before,
                        "a refusal changed the database: {cell}"
                    );
                }
                cells += 1;
            }
        }
    }
    cells
}

#[tokio::test]
async fn every_route_answers_every_kind_of_caller_as_the_table_says() {
    let (class, app) = class_app().await;
    let before_release = run_matrix(&app, &class, false).await;
    let store = quartercar::store::Store::open(&app.database)
        .await
        .expect("store");
    store
        .set_release(&class.course, Some("2001-01-01T00:00:00Z"), false)
        .await
        .expect("release");
    store.close().await;
    let after_release = run_matrix(&app, &class, true).await;
    assert_eq!(before_release, after_release);
    assert!(before_release >= 12 * 40, "only {before_release} cells");
}
