//! Duplicates are the same bytes read with the same options by the same owner: anything
//! else is a run of its own, and earlier uploads are keyed when the server starts.

use crate::helpers::{Answer, TestApp, fixture, spawn_app, spawn_app_on_first_release_db};
use serde_json::Value;

const TAB: &str = "sample_tracker_tab.txt";

async fn upload(app: &TestApp, query: &str) -> Answer {
    let bytes = fixture(TAB);
    app.post_raw("/api/v1/experiments", query, "text/plain", &bytes)
        .await
}

#[tokio::test]
async fn the_same_bytes_read_another_way_are_a_run_of_their_own() {
    let app = spawn_app().await;
    let first = upload(&app, "").await;
    assert_eq!(
        (first.status, &first.body["duplicate"]),
        (201, &Value::Bool(false))
    );
    let rest = first.body["analysis"]["z_s"]["rest_value_m"]
        .as_f64()
        .unwrap();

    let in_cm = upload(&app, "units=cm").await;
    assert_eq!(in_cm.status, 201, "{}", in_cm.body);
    assert_ne!(in_cm.body["id"], first.body["id"]);
    assert_eq!(in_cm.body["experiment"]["metadata"]["units"], "cm");
    let rest_cm = in_cm.body["analysis"]["z_s"]["rest_value_m"]
        .as_f64()
        .unwrap();
    assert!((rest_cm - rest / 100.0).abs() < 1e-9, "{rest_cm} vs {rest}");

    // The same reading again is the run just stored.
    let again = upload(&app, "units=cm").await;
    assert_eq!(
        (again.status, &again.body["duplicate"]),
        (200, &Value::Bool(true))
    );
    assert_eq!(again.body["id"], in_cm.body["id"]);

    let others = [
        "fps=59.94",
        "sprung=mass+A",
        "test=forced&rpm=90",
        "test=forced&rpm=90&lobes=2",
        "load_kg=2",
        "m_s=1.6&m_u=0.6&k_s=200&c_s=8&k_t=10000",
    ];
    let mut ids = vec![first.body["id"].clone(), in_cm.body["id"].clone()];
    for query in others {
        let run = upload(&app, query).await;
        assert_eq!(
            (run.status, &run.body["duplicate"]),
            (201, &Value::Bool(false)),
            "{query}: {}",
            run.body
        );
        assert!(!ids.contains(&run.body["id"]), "{query}");
        ids.push(run.body["id"].clone());
    }
    assert_eq!(app.runs().await.len(), 8);
}

#[tokio::test]
async fn labels_do_not_make_a_new_run_but_a_copy_does_and_the_preview_says_which_run() {
    let app = spawn_app().await;
    let first = upload(&app, "name=group+1&tag=group:1").await;
    assert_eq!(first.status, 201);
    let preview = app
        .post_raw(
            "/api/v1/experiments/preview",
            "name=group+2",
            "text/plain",
            &fixture(TAB),
        )
        .await;
    assert_eq!(preview.body["duplicate_of"], first.body["id"]);
    let in_cm = app
        .post_raw(
            "/api/v1/experiments/preview",
            "units=cm",
            "text/plain",
            &fixture(TAB),
        )
        .await;
    assert_eq!(in_cm.body["duplicate_of"], Value::Null);

    let again = app
        .post_multipart(
            "/api/v1/experiments",
            "",
            TAB,
            &fixture(TAB),
            &[("name", "group 2"), ("tag", "group:2")],
        )
        .await;
    assert_eq!(
        (again.status, &again.body["duplicate"]),
        (200, &Value::Bool(true))
    );
    assert_eq!(again.body["id"], first.body["id"]);
    assert_eq!(again.body["name"], "group 1");

    let copy = upload(&app, "name=group+2&tag=group:2&copy=true").await;
    assert_eq!(
        (copy.status, &copy.body["duplicate"]),
        (201, &Value::Bool(false))
    );
    assert_eq!(copy.body["name"], "group 2");
    assert_eq!(copy.body["tags"]["group"], "2");
    assert_eq!(app.runs().await.len(), 2);
}

#[tokio::test]
async fn an_upload_stored_by_the_first_release_is_keyed_at_start() {
    // The first release's database holds the run "bench track", an upload of this file
    // read with the default options.
    let app = spawn_app_on_first_release_db().await;
    let again = upload(&app, "").await;
    assert_eq!(
        (again.status, &again.body["duplicate"]),
        (200, &Value::Bool(true)),
        "{}",
        again.body
    );
    assert_eq!(again.body["name"], "bench track");
    let in_cm = upload(&app, "units=cm").await;
    assert_eq!(in_cm.status, 201, "{}", in_cm.body);
}
