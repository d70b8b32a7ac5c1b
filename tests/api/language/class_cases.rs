//! The refusals of a class server: credentials, signing in, what a role may not do, and
//! rosters.

use super::case::{Case, delete, get, post, raw};
use super::catalogue::{Report, check_cases};
use crate::access::class::{Caller, token, write_class};
use crate::access::credentials::{link_for, session_cookie};
use crate::helpers::start_app_on;
use quartercar::access::{Role, Scopes};
use quartercar::store::{Store, TokenOwner};
use reqwest::Method;
use serde_json::json;

const PASSWORD: &str = "a long enough password";

/// Checks every case against a class server, adding the English messages.
pub async fn check(report: &mut Report) {
    let dir = tempfile::tempdir().expect("temp dir");
    let db = dir.path().join("class.db");
    let db_text = db.to_str().expect("utf-8").to_string();
    let class = write_class(&db_text).await;
    let link = link_for(&db_text, "ana").await;
    // A student in no team yet.
    let store = Store::open(&db_text).await.expect("store");
    let zoe = store.create_person("zoe", "Zoe").await.expect("person");
    store
        .enroll(&zoe.id, &class.course, Role::Student, None)
        .await
        .expect("enroll");
    let teamless = token(
        &store,
        "zoe",
        TokenOwner::Person(zoe.id),
        &class.course,
        Scopes::ALL,
        None,
    )
    .await;
    store.close().await;
    let app = start_app_on(dir, db, |_| {}).await;
    let auth = |caller: Caller| class.auth[&caller].clone();

    let set = app
        .client
        .post(app.url("/api/v1/account/password"))
        .json(&json!({"link": link, "password": PASSWORD}))
        .send()
        .await
        .expect("set password");
    assert_eq!(set.status().as_u16(), 204);
    let login = app
        .client
        .post(app.url("/api/v1/session"))
        .json(&json!({"username": "ana", "password": PASSWORD}))
        .send()
        .await
        .expect("login");
    assert_eq!(login.status().as_u16(), 200);
    let cookie = session_cookie(&login);
    let read_only: serde_json::Value = class
        .request(
            &app,
            Caller::StudentA,
            Method::POST,
            "/api/v1/account/tokens",
        )
        .json(&json!({"name": "read only", "scopes": "runs:read"}))
        .send()
        .await
        .expect("token")
        .json()
        .await
        .expect("json");
    let read_only = format!("Bearer {}", read_only["token"].as_str().expect("token"));
    // Bruno's attempts run out.
    for _ in 0..10 {
        app.client
            .post(app.url("/api/v1/session"))
            .json(&json!({"username": "bruno", "password": "guess"}))
            .send()
            .await
            .expect("login");
    }
    let staff_run = class.simulate(&app, Caller::Instructor, "staff").await;
    let a_run = class.simulate(&app, Caller::StudentA, "team A").await;
    let b_run = class.simulate(&app, Caller::StudentB, "team B").await;
    let course = class.course.to_string();
    let roster = |body: &str| {
        raw(
            Method::POST,
            format!("/api/v1/courses/{course}/roster"),
            Some("text/csv"),
            body.to_string(),
        )
        .auth(&auth(Caller::Instructor))
    };
    let login_as = |username: &str| -> Case {
        post(
            "/api/v1/session",
            &json!({"username": username, "password": "not the password"}),
        )
    };
    let cases = vec![
        // Credentials.
        get("/api/v1/runs"),
        get("/api/v1/runs").auth("Basic YW5hOnB3"),
        get("/api/v1/runs").auth(&auth(Caller::Malformed)),
        get("/api/v1/runs").auth(&auth(Caller::Unknown)),
        get("/api/v1/runs").auth(&auth(Caller::Expired)),
        get("/api/v1/runs").auth(&auth(Caller::Revoked)),
        get("/api/v1/runs").header("cookie", "qc_session=gone"),
        login_as("ana"),
        login_as("bruno"),
        login_as("ana").header("sec-fetch-site", "cross-site"),
        delete(format!("/api/v1/runs/{a_run}")).header("cookie", &cookie),
        post(
            "/api/v1/account/password",
            &json!({"link": "gone", "password": "short"}),
        ),
        post(
            "/api/v1/account/password",
            &json!({"link": "gone", "password": PASSWORD}),
        ),
        post("/api/v1/account/tokens", &json!({"name": ""})).auth(&auth(Caller::StudentA)),
        post(
            "/api/v1/account/tokens",
            &json!({"name": "x", "scopes": "root"}),
        )
        .auth(&auth(Caller::StudentA)),
        delete("/api/v1/account/tokens/nope").auth(&auth(Caller::StudentA)),
        // What a role may not do.
        post(
            "/api/v1/simulations",
            &crate::access::class::small_simulation("x"),
        )
        .auth(&read_only),
        post(
            "/api/v1/simulations",
            &crate::access::class::small_simulation("x"),
        )
        .auth(&format!("Bearer {teamless}")),
        delete(format!("/api/v1/runs/{staff_run}")).auth(&auth(Caller::StudentA)),
        raw(
            Method::POST,
            format!("/api/v1/courses/{course}/roster"),
            Some("text/csv"),
            "username,name,team,role\n",
        )
        .auth(&auth(Caller::Ta)),
        get(format!("/api/v1/courses/{course}/roster")).auth(&auth(Caller::StudentA)),
        get("/api/v1/account/tokens").auth(&auth(Caller::BenchA)),
        get(format!("/api/v1/courses/{}", class.other_course)).auth(&auth(Caller::Instructor)),
        get(format!("/api/v1/courses/{course}/plots/nope.svg")).auth(&auth(Caller::Instructor)),
        get(format!("/api/v1/courses/{course}/audit?before=x")).auth(&auth(Caller::Instructor)),
        get(format!("/api/v1/courses/{course}/audit?colour=red")).auth(&auth(Caller::Instructor)),
        get(format!("/api/v1/courses/{course}/summary?colour=red")).auth(&auth(Caller::Instructor)),
        // Rosters.
        raw(
            Method::POST,
            format!("/api/v1/courses/{course}/roster"),
            Some("application/json"),
            "{}",
        )
        .auth(&auth(Caller::Instructor)),
        raw(
            Method::POST,
            format!("/api/v1/courses/{course}/roster"),
            Some("text/csv"),
            b"\xff\xfeu\x00".to_vec(),
        )
        .auth(&auth(Caller::Instructor)),
        roster("name,user\n"),
        roster("username,name,team,role\n"),
        roster("username,name,team,role\ncarla,Carla\n"),
        roster("username,name,team,role\ncarla,Carla,Team A,student\nCARLA,C,Team A,student\n"),
        roster("username,name,team,role\nana,Ana,Team A,student\n"),
    ];
    check_cases(&app, &cases, report).await;

    // Once the results are released, a student changes nothing.
    let store = Store::open(&db_text).await.expect("store");
    store
        .set_release(&class.course, Some("2001-01-01T00:00:00Z"), false)
        .await
        .expect("release");
    store.close().await;
    let released = vec![
        delete(format!("/api/v1/runs/{a_run}")).auth(&auth(Caller::StudentA)),
        delete(format!("/api/v1/runs/{b_run}")).auth(&auth(Caller::StudentA)),
    ];
    check_cases(&app, &released, report).await;
}
