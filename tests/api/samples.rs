//! Bounded sample answers: time windows, min–max decimation keeping every peak, and the
//! cap on what one answer may hold, on a run of a million samples.

use crate::helpers::{TestApp, assert_problem, spawn_app, table1};
use serde_json::{Value, json};

/// A 100 s harmonic run at 10 kHz: 1 000 001 samples.
async fn million_sample_run(app: &TestApp) -> String {
    let run = app
        .submit_and_follow(
            "/api/v1/simulations",
            &json!({
                "name": "long harmonic",
                "params": table1(),
                "excitation": {"kind": "chirp", "amplitude_m": 0.01, "f_start_hz": 0.5, "f_end_hz": 20.0},
                "duration_s": 100,
                "sample_rate_hz": 10000
            }),
        )
        .await;
    assert_eq!(run["status"], "succeeded", "{run}");
    run["id"].as_str().unwrap().to_string()
}

fn floats(doc: &Value, name: &str) -> Vec<f64> {
    doc[name]
        .as_array()
        .unwrap_or_else(|| panic!("no column {name}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// The (t, z_s) rows of a CSV answer with a decimal comma.
async fn csv_rows(app: &TestApp, url: &str) -> Vec<(f64, f64)> {
    let r = app.get(url).await;
    assert_eq!(r.status().as_u16(), 200);
    let text = r.text().await.unwrap();
    assert_eq!(text.lines().next(), Some("t;z_s"));
    text.lines()
        .skip(1)
        .map(|l| {
            let mut cells = l.split(';').map(|c| c.replace(',', ".").parse().unwrap());
            (cells.next().unwrap(), cells.next().unwrap())
        })
        .collect()
}

fn extremes(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(*x), hi.max(*x))
        })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_huge_answer_is_refused_naming_max_points_and_windows_and_decimation_keep_the_truth() {
    let app = spawn_app().await;
    let id = million_sample_run(&app).await;
    let samples = |q: &str| format!("/api/v1/runs/{id}/samples?{q}");

    // Every channel of a million samples is more than one answer may hold.
    let body = assert_problem(app.get(&samples("")).await, 422, "response_too_large").await;
    assert_eq!(body["parameter"], "max_points");
    let fit = body["max_points"].as_u64().unwrap();
    assert!(
        body["detail"].as_str().unwrap().contains("t_from"),
        "{body}"
    );

    // Two channels in full fit; they are the reference for what follows.
    let (status, full) = app.get_json(&samples("channels=t,z_s,a_s")).await;
    assert_eq!(status, 200, "{full}");
    let (t, z_s, a_s) = (
        floats(&full, "t"),
        floats(&full, "z_s"),
        floats(&full, "a_s"),
    );
    assert_eq!(t.len(), 1_000_001);

    // Decimated: at most max_points rows, each a real sample, in time order, and every
    // channel's minimum and maximum (found here by a plain scan) kept.
    let (status, few) = app
        .get_json(&samples("channels=t,z_s,a_s&max_points=1000"))
        .await;
    assert_eq!(status, 200, "{few}");
    let (tk, zk, ak) = (floats(&few, "t"), floats(&few, "z_s"), floats(&few, "a_s"));
    // At least one row per bucket: 249 buckets of two channels.
    assert!(tk.len() <= 1000 && tk.len() >= 249, "{} rows", tk.len());
    assert!(tk.windows(2).all(|w| w[0] < w[1]));
    for (k, tv) in tk.iter().enumerate() {
        let row = (tv * 10_000.0).round() as usize;
        assert_eq!(
            (t[row], z_s[row], a_s[row]),
            (*tv, zk[k], ak[k]),
            "row {row}"
        );
    }
    assert_eq!(extremes(&zk), extremes(&z_s));
    assert_eq!(extremes(&ak), extremes(&a_s));
    // The hint of the refusal is an answer that is accepted.
    let (status, _) = app.get_json(&samples(&format!("max_points={fit}"))).await;
    assert_eq!(status, 200);

    // A window is the samples with t_from ≤ t ≤ t_to, exactly.
    let (status, part) = app
        .get_json(&samples("channels=t,z_s&t_from=10&t_to=10.5"))
        .await;
    assert_eq!(status, 200);
    let (tw, zw) = (floats(&part, "t"), floats(&part, "z_s"));
    assert_eq!(tw.len(), 5001);
    assert_eq!((tw[0], tw[5000]), (10.0, 10.5));
    assert_eq!(zw, z_s[100_000..=105_000].to_vec());

    // Window and decimation together, as CSV with a decimal comma, against the whole
    // window in CSV (serde_json reads floats to within an ulp, `str::parse` exactly, so
    // CSV is compared with CSV).
    let base = samples("channels=t,z_s&t_from=50&t_to=60&format=csv&decimal=comma");
    let whole = csv_rows(&app, &base).await;
    assert_eq!(whole.len(), 100_001);
    let rows = csv_rows(&app, &format!("{base}&max_points=200")).await;
    assert!(rows.len() <= 200, "{}", rows.len());
    assert!(rows.iter().all(|(t, _)| (50.0..=60.0).contains(t)));
    let values = |r: &[(f64, f64)]| r.iter().map(|(_, z)| *z).collect::<Vec<f64>>();
    assert_eq!(extremes(&values(&rows)), extremes(&values(&whole)));
    assert!(
        rows.iter().all(|row| whole.contains(row)),
        "rows are samples"
    );
    assert_eq!(
        rows.last().unwrap().0,
        60.0,
        "the window's last row is kept"
    );
    app.stop().await;
}

#[tokio::test]
async fn bad_windows_and_point_counts_are_refused_with_their_parameter() {
    let app = spawn_app().await;
    let run = app
        .submit_and_follow("/api/v1/simulations", &crate::helpers::harmonic_request())
        .await;
    let id = run["id"].as_str().unwrap();
    for (query, parameter) in [
        ("t_from=nan", "t_from"),
        ("t_to=inf", "t_to"),
        ("t_from=2&t_to=1", "t_to"),
        ("max_points=5", "max_points"),
        ("max_points=4000001", "max_points"),
        ("t_from=abc", "t_from"),
    ] {
        let r = app.get(&format!("/api/v1/runs/{id}/samples?{query}")).await;
        let body = assert_problem(r, 422, "invalid_parameters").await;
        assert_eq!(body["parameter"], parameter, "{query}: {body}");
    }
    // A window after the end is empty, not an error.
    let (status, empty) = app
        .get_json(&format!("/api/v1/runs/{id}/samples?channels=t&t_from=50"))
        .await;
    assert_eq!((status, empty), (200, json!({"t": []})));
}

#[tokio::test]
async fn an_experiments_channels_without_t_are_whole_and_windowed_on_its_times() {
    let app = spawn_app().await;
    let t: Vec<f64> = (0..121).map(|i| f64::from(i) / 60.0).collect();
    let z: Vec<f64> = t
        .iter()
        .map(|t| 0.37 + 0.02 * (-0.8 * t).exp() * (std::f64::consts::TAU * 1.7 * t).cos())
        .collect();
    let id = app.upload_track(&t, &z).await;
    let samples = async |query: &str| {
        let (status, body) = app
            .get_json(&format!("/api/v1/runs/{id}/samples?{query}"))
            .await;
        assert_eq!(status, 200, "{query}: {body}");
        body
    };
    let both = samples("channels=t,z_s").await;
    let alone = samples("channels=z_s").await;
    assert_eq!(
        alone,
        json!({"z_s": both["z_s"]}),
        "z_s asked alone is whole"
    );
    assert_eq!(both["z_s"].as_array().unwrap().len(), 121);
    // The window is read on the stored times even when `t` is not asked for.
    let window = samples("channels=z_s&t_from=0.5&t_to=1").await;
    let times = both["t"].as_array().unwrap();
    let inside: Vec<Value> = times
        .iter()
        .zip(both["z_s"].as_array().unwrap())
        .filter(|(t, _)| (0.5..=1.0).contains(&t.as_f64().unwrap()))
        .map(|(_, z)| z.clone())
        .collect();
    assert!(inside.len() >= 29, "{}", inside.len());
    assert_eq!(window, json!({"z_s": inside}));
    app.stop().await;
}

/// A simulation's window is read from the rows inside it alone; every channel of it,
/// the road and what is derived from the road's slope included, is the whole answer's
/// rows in that window, bit for bit, up to the run's last sample.
#[tokio::test]
async fn a_simulations_window_is_the_whole_answers_rows_for_every_channel() {
    let app = spawn_app().await;
    let runs = [
        // The friction model integrates a smooth road's velocity itself.
        json!({"name": "friction", "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8,
            "k_t": 10000, "c_t": 5, "f_c_s": 0.3, "lift_off": true},
            "excitation": {"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 3.0},
            "duration_s": 2, "sample_rate_hz": 500}),
        // A held random road: its slope to the next sample drives the tire's damping.
        json!({"name": "road", "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8,
            "k_t": 10000, "c_t": 5},
            "excitation": {"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 7,
                "length_scale": 0.1},
            "duration_s": 2, "sample_rate_hz": 500}),
    ];
    for request in runs {
        let run = app.submit_and_follow("/api/v1/simulations", &request).await;
        assert_eq!(run["status"], "succeeded", "{run}");
        let url = format!("/api/v1/runs/{}/samples", run["id"].as_str().unwrap());
        let (status, whole) = app.get_json(&url).await;
        assert_eq!(status, 200, "{whole}");
        let columns = whole.as_object().unwrap();
        assert!(columns.len() >= 10, "every channel: {columns:?}");
        let t = floats(&whole, "t");
        assert_eq!(t.len(), 1001);
        for (from, to, rows) in [
            ("0.5", "1.25", 250..626),
            ("1.9", "", 950..1001),
            ("", "0", 0..1),
            ("5", "", 1001..1001),
        ] {
            let mut query = String::new();
            if !from.is_empty() {
                query.push_str(&format!("&t_from={from}"));
            }
            if !to.is_empty() {
                query.push_str(&format!("&t_to={to}"));
            }
            let (status, part) = app.get_json(&format!("{url}?{}", &query[1..])).await;
            assert_eq!(status, 200, "{query}: {part}");
            for (name, values) in columns {
                let expected = &values.as_array().unwrap()[rows.clone()];
                assert_eq!(
                    part[name].as_array().map(Vec::as_slice),
                    Some(expected),
                    "{} {name} in {query}",
                    request["name"]
                );
            }
        }
    }
    app.stop().await;
}
