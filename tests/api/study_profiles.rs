//! A fit's or sweep's road profile is kept in `profiles` as a run's is: the job's row holds
//! a stub, the samples are stored once and shared, the job computes with them bit for bit
//! (a sweep's chunks read their sweep's), and the profile stays while a job refers to it.

use crate::helpers::{spawn_app_with, table1};
use serde_json::{Value, json};

/// A road profile of `points` points 1 ms apart, of amplitude `amplitude_m` [m].
fn profile(points: u32, amplitude_m: f64) -> Value {
    let t_s: Vec<f64> = (0..points).map(|k| f64::from(k) * 1e-3).collect();
    let z_r_m: Vec<f64> = (0..points)
        .map(|k| amplitude_m * ((f64::from(k) * 9e-3).sin() + (f64::from(k) * 4e-2).sin() / 3.0))
        .collect();
    json!({"kind": "profile", "t_s": t_s, "z_r_m": z_r_m})
}

/// Each value of a samples channel as its bits.
fn bits(samples: &Value, channel: &str) -> Vec<u64> {
    let values = samples[channel].as_array().expect("a channel");
    values
        .iter()
        .map(|x| x.as_f64().unwrap().to_bits())
        .collect()
}

#[tokio::test]
async fn a_chunked_sweeps_profile_is_stored_once_and_its_traces_are_driven_by_it_exactly() {
    // Two points a chunk: the four points are two chunks and an assembly, each reading the
    // sweep's profile.
    let app = spawn_app_with(|c| c.sweep_chunk_work = 2 * 1001).await;
    let road = profile(20_000, 0.01);
    let base = json!({"params": table1(), "excitation": road, "duration_s": 2,
        "sample_rate_hz": 500});
    let sweep = json!({"base": base, "vary": {"k_s": [100, 200, 300, 400]},
        "store_traces": [1, 3]});
    let done = app.submit_and_follow("/api/v1/sweeps", &sweep).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    // The sweep's row keeps the stub; the chunks' rows only their points.
    let stub = "select count(*) from jobs where kind = 'sweep' and parent_seq is null \
                and profile_digest is not null and length(spec) < 1000";
    assert_eq!(app.count(stub).await, 1);
    assert_eq!(app.count("select count(*) from profiles").await, 1);
    assert_eq!(
        app.count("select count(*) from jobs where parent_seq is not null")
            .await,
        3
    );
    // Each trace equals the simulation of its point submitted on its own, bit for bit.
    let traces = done["result"]["traces"].as_array().expect("traces").clone();
    assert_eq!(traces.len(), 2);
    let mut runs = Vec::new();
    for (trace, k_s) in traces.iter().zip([200, 400]) {
        let mut alone = base.clone();
        alone["params"]["k_s"] = json!(k_s);
        let run = app.submit_and_follow("/api/v1/simulations", &alone).await;
        assert_eq!(run["status"], "succeeded", "{run}");
        let trace_id = trace["run"].as_str().expect("a trace run");
        let alone_id = run["id"].as_str().unwrap();
        let [a, b] = [trace_id, alone_id].map(|id| format!("/api/v1/runs/{id}/samples"));
        let ((sa, a), (sb, b)) = (app.get_json(&a).await, app.get_json(&b).await);
        assert_eq!((sa, sb), (200, 200), "{a} {b}");
        for channel in ["z_s", "z_u", "z_r"] {
            assert!(
                bits(&a, channel) == bits(&b, channel),
                "{channel} at k_s {k_s}"
            );
        }
        runs.extend([trace_id.to_string(), alone_id.to_string()]);
    }
    // Four runs and the sweep share the one profile; it stays once they are deleted, with
    // the sweep that refers to it.
    assert_eq!(app.count("select count(*) from profiles").await, 1);
    for run in &runs {
        let (status, body) = app.delete(&format!("/api/v1/runs/{run}")).await;
        assert_eq!(status, 204, "{body}");
    }
    assert_eq!(app.count("select count(*) from runs").await, 0);
    assert_eq!(app.count("select count(*) from profiles").await, 1);
}

#[tokio::test]
async fn a_fit_of_a_road_driven_track_reads_its_profile_back_and_finds_the_bench() {
    let app = spawn_app_with(|_| ()).await;
    // The track: the bench on this road, filmed at 60 fps, its marker 0.37 m up.
    let road = profile(4_001, 0.01);
    let bench = json!({"params": table1(), "excitation": road, "duration_s": 4,
        "sample_rate_hz": 60});
    let run = app.submit_and_follow("/api/v1/simulations", &bench).await;
    assert_eq!(run["status"], "succeeded", "{run}");
    let link = format!(
        "/api/v1/runs/{}/samples?channels=t,z_s",
        run["id"].as_str().unwrap()
    );
    let (status, samples) = app.get_json(&link).await;
    assert_eq!(status, 200, "{samples}");
    let value = |v: &Value| v.as_f64().unwrap();
    let t: Vec<f64> = samples["t"].as_array().unwrap().iter().map(value).collect();
    let z: Vec<f64> = samples["z_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(value)
        .collect();
    let z: Vec<f64> = z.iter().map(|z| z + 0.37).collect();
    let experiment = app.upload_track(&t, &z).await;
    let mut start = table1();
    start["k_s"] = json!(160);
    start["c_s"] = json!(10);
    let fit = json!({"experiment": experiment, "model": start, "excitation": road,
        "free": ["k_s", "c_s", "offset"], "compare_models": false});
    let body = app.submit_and_follow("/api/v1/fits", &fit).await;
    assert_eq!(body["status"], "succeeded", "{body}");
    let stub = "select count(*) from jobs where kind = 'fit' \
                and profile_digest is not null and length(spec) < 1000";
    assert_eq!(app.count(stub).await, 1);
    assert_eq!(app.count("select count(*) from profiles").await, 1);
    // The track is written to the micrometre: the fit finds the bench's k_s and c_s
    // (200 N/m, 8 N·s/m) within 1 %.
    let estimate = |p: &str| value(&body["result"]["fit"]["estimates"][p]["value"]);
    assert!((estimate("k_s") / 200.0 - 1.0).abs() < 0.01, "{body}");
    assert!((estimate("c_s") / 8.0 - 1.0).abs() < 0.01, "{body}");
}

#[tokio::test]
async fn a_sweeps_profile_stored_whole_by_an_earlier_version_is_moved_apart_at_the_next_start() {
    let app = spawn_app_with(|c| c.workers = 0).await;
    let base = json!({"params": table1(), "excitation": profile(3_000, 0.01), "duration_s": 2,
        "sample_rate_hz": 500});
    let sweep = json!({"base": base, "vary": {"k_s": [100, 200]}, "store_traces": [1]});
    let (status, queued) = app.post_json("/api/v1/sweeps", &sweep).await;
    assert_eq!(status, 202, "{queued}");
    let id = queued["id"].as_str().unwrap().to_string();
    let database = app.database.clone();
    let dir = app.stop().await;
    // The row as a version before `jobs.profile_digest` wrote it: the profile whole.
    let request = serde_json::from_value(sweep.clone()).expect("a sweep request");
    let whole = quartercar::jobs::JobSpec::Sweep(Box::new(request))
        .encode()
        .unwrap();
    assert!(
        whole.contains(r#"{"kind":"profile","t_s":"#),
        "{}",
        &whole[..200]
    );
    let old_row =
        format!("update jobs set spec = '{whole}', profile_digest = null where id = '{id}'");
    crate::helpers::raw_rows::<(i64,)>(&database, &old_row).await;
    crate::helpers::raw_rows::<(i64,)>(&database, "delete from profiles").await;
    let app = crate::helpers::start_app_at_database(dir, &database, |_| ()).await;
    let kept = "select count(*) from jobs where profile_digest is not null \
                and length(spec) < 1000";
    assert_eq!(app.count(kept).await, 1);
    let done = app.follow(queued["links"]["self"].as_str().unwrap()).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    // The trace was driven by the profile the row held.
    let trace = done["result"]["traces"][0]["run"]
        .as_str()
        .expect("a trace");
    let (status, run) = app.get_json(&format!("/api/v1/runs/{trace}")).await;
    assert_eq!(status, 200, "{run}");
    assert_eq!(run["excitation"], base["excitation"]);
    assert_eq!(app.count("select count(*) from profiles").await, 1);
}
