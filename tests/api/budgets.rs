//! Job budgets: a job that would step, evaluate or allocate past its budget fails as a
//! `budget_exceeded` problem naming the budget, and the server stays small and serving.

use crate::binary::start_with;
use crate::helpers::{fixture, follow_url, harmonic_request, release_track, spawn_app_with};
use quartercar::model::budget::Budget;
use serde_json::{Value, json};

/// The fit that used to take the server's memory at ~300 MB/s until the kernel killed it:
/// near-zero stiffnesses and a free `t0` let the solver try a release 74 000 s before the
/// track, a simulation of 74 M samples.
fn runaway_fit(experiment: &str) -> Value {
    json!({
        "experiment": experiment,
        "model": {"m_s": 2.5, "m_u": 0.6, "k_s": 0.001, "c_s": 10, "k_t": 0.001},
        "lift": "body",
        "free": ["k_s", "c_s", "offset", "t0"]
    })
}

fn assert_budget_problem(doc: &Value, budget: &str) {
    assert_eq!(doc["status"], "failed", "{doc}");
    let problem = &doc["problem"];
    assert_eq!(problem["code"], "budget_exceeded", "{doc}");
    assert_eq!(problem["type"], "/docs/problems#budget_exceeded");
    assert_eq!(problem["budget"], budget, "{doc}");
    assert!(problem["limit"].as_u64().is_some(), "{doc}");
    assert!(
        problem["needed"].as_u64().unwrap() > problem["limit"].as_u64().unwrap(),
        "{doc}"
    );
    let detail = doc["error"].as_str().unwrap();
    assert!(detail.contains(&format!("{budget} budget")), "{detail}");
    assert_eq!(problem["detail"], detail);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_runaway_fit_fails_on_its_memory_budget_while_the_server_stays_small() {
    let dir = tempfile::tempdir().unwrap();
    let server = start_with(&dir.path().join("budget.db"), 1, &[]);
    let client = reqwest::Client::new();
    let upload = client
        .post(format!("{}/api/v1/experiments", server.base))
        .header("content-type", "text/plain")
        .body(fixture("sample_tracker_tab.txt"))
        .send()
        .await
        .unwrap();
    assert_eq!(upload.status().as_u16(), 201);
    let experiment: Value = upload.json().await.unwrap();
    let accepted = client
        .post(format!("{}/api/v1/fits", server.base))
        .json(&runaway_fit(experiment["id"].as_str().unwrap()))
        .send()
        .await
        .unwrap();
    assert_eq!(accepted.status().as_u16(), 202);
    let accepted: Value = accepted.json().await.unwrap();
    let link = accepted["links"]["self"].as_str().unwrap();
    let fit = follow_url(&client, &format!("{}{link}", server.base)).await;
    assert_budget_problem(&fit, "memory");
    // The 74 M-sample trial needed 3.6 GB of buffers; it was refused before allocation.
    assert!(
        fit["problem"]["needed"].as_u64().unwrap() > 3_000_000_000,
        "{fit}"
    );
    let (rss, peak) = server.rss_kb();
    // A server that serves and fits small tracks stays well under 100 MB here; 1 GiB is a
    // generous bound, far below the 24 GB the fit used to reach.
    assert!(peak < 1 << 20, "peak RSS {peak} kB (now {rss} kB)");
    let health = client
        .get(format!("{}/healthz", server.base))
        .send()
        .await
        .unwrap();
    assert_eq!(health.status().as_u16(), 200, "the server still serves");
}

#[tokio::test]
async fn a_simulation_past_the_step_budget_fails_naming_it() {
    let app = spawn_app_with(|c| {
        c.job_budget = Budget {
            steps: 5_000,
            ..Budget::default()
        };
    })
    .await;
    // 10 s at 1 kHz: 10 001 samples, one step each.
    let run = app
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_budget_problem(&run, "steps");
    assert_eq!(run["problem"]["limit"], 5_000);
    assert_eq!(run["problem"]["setting"], "--job-max-steps");
    let job = app.follow(run["links"]["job"].as_str().unwrap()).await;
    assert_budget_problem(&job, "steps");
    let (status, _) = app
        .get_json(&format!(
            "/api/v1/runs/{}/samples",
            run["id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(status, 409, "a failed run has no samples");
}

#[tokio::test]
async fn a_fit_past_its_evaluation_budget_fails_naming_it() {
    let app = spawn_app_with(|c| {
        c.job_budget = Budget {
            evaluations: 4,
            ..Budget::default()
        };
    })
    .await;
    let (t, z) = release_track(0.0, 0.7e-3, 1);
    let experiment = app.upload_track(&t, &z).await;
    let fit = app
        .submit_and_follow(
            "/api/v1/fits",
            &json!({
                "experiment": experiment,
                "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 150, "c_s": 5, "k_t": 10000},
                "free": ["k_s", "c_s", "offset", "t0", "z0"]
            }),
        )
        .await;
    assert_budget_problem(&fit, "evaluations");
    assert_eq!(fit["problem"]["limit"], 4);
    assert!(fit["result"].is_null(), "{fit}");
}

#[tokio::test]
async fn a_sweep_past_the_step_budget_fails_and_a_job_within_it_succeeds() {
    let app = spawn_app_with(|c| {
        c.job_budget = Budget {
            steps: 100_000,
            ..Budget::default()
        };
    })
    .await;
    let sweep = |steps: u32| {
        json!({
            "base": {
                "name": "budget",
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
                "duration_s": 1,
                "sample_rate_hz": 1000
            },
            "vary": {"k_s": {"from": 100, "to": 400, "steps": steps}}
        })
    };
    // 200 points of 1 001 samples: twice the budget.
    let over = app.submit_and_follow("/api/v1/sweeps", &sweep(200)).await;
    assert_budget_problem(&over, "steps");
    let within = app.submit_and_follow("/api/v1/sweeps", &sweep(50)).await;
    assert_eq!(within["status"], "succeeded", "{within}");
    assert!(within.get("problem").is_none(), "{within}");
}

#[tokio::test]
async fn a_sweep_whose_kept_traces_pass_the_memory_budget_together_fails_naming_it() {
    // One simulation of 10 001 samples holds 6 buffers of 80 kB: 480 kB. The budget
    // allows two at once, not three.
    let per_simulation = 6 * 8 * 10_001;
    let app = spawn_app_with(|c| {
        c.job_budget = Budget {
            memory_bytes: 2 * per_simulation + per_simulation / 2,
            ..Budget::default()
        };
    })
    .await;
    let sweep = |traces: Vec<u32>| {
        json!({
            "base": {
                "name": "traces",
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
                "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
                "duration_s": 10,
                "sample_rate_hz": 1000
            },
            "vary": {"k_s": [150, 200, 250]},
            "store_traces": traces
        })
    };
    // Each trace fits alone; the third, simulated while the first two are kept, does not.
    let over = app
        .submit_and_follow("/api/v1/sweeps", &sweep(vec![0, 1, 2]))
        .await;
    assert_budget_problem(&over, "memory");
    assert_eq!(
        over["problem"]["needed"].as_u64(),
        Some(3 * per_simulation),
        "{over}"
    );
    let within = app
        .submit_and_follow("/api/v1/sweeps", &sweep(vec![0, 2]))
        .await;
    assert_eq!(within["status"], "succeeded", "{within}");
    assert_eq!(within["result"]["traces"].as_array().map(Vec::len), Some(2));
}

#[tokio::test]
async fn a_job_past_its_wall_time_is_stopped_and_failed_naming_it() {
    // A sweep of 19 000 points of the friction model, each 100 001 samples: 1.9·10⁹
    // point-samples of the adaptive integrator, minutes of work on any machine; its wall
    // time is one second. It is one job (not split into chunks, each with its own time).
    let app = spawn_app_with(|c| {
        c.max_job_time = std::time::Duration::from_secs(1);
        c.sweep_chunk_work = u64::MAX;
    })
    .await;
    let sweep = json!({
        "base": {
            "name": "endless",
            "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000, "f_c_s": 0.3},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9},
            "duration_s": 100,
            "sample_rate_hz": 1000
        },
        "vary": {"k_s": {"from": 100, "to": 400, "steps": 19_000}}
    });
    let started = std::time::Instant::now();
    let over = app.submit_and_follow("/api/v1/sweeps", &sweep).await;
    assert_budget_problem(&over, "wall_time");
    assert_eq!(over["problem"]["limit"], 1, "{over}");
    // Stopped at its next progress report, not run to its end, and not queued again.
    assert!(started.elapsed().as_secs() < 120, "{:?}", started.elapsed());
    let job = app.follow(over["links"]["job"].as_str().unwrap()).await;
    assert_eq!(
        (&job["status"], &job["attempts"]),
        (&json!("failed"), &json!(1)),
        "{job}"
    );
    let small = app
        .submit_and_follow("/api/v1/simulations", &harmonic_request())
        .await;
    assert_eq!(
        small["status"], "succeeded",
        "the server still computes: {small}"
    );
}

/// A simulation's analysis is charged too, beside its series, which stays charged while
/// it is analysed: a byte short of both, the run fails naming what it needed; with room
/// for both it succeeds.
#[tokio::test]
async fn a_simulation_whose_analysis_passes_the_memory_budget_fails_naming_it() {
    use quartercar::analysis::{ANALYSIS_BUFFERS, analysed_record};
    use quartercar::model::modal::modal_table;
    use quartercar::model::params::Params;
    let engine = 6 * 8 * 10_001;
    let wheel_hop_hz = modal_table(&Params::TABLE1).wheel_hop.f_natural_hz;
    let analysed = analysed_record(10_001, 1000.0, wheel_hop_hz).len();
    let analysis = ANALYSIS_BUFFERS * 8 * analysed;
    assert!(
        analysis > engine,
        "the case needs an analysis larger than the engine's buffers"
    );
    // The series stays charged while it is analysed: the analysis needs both.
    let needed = engine + analysis;
    for (memory_bytes, fits) in [(needed - 1, false), (needed, true)] {
        let app = spawn_app_with(|c| {
            c.job_budget = Budget {
                memory_bytes: memory_bytes as u64,
                ..Budget::default()
            };
        })
        .await;
        // 10 s at 1 kHz of the Table 1 bench: 10 001 samples.
        let run = app
            .submit_and_follow("/api/v1/simulations", &harmonic_request())
            .await;
        if fits {
            assert_eq!(run["status"], "succeeded", "{run}");
        } else {
            assert_budget_problem(&run, "memory");
            assert_eq!(
                run["problem"]["needed"].as_u64(),
                Some(needed as u64),
                "{run}"
            );
        }
        app.stop().await;
    }
}
