//! A personal server (no accounts, loopback only) has an ambient owner: whoever reaches
//! it. A change a browser says another site's page made is refused, so a page elsewhere
//! cannot post a `text/plain` upload, a form or a `fetch` to a student's own server;
//! its own pages and scripts (which send neither `Origin` nor `Sec-Fetch-Site`) are served.

use crate::helpers::{fixture, harmonic_request, spawn_app};

#[tokio::test]
async fn a_personal_server_refuses_changes_from_another_sites_pages_and_serves_its_own_and_scripts()
{
    let app = spawn_app().await;
    let track = fixture("sample_tracker_tab.txt");
    let own = app.base.trim_end_matches('/').to_string();
    let upload = |headers: &[(&str, &str)]| {
        let mut request = app
            .client
            .post(app.url("/api/v1/experiments"))
            .header("content-type", "text/plain")
            .body(track.clone());
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        request.send()
    };
    for cross in [
        &[("origin", "http://evil.example")][..],
        &[("origin", "null")],
        &[
            ("sec-fetch-site", "cross-site"),
            ("origin", "http://evil.example"),
        ],
        &[("sec-fetch-site", "same-site")],
    ] {
        let r = upload(cross).await.unwrap();
        assert_eq!(r.status().as_u16(), 403, "{cross:?}");
        let problem: serde_json::Value = r.json().await.unwrap();
        assert_eq!(problem["code"], "cross_site", "{problem}");
    }
    let (status, runs) = app.get_json("/api/v1/runs").await;
    assert_eq!(status, 200);
    assert_eq!(
        runs["runs"],
        serde_json::json!([]),
        "a refused upload stored a run"
    );
    // Its own pages, and a script.
    let from_page = upload(&[("origin", own.as_str())]).await.unwrap();
    assert_eq!(from_page.status().as_u16(), 201);
    let from_fetch = upload(&[("sec-fetch-site", "same-origin")]).await.unwrap();
    assert_eq!(
        from_fetch.status().as_u16(),
        200,
        "the same bytes: a duplicate"
    );
    let (status, run) = app
        .post_json("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(status, 202, "{run}");
    // A delete from another site's page is refused too, and changes nothing; reading is
    // not a change (and the browser keeps the answer from that page).
    let link = format!("/api/v1/runs/{}", run["id"].as_str().unwrap());
    let r = app
        .client
        .delete(app.url(&link))
        .header("sec-fetch-site", "cross-site")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 403);
    let r = app
        .client
        .get(app.url(&link))
        .header("sec-fetch-site", "cross-site")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200, "the run is still there");
    app.stop().await;
}
