//! Lists a class needs: fits and sweeps (newest first, paginated, by status) and the runs
//! list as a spreadsheet-safe CSV.

use crate::contract_common::post_as;
use crate::helpers::{TestApp, harmonic_request, spawn_app, spawn_app_with, table1};
use serde_json::{Value, json};

/// A free decay of the sprung marker at 60 fps: held until 0.2 s, then 1.7 Hz.
fn decay_track() -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..300).map(|k| f64::from(k) / 60.0).collect();
    let z = t
        .iter()
        .map(|t| {
            let s = (t - 0.2).max(0.0);
            0.37 + 0.05 * (-2.4 * s).exp() * (2.0 * std::f64::consts::PI * 1.72 * s).cos()
        })
        .collect();
    (t, z)
}

async fn ids(app: &TestApp, path: &str) -> (Vec<String>, Option<String>) {
    let (status, page) = app.get_json(path).await;
    assert_eq!(status, 200, "{path}: {page}");
    let ids = page["studies"]
        .as_array()
        .unwrap_or_else(|| panic!("{path}: {page}"))
        .iter()
        .map(|s| s["id"].as_str().unwrap().to_string())
        .collect();
    (ids, page["next_cursor"].as_str().map(str::to_string))
}

#[tokio::test]
async fn fits_and_sweeps_are_listed_newest_first_by_page_and_status() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let (t, z) = decay_track();
    let experiment = app.upload_track(&t, &z).await;
    let fit = json!({"experiment": experiment, "model": table1(), "free": ["k_s", "c_s"]});
    let mut fits = Vec::new();
    for _ in 0..3 {
        let (status, body) = app.post_json("/api/v1/fits", &fit).await;
        assert_eq!(status, 202, "{body}");
        fits.push(body["id"].as_str().unwrap().to_string());
    }
    let sweep = json!({"base": harmonic_request(), "vary": {"k_s": [150, 250]}});
    let (status, body) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{body}");
    let sweep_id = body["id"].as_str().unwrap().to_string();
    let (status, _) = app.delete(&format!("/api/v1/jobs/{}", fits[1])).await;
    assert_eq!(status, 200);

    let newest_first: Vec<String> = fits.iter().rev().cloned().collect();
    let (all, next) = ids(&app, "/api/v1/fits").await;
    assert_eq!((all, next), (newest_first.clone(), None));
    let (page, next) = ids(&app, "/api/v1/fits?limit=2").await;
    assert_eq!(page, newest_first[..2]);
    let next = next.expect("a cursor to the next page");
    let (rest, last) = ids(&app, &format!("/api/v1/fits?limit=2&cursor={next}")).await;
    assert_eq!((rest, last), (newest_first[2..].to_vec(), None));
    let (queued, _) = ids(&app, "/api/v1/fits?status=queued").await;
    assert_eq!(queued, [fits[2].clone(), fits[0].clone()]);
    let (cancelled, _) = ids(&app, "/api/v1/fits?status=cancelled").await;
    assert_eq!(cancelled, [fits[1].clone()]);
    let (sweeps, _) = ids(&app, "/api/v1/sweeps").await;
    assert_eq!(sweeps, std::slice::from_ref(&sweep_id));

    let (_, page) = app.get_json("/api/v1/fits?limit=1").await;
    let item = &page["studies"][0];
    assert_eq!(item["kind"], "fit");
    assert_eq!(item["status"], "queued");
    assert_eq!(item["links"]["self"], format!("/api/v1/fits/{}", fits[2]));
    let (_, page) = app.get_json("/api/v1/sweeps").await;
    assert_eq!(
        page["studies"][0]["links"]["self"],
        format!("/api/v1/sweeps/{sweep_id}")
    );

    for (query, parameter) in [
        ("status=done", "status"),
        ("limit=0", "limit"),
        ("cursor=zz", "cursor"),
        ("colour=red", "colour"),
    ] {
        for list in ["fits", "sweeps"] {
            let (status, problem) = app.get_json(&format!("/api/v1/{list}?{query}")).await;
            assert_eq!(status, 422, "{list}?{query}: {problem}");
            assert_eq!(problem["code"], "invalid_parameters");
            assert_eq!(problem["parameter"], parameter, "{problem}");
        }
    }
    let (_, doc) = app.get_json("/api/v1/openapi.json").await;
    for list in ["/api/v1/fits", "/api/v1/sweeps"] {
        let get = &doc["paths"][list]["get"];
        assert!(get.is_object(), "{list} has no GET in the OpenAPI document");
        let names: Vec<&str> = get["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["status", "limit", "cursor"], "{list}");
    }
    app.stop().await;
}

/// One CSV line split into cells (quoted cells may hold commas and doubled quotes).
fn cells(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    out.push(cell);
    out
}

#[tokio::test]
async fn the_runs_list_downloads_as_csv_with_every_text_cell_defused() {
    let app = spawn_app().await;
    let mut sim = json!({
        "name": "=HYPERLINK(\"http://example.invalid\",\"open\")",
        "params": table1(),
        "excitation": {"kind": "release", "displacement_m": 0.02},
        "duration_s": 10, "sample_rate_hz": 200,
        "tags": {"group": "3", "-x": "@y"}
    });
    let (status, run) = app.post_json("/api/v1/simulations", &sim).await;
    assert_eq!(status, 202, "{run}");
    let release = app
        .follow(&format!("/api/v1/runs/{}", run["id"].as_str().unwrap()))
        .await;
    assert_eq!(release["status"], "succeeded", "{release}");
    sim["name"] = json!("\tplain");
    sim["tags"] = json!({});
    let (_, second) = app.post_json("/api/v1/simulations", &sim).await;
    app.follow(&format!("/api/v1/runs/{}", second["id"].as_str().unwrap()))
        .await;

    let r = app.get("/api/v1/runs?format=csv&kind=simulation").await;
    assert_eq!(r.status().as_u16(), 200);
    let header = |name: &str| {
        r.headers()
            .get(name)
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string()
    };
    assert!(header("content-type").starts_with("text/csv"));
    assert_eq!(
        header("content-disposition"),
        "attachment; filename=\"runs.csv\""
    );
    let text = r.text().await.unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "id,name,kind,status,created_at,m_s,m_u,k_s,c_s,k_t,c_t,tags,f_hz,zeta"
    );
    assert_eq!(lines.len(), 3, "{text}");
    // Newest first, as the list.
    let newest = cells(lines[1]);
    assert_eq!(newest[0], second["id"].as_str().unwrap());
    assert_eq!(newest[1], "'\tplain");
    assert_eq!(newest[11], "");
    let row = cells(lines[2]);
    assert_eq!(row[0], release["id"].as_str().unwrap());
    assert_eq!(row[1], "'=HYPERLINK(\"http://example.invalid\",\"open\")");
    assert!(
        lines[2].contains("\"'=HYPERLINK(\"\"http://example.invalid\"\",\"\"open\"\")\""),
        "{}",
        lines[2]
    );
    assert_eq!(
        &row[2..5],
        [
            "simulation",
            "succeeded",
            release["created_at"].as_str().unwrap()
        ]
    );
    assert_eq!(
        &row[5..11],
        ["1.6", "0.6", "200.0", "8.0", "10000.0", "0.0"]
    );
    assert_eq!(row[11], "'-x=@y;group=3");
    let analysed = |key: &str| release["analysis"]["z_s"]["free"][key].as_f64().unwrap();
    assert_eq!(
        row[12].parse::<f64>().unwrap(),
        analysed("natural_frequency_hz")
    );
    assert_eq!(row[13].parse::<f64>().unwrap(), analysed("damping_ratio"));

    // An experiment without parameters leaves their cells empty; the filters apply.
    let t: Vec<f64> = (0..120).map(|k| f64::from(k) / 60.0).collect();
    let z: Vec<f64> = t.iter().map(|t| 0.3 + 0.01 * (9.0 * t).sin()).collect();
    app.upload_track(&t, &z).await;
    let text = app
        .get("/api/v1/runs?format=csv&kind=experiment")
        .await
        .text()
        .await
        .unwrap();
    let row = cells(text.lines().nth(1).unwrap());
    assert_eq!(row[2], "experiment");
    assert!(row[5..11].iter().all(String::is_empty), "{row:?}");
    let r = post_as(&app, "/api/v1/runs?format=csv", None, "").await;
    assert_eq!(r.status().as_u16(), 405);
    let (status, problem) = app.get_json("/api/v1/runs?format=xlsx").await;
    assert_eq!(status, 422);
    assert_eq!(problem["parameter"], "format");
    app.stop().await;
}

#[tokio::test]
async fn a_sweeps_csv_lists_the_varied_parameters_as_given_then_the_metrics_in_order() {
    let app = spawn_app().await;
    let base = harmonic_request().to_string();
    // Written by hand: the order of `vary` and `metrics` is the point.
    let body = format!(
        r#"{{"base": {base}, "vary": {{"k_s": [150, 250], "c_s": [4, 8, 12]}},
            "metrics": ["travel_rms_m", "body_zeta", "body_f_hz"]}}"#
    );
    let r = post_as(&app, "/api/v1/sweeps", Some("application/json"), &body).await;
    assert_eq!(r.status().as_u16(), 202);
    let sweep: Value = r.json().await.unwrap();
    let path = format!("/api/v1/sweeps/{}", sweep["id"].as_str().unwrap());
    let done = app.follow(&path).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(
        done["result"]["columns"],
        json!(["k_s", "c_s", "body_f_hz", "body_zeta", "travel_rms_m"])
    );
    let text = app
        .get(&format!("{path}?format=csv"))
        .await
        .text()
        .await
        .unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "k_s,c_s,body_f_hz,body_zeta,travel_rms_m");
    // The last parameter named changes fastest.
    let points: Vec<(&str, &str)> = lines[1..]
        .iter()
        .map(|l| {
            let mut c = l.split(',');
            (c.next().unwrap(), c.next().unwrap())
        })
        .collect();
    assert_eq!(
        points,
        [
            ("150.0", "4.0"),
            ("150.0", "8.0"),
            ("150.0", "12.0"),
            ("250.0", "4.0"),
            ("250.0", "8.0"),
            ("250.0", "12.0")
        ]
    );
    app.stop().await;
}

#[tokio::test]
async fn repeated_filters_are_capped_with_a_named_422_and_work_up_to_the_cap() {
    let app = spawn_app().await;
    let (status, run) = app
        .post_json("/api/v1/simulations?wait=30", &harmonic_request())
        .await;
    assert_eq!(status, 201, "{run}");
    // 32 filters of each kind still make one query that answers.
    let tags: String = (0..32).map(|k| format!("&tag=k{k}:v")).collect();
    let params: String = (0..32).map(|_| "&param=k_s:1:1000").collect();
    for query in [tags.clone(), params.clone()] {
        let (status, page) = app.get_json(&format!("/api/v1/runs?limit=5{query}")).await;
        assert_eq!(status, 200, "{page}");
    }
    let (_, page) = app.get_json(&format!("/api/v1/runs?limit=5{params}")).await;
    assert_eq!(
        page["runs"].as_array().map(Vec::len),
        Some(1),
        "k_s 200 is in range 32 times"
    );
    // Beyond it (the 500 and 1,000 filters that once reached SQLite's depth limit): 422.
    let many_tags: String = (0..1000).map(|k| format!("&tag=k{k}:v")).collect();
    let many_params: String = (0..500).map(|_| "&param=k_s:1:1000").collect();
    for (name, path) in [
        ("tag", format!("/api/v1/runs?limit=5{many_tags}")),
        ("param", format!("/api/v1/runs?limit=5{many_params}")),
        ("tag", format!("/api/v1/aggregates?tag=a:b{many_tags}")),
    ] {
        let (status, problem) = app.get_json(&path).await;
        assert_eq!(status, 422, "{name}: {problem}");
        assert_eq!(problem["code"], "invalid_parameters", "{problem}");
        assert_eq!(problem["parameter"], name, "{problem}");
        assert!(
            problem["detail"].as_str().is_some_and(|d| d.contains("32")),
            "{problem}"
        );
    }
}
