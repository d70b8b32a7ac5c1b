//! What the issue-5 tests add to the shared test app (`tests/api/helpers.rs`): text
//! responses, job counts, track uploads, and a synthetic release track.

use serde_json::Value;

pub use crate::shared::{TestApp, spawn_app};

/// Requests only these tests need, on the shared test app.
impl TestApp {
    pub async fn get_text(&self, path: &str) -> (u16, String, String) {
        let r = self
            .client
            .get(self.url(path))
            .send()
            .await
            .expect("request");
        let status = r.status().as_u16();
        let ct = r
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string();
        (status, ct, r.text().await.unwrap_or_default())
    }

    /// Number of jobs of every kind in the database.
    pub async fn job_count(&self) -> i64 {
        let pool = self.db().await;
        let n = sqlx::query_scalar("select count(*) from jobs")
            .fetch_one(&pool)
            .await
            .expect("count");
        pool.close().await;
        n
    }

    async fn db(&self) -> sqlx::SqlitePool {
        sqlx::SqlitePool::connect_with(
            quartercar::store::connect_options(self.db_path.to_str().unwrap()).unwrap(),
        )
        .await
        .expect("db")
    }

    /// Uploads a Tracker table (mass A: `t`, `x`, `y`) of the sprung-mass track as an
    /// experiment, the way a student does, and returns the run id.
    pub async fn upload_track(&self, t: &[f64], z_s: &[f64]) -> String {
        let mut text = String::from("\tmass A\t\t\nt\tx\ty\t\n");
        for (t, z) in t.iter().zip(z_s) {
            text.push_str(&format!("{t:.3}\t0.1\t{z:.6}\n"));
        }
        let r = self
            .client
            .post(self.url("/api/v1/experiments"))
            .header("content-type", "text/plain")
            .body(text)
            .send()
            .await
            .expect("upload");
        let status = r.status().as_u16();
        let body: Value = r.json().await.unwrap_or(Value::Null);
        assert!(status == 201 || status == 200, "upload: {status} {body}");
        body["id"].as_str().expect("run id").to_string()
    }
}

/// Asserts a 422 problem document whose `pointer` (or one of its `errors`) is `pointer`.
pub fn assert_invalid(status: u16, body: &Value, pointer: &str) {
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["code"], "invalid_parameters", "{body}");
    let pointers: Vec<&str> = body["errors"]
        .as_array()
        .map(|e| e.iter().filter_map(|x| x["pointer"].as_str()).collect())
        .unwrap_or_default();
    assert!(
        body["pointer"] == pointer || pointers.contains(&pointer),
        "expected {pointer} in {body}"
    );
}

/// A release track of the Table 1 bench at 60 fps for 5 s: held at 0.42 m until 0.2 s,
/// released 0.05 m above its 0.37 m rest height, with Gaussian noise of `noise_m`.
pub fn release_track(f_c_s: f64, noise_m: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    use quartercar::model::engine;
    use quartercar::model::excitation::{Excitation, Lift, Release};
    use quartercar::model::params::Params;
    use quartercar::model::spec::SimSpec;
    use quartercar::model::terms::Terms;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};
    let rate = 960.0;
    let excitation = Excitation::Release(Release {
        from_height_m: None,
        rest_height_m: None,
        displacement_m: Some(0.05),
        lift: Lift::Bench,
    });
    let initial = excitation.initial_state(&Params::TABLE1).unwrap();
    let spec = SimSpec {
        params: Params::TABLE1,
        excitation,
        initial,
        duration_s: 4.8,
        sample_rate_hz: rate,
        n_samples: 4609,
    };
    let terms = Terms {
        f_c_s,
        ..Terms::NONE
    };
    let run =
        engine::simulate(&spec, &terms, &mut |_| std::ops::ControlFlow::Continue(())).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let t: Vec<f64> = (0..=300).map(|k| f64::from(k) / 60.0).collect();
    let z = t
        .iter()
        .map(|t| {
            // 60 fps frames fall on every 16th sample of the 960 Hz run.
            let k = ((t - 0.2) * rate).round().max(0.0) as usize;
            let (a, b) = (uniform().max(1e-300), uniform());
            let noise = noise_m * (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos();
            0.37 + run.z_s[k.min(run.z_s.len() - 1)] + noise
        })
        .collect();
    (t, z)
}
