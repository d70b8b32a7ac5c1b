//! A roster imported over the API by the course's instructor: everyone enrolled in one go
//! with a working set-password link each, or nothing stored and the line at fault named;
//! refused to everyone below instructor.

use super::class::{Caller, Class, class_app};
use crate::helpers::TestApp;
use reqwest::Method;
use serde_json::{Value, json};

async fn post_roster(
    app: &TestApp,
    class: &Class,
    caller: Caller,
    query: &str,
    content_type: &str,
    body: &str,
) -> (u16, String) {
    let r = class
        .request(
            app,
            caller,
            Method::POST,
            &format!("/api/v1/courses/{}/roster{query}", class.course),
        )
        .header("content-type", content_type)
        .body(body.to_string())
        .send()
        .await
        .expect("post roster");
    (r.status().as_u16(), r.text().await.expect("body"))
}

async fn roster_size(app: &TestApp, class: &Class) -> usize {
    let r = class
        .request(
            app,
            Caller::Instructor,
            Method::GET,
            &format!("/api/v1/courses/{}/roster", class.course),
        )
        .send()
        .await
        .expect("roster");
    let people: Vec<Value> = r.json().await.expect("json");
    people.len()
}

#[tokio::test]
async fn an_instructor_imports_a_roster_whose_links_work_and_a_bad_one_stores_nothing() {
    let (class, app) = class_app().await;
    let before = roster_size(&app, &class).await;
    let roster = "username,name,team,role\ncarla,\"Carla, M.\",Team C,student\n\
                  davi,Davi,Team A,student\nteo,Teo,,ta\n";

    // Below instructor, or not text: refused, nothing stored.
    for caller in [
        Caller::StudentA,
        Caller::Ta,
        Caller::BenchA,
        Caller::OtherInstructor,
    ] {
        let (status, body) = post_roster(&app, &class, caller, "", "text/csv", roster).await;
        assert!([403, 404].contains(&status), "{caller:?}: {status} {body}");
    }
    let (status, _) = post_roster(
        &app,
        &class,
        Caller::Instructor,
        "",
        "application/json",
        roster,
    )
    .await;
    assert_eq!(status, 415);
    // A bad line anywhere: the line is named and no one is enrolled.
    let bad = "username,name,team,role\nana2,Ana,Team A,student\nbea,Bea,Team A,boss\n";
    let (status, body) = post_roster(&app, &class, Caller::Instructor, "", "text/csv", bad).await;
    assert_eq!(status, 422, "{body}");
    let problem: Value = serde_json::from_str(&body).expect("problem");
    assert_eq!(
        (problem["code"].as_str(), problem["line"].as_u64()),
        (Some("invalid_roster"), Some(3)),
        "{problem}"
    );
    // Someone already in the course.
    let again = "username,name,team,role\nnewbie,New,Team A,student\nana,Ana,Team A,student\n";
    let (status, body) = post_roster(&app, &class, Caller::Instructor, "", "text/csv", again).await;
    assert_eq!(status, 422, "{body}");
    let problem: Value = serde_json::from_str(&body).expect("problem");
    assert_eq!(problem["line"], 3, "{problem}");
    assert_eq!(
        roster_size(&app, &class).await,
        before,
        "nothing stored by a refusal"
    );

    let (status, body) =
        post_roster(&app, &class, Caller::Instructor, "", "text/csv", roster).await;
    assert_eq!(status, 201, "{body}");
    let imported: Vec<Value> = serde_json::from_str(&body).expect("json");
    assert_eq!(imported.len(), 3);
    assert_eq!(roster_size(&app, &class).await, before + 3);
    let carla = &imported[0];
    assert_eq!(
        (carla["name"].as_str(), carla["team"].as_str()),
        (Some("Carla, M."), Some("Team C"))
    );
    assert_eq!(imported[2]["role"], "ta");
    // Each link sets that person's password once, and they can sign in.
    for person in &imported {
        let link = person["link"].as_str().expect("link");
        let secret = link
            .strip_prefix("/account/password?link=")
            .expect("a set-password path");
        let set = app
            .client
            .post(app.url("/api/v1/account/password"))
            .json(&json!({"link": secret, "password": "a long enough password"}))
            .send()
            .await
            .expect("set password");
        assert_eq!(set.status().as_u16(), 204, "{person}");
        let login = app
            .client
            .post(app.url("/api/v1/session"))
            .json(&json!({"username": person["username"], "password": "a long enough password"}))
            .send()
            .await
            .expect("login");
        assert_eq!(login.status().as_u16(), 200, "{person}");
        let me: Value = login.json().await.expect("me");
        let membership = &me["courses"][0];
        assert_eq!(membership["role"], person["role"], "{me}");
    }

    // As CSV to hand out, names defused for spreadsheets.
    let csv_roster = "username,name,team,role\nedu,=HYPERLINK(\"x\"),Team C,student\n";
    let (status, csv) = post_roster(
        &app,
        &class,
        Caller::Instructor,
        "?format=csv",
        "text/csv",
        csv_roster,
    )
    .await;
    assert_eq!(status, 201, "{csv}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "username,name,team,link");
    assert!(
        lines[1].starts_with("edu,") && !lines[1].contains(",=HYPERLINK"),
        "{csv}"
    );
    assert!(lines[1].contains("/account/password?link="), "{csv}");

    // The import is in the course's audit log.
    let audit: Value = class
        .request(
            &app,
            Caller::Instructor,
            Method::GET,
            &format!("/api/v1/courses/{}/audit", class.course),
        )
        .send()
        .await
        .expect("audit")
        .json()
        .await
        .expect("json");
    let text = audit.to_string();
    assert!(
        text.contains("person_added") && text.contains("people from a roster"),
        "{text:.400}"
    );
}
