//! Lists carry summaries: a run's long road profile is left out of the runs list, whose
//! size stays bounded, and kept whole on the run resource.

use crate::helpers::{spawn_app_with, table1};
use serde_json::json;

#[tokio::test]
async fn the_runs_list_summarises_long_profiles_and_the_run_keeps_them_whole() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let points = 400_000;
    let t_s: Vec<f64> = (0..points).map(|k| f64::from(k) * 1e-3).collect();
    let z_r_m: Vec<f64> = (0..points)
        .map(|k| 0.01 * (f64::from(k) * 1e-2).sin())
        .collect();
    let request = json!({
        "name": "long profile",
        "params": table1(),
        "excitation": {"kind": "profile", "t_s": t_s, "z_r_m": z_r_m},
        "duration_s": 10,
        "sample_rate_hz": 1000
    });
    let mut ids = Vec::new();
    for _ in 0..3 {
        let (status, run) = app.post_json("/api/v1/simulations", &request).await;
        assert_eq!(status, 202, "{run}");
        ids.push(run["id"].as_str().unwrap().to_string());
    }
    let list = app.get("/api/v1/runs?limit=50").await;
    assert_eq!(list.status().as_u16(), 200);
    let text = list.text().await.unwrap();
    // Three runs whose profiles are ~8 MB of JSON each: the list is a few kilobytes.
    assert!(text.len() < 20_000, "{} bytes", text.len());
    let page: serde_json::Value = serde_json::from_str(&text).unwrap();
    let runs = page["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for run in runs {
        assert_eq!(
            run["excitation"],
            json!({"kind": "profile", "summary": true, "points": points, "duration_s": 399.999}),
        );
    }
    let (status, run) = app.get_json(&format!("/api/v1/runs/{}", ids[0])).await;
    assert_eq!(status, 200);
    assert_eq!(run["excitation"]["t_s"].as_array().unwrap().len(), 400_000);
    assert_eq!(
        run["excitation"]["z_r_m"].as_array().unwrap().len(),
        400_000
    );
    assert_eq!(run["excitation"]["z_r_m"][0].as_f64(), Some(0.0));
    assert!(run["excitation"].get("summary").is_none());
}

/// A simulation request driven by a road profile of `points` points of amplitude
/// `amplitude_m` [m].
fn profile_request(points: u32, amplitude_m: f64) -> serde_json::Value {
    let t_s: Vec<f64> = (0..points).map(|k| f64::from(k) * 1e-3).collect();
    let z_r_m: Vec<f64> = (0..points)
        .map(|k| amplitude_m * (f64::from(k) * 7e-3).sin() / 3.0)
        .collect();
    json!({
        "name": "profile",
        "params": table1(),
        "excitation": {"kind": "profile", "t_s": t_s, "z_r_m": z_r_m},
        "duration_s": 2,
        "sample_rate_hz": 500
    })
}

#[tokio::test]
async fn a_profile_is_stored_once_as_samples_and_goes_with_the_last_run_that_uses_it() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let points = 50_000;
    let (first, second) = (profile_request(points, 0.01), profile_request(points, 0.02));
    let mut ids = Vec::new();
    for request in [&first, &first, &second] {
        let (status, run) = app.post_json("/api/v1/simulations", request).await;
        assert_eq!(status, 202, "{run}");
        ids.push(run["id"].as_str().unwrap().to_string());
    }
    // Two profiles for three runs, each as two blobs of 8 bytes a point; the runs' rows
    // keep a stub of a few dozen bytes instead of ~1.9 MB of JSON.
    assert_eq!(app.count("select count(*) from profiles").await, 2);
    let blob_bytes = i64::from(points) * 8;
    let whole = format!(
        "select count(*) from profiles where points = {points} \
         and length(t_s) = {blob_bytes} and length(z_r_m) = {blob_bytes}"
    );
    assert_eq!(app.count(&whole).await, 2);
    let small = "select count(*) from runs where profile_digest is not null \
                 and length(excitation) < 100";
    assert_eq!(app.count(small).await, 3);
    // Each run serves its own profile whole, bit for bit.
    for (id, request) in ids.iter().zip([&first, &first, &second]) {
        let (status, run) = app.get_json(&format!("/api/v1/runs/{id}")).await;
        assert_eq!(status, 200, "{run}");
        for field in ["t_s", "z_r_m"] {
            let (served, sent) = (&run["excitation"][field], &request["excitation"][field]);
            let bits = |v: &serde_json::Value| -> Vec<u64> {
                let values = v.as_array().expect("an array");
                values
                    .iter()
                    .map(|x| x.as_f64().unwrap().to_bits())
                    .collect()
            };
            assert!(bits(served) == bits(sent), "{field} of run {id} differs");
        }
        assert_eq!(run["excitation"]["kind"], "profile");
        assert_eq!(run["excitation"].as_object().unwrap().len(), 3);
    }
    // The list carries the summary of each.
    for run in app.runs().await {
        assert_eq!(
            run["excitation"],
            json!({"kind": "profile", "summary": true, "points": points, "duration_s": 49.999}),
        );
    }
    // The shared profile stays while a run uses it.
    let orphans = "select count(*) from profiles p \
                   where not exists (select 1 from runs r where r.profile_digest = p.digest)";
    for (deleted, left) in ids.iter().zip([2, 1, 0]) {
        let (status, body) = app.delete(&format!("/api/v1/runs/{deleted}")).await;
        assert_eq!(status, 204, "{body}");
        assert_eq!(app.count("select count(*) from profiles").await, left);
        assert_eq!(app.count(orphans).await, 0);
    }
}

#[tokio::test]
async fn a_profile_run_is_simulated_from_its_stored_samples() {
    let app = crate::helpers::spawn_app().await;
    let request = profile_request(2_001, 0.01);
    let run = app.submit_and_follow("/api/v1/simulations", &request).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let id = run["id"].as_str().unwrap();
    let (status, samples) = app
        .get_json(&format!("/api/v1/runs/{id}/samples?channels=t,z_r"))
        .await;
    assert_eq!(status, 200, "{samples}");
    // The profile's points fall on the run's grid (1 ms apart, the grid 2 ms): the road
    // is the profile at every second point, exactly.
    let t_s = request["excitation"]["t_s"].as_array().unwrap();
    let z_r_m = request["excitation"]["z_r_m"].as_array().unwrap();
    let (t, z_r) = (
        samples["t"].as_array().unwrap(),
        samples["z_r"].as_array().unwrap(),
    );
    assert_eq!(z_r.len(), 1_001);
    for k in 0..z_r.len() {
        let (time, z) = (t[k].as_f64().unwrap(), z_r[k].as_f64().unwrap());
        assert!(
            (time - t_s[2 * k].as_f64().unwrap()).abs() < 1e-12,
            "t at {k}"
        );
        let expected = z_r_m[2 * k].as_f64().unwrap();
        assert!(
            (z - expected).abs() <= 1e-15,
            "z_r at {k}: {z} vs {expected}"
        );
    }
}

#[tokio::test]
async fn a_profile_stored_whole_by_an_earlier_version_is_moved_apart_at_the_next_start() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let request = profile_request(1_000, 0.01);
    let (status, run) = app.post_json("/api/v1/simulations", &request).await;
    assert_eq!(status, 202, "{run}");
    let id = run["id"].as_str().unwrap().to_string();
    let database = app.database.clone();
    let dir = app.stop().await;
    // The row as a version before `profiles` wrote it: the excitation whole, no digest.
    let whole = serde_json::to_string(&request["excitation"]).unwrap();
    assert!(
        whole.starts_with(r#"{"kind":"profile","#),
        "{}",
        &whole[..40]
    );
    let old_row =
        format!("update runs set excitation = '{whole}', profile_digest = null where id = '{id}'");
    crate::helpers::raw_rows::<(i64,)>(&database, &old_row).await;
    crate::helpers::raw_rows::<(i64,)>(&database, "delete from profiles").await;
    let app = crate::helpers::start_app_at_database(dir, &database, |c| c.workers = 0).await;
    assert_eq!(app.count("select count(*) from profiles").await, 1);
    let small = "select count(*) from runs where profile_digest is not null \
                 and length(excitation) < 100";
    assert_eq!(app.count(small).await, 1);
    let (status, served) = app.get_json(&format!("/api/v1/runs/{id}")).await;
    assert_eq!(status, 200, "{served}");
    assert_eq!(served["excitation"], request["excitation"]);
}
