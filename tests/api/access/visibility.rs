//! What lists and runs show each caller: the owner recorded on a run, the team's runs and
//! the staff's published runs before release, every team's runs after it (without names
//! when the course hides them), and nothing of another course.

use super::class::{Caller, Class, class_app};
use crate::helpers::TestApp;
use quartercar::store::Store;
use reqwest::Method;
use serde_json::Value;

async fn names_listed(app: &TestApp, class: &Class, caller: Caller) -> Vec<(String, Value)> {
    let page: Value = class
        .request(app, caller, Method::GET, "/api/v1/runs?limit=100")
        .send()
        .await
        .expect("list")
        .json()
        .await
        .expect("json");
    let mut out: Vec<(String, Value)> = page["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .map(|r| {
            (
                r["name"].as_str().expect("name").to_string(),
                r["owner"].clone(),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn names(listed: &[(String, Value)]) -> Vec<&str> {
    listed.iter().map(|(n, _)| n.as_str()).collect()
}

#[tokio::test]
async fn each_caller_lists_what_the_table_lets_them_read() {
    let (class, app) = class_app().await;
    let a = class.simulate(&app, Caller::StudentA, "a").await;
    class.simulate(&app, Caller::StudentB, "b").await;
    class.simulate(&app, Caller::Instructor, "reference").await;
    class
        .simulate(&app, Caller::OtherInstructor, "elsewhere")
        .await;
    class.simulate(&app, Caller::BenchA, "bench").await;

    let run: Value = class
        .request(
            &app,
            Caller::StudentA,
            Method::GET,
            &format!("/api/v1/runs/{a}"),
        )
        .send()
        .await
        .expect("get")
        .json()
        .await
        .expect("json");
    let owner = &run["owner"];
    assert_eq!(owner["course_id"], class.course.as_str(), "{owner}");
    assert_eq!(owner["course"], "VD-101");
    assert_eq!(owner["team_id"], class.team_a.as_str());
    assert_eq!(owner["team"], "Team A");
    assert_eq!(owner["author_id"], class.people[&Caller::StudentA].as_str());

    assert_eq!(
        names(&names_listed(&app, &class, Caller::StudentA).await),
        ["a", "bench", "reference"]
    );
    assert_eq!(
        names(&names_listed(&app, &class, Caller::BenchA).await),
        ["a", "bench", "reference"]
    );
    assert_eq!(
        names(&names_listed(&app, &class, Caller::StudentB).await),
        ["b", "reference"]
    );
    assert_eq!(
        names(&names_listed(&app, &class, Caller::Ta).await),
        ["a", "b", "bench", "reference"]
    );
    let elsewhere = names_listed(&app, &class, Caller::OtherInstructor).await;
    assert_eq!(names(&elsewhere), ["elsewhere"]);
    assert_eq!(elsewhere[0].1["course_id"], class.other_course.as_str());
    assert_eq!(
        names(&names_listed(&app, &class, Caller::SiteAdmin).await).len(),
        5
    );

    // After release: every team of the course, other teams without their names.
    let store = Store::open(&app.database).await.expect("store");
    store
        .set_release(&class.course, Some("2001-01-01T00:00:00Z"), false)
        .await
        .expect("release");
    store.close().await;
    let listed = names_listed(&app, &class, Caller::StudentA).await;
    assert_eq!(names(&listed), ["a", "b", "bench", "reference"]);
    let b = &listed[1].1;
    assert_eq!(b["course_id"], class.course.as_str(), "{b}");
    assert!(
        b.get("team").is_none() && b.get("team_id").is_none() && b.get("author").is_none(),
        "{b}"
    );
    assert_eq!(listed[0].1["team"], "Team A");
    // A course that shows team names shows them after release.
    let store = Store::open(&app.database).await.expect("store");
    store
        .set_release(&class.course, Some("2001-01-01T00:00:00Z"), true)
        .await
        .expect("release");
    store.close().await;
    let listed = names_listed(&app, &class, Caller::StudentA).await;
    assert_eq!(listed[1].1["team_id"], class.team_b.as_str());
    assert_eq!(listed[1].1["team"], "Team B");
}
