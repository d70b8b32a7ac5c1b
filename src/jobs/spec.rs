//! What a job computes: a [`Submission`] as the use cases hand it over, and the
//! [`JobSpec`] its queue row keeps (JSON, tagged by `kind`).
//!
//! A simulation's spec is only its kind: the run row holds the whole simulation
//! (parameters, excitation, grid, initial state), so the fact is stored once. A fit keeps
//! its request (which names the experiment run) and a sweep its request; both are turned
//! into domain values by the same conversion the API uses when the job runs.
//!
//! A fit's or sweep's road profile (its `excitation`, or its base's) is kept apart, as a
//! run's is: the queue row holds a stub in its place (`kind`, `points`, `duration_s`) and
//! the store keeps the samples in `profiles` ([`JobSpec::take_profile`]); the job gets it
//! back when it runs ([`JobSpec::restore_profile`]); jobs queued before, their profile
//! whole, are moved apart when the server starts ([`move_earlier_profiles`]). A million-point profile is then 16 MB
//! of blobs stored once instead of tens of megabytes of JSON in the row, which every
//! chunk of a sweep read again.

use crate::model::excitation::{Excitation, Profile};
use crate::model::spec::Simulation;
use crate::store::{JobKind, Store, StoreError, profile_stub};
use crate::wire::fit::FitRequest;
use crate::wire::sweep::SweepRequest;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;

/// A job to queue.
#[derive(Debug, Clone)]
pub enum Submission {
    /// A validated simulation; its run is created with the job.
    Simulation(Box<Simulation>),
    Fit(Box<FitJob>),
    Sweep(Box<SweepRequest>),
}

impl Submission {
    #[must_use]
    pub fn kind(&self) -> JobKind {
        match self {
            Self::Simulation(_) => JobKind::Simulation,
            Self::Fit(_) => JobKind::Fit,
            Self::Sweep(_) => JobKind::Sweep,
        }
    }
}

/// The spec text the queue row of `submission` keeps, and the road profile taken out of
/// it (see [`JobSpec::take_profile`]). A fit's or sweep's is worked out on a blocking
/// thread: reading and writing a profile of a million points takes tens of milliseconds.
///
/// # Errors
/// [`StoreError::Corrupt`] when the spec cannot be written or that thread panicked.
pub async fn queued_spec(submission: &Submission) -> Result<(String, Option<Profile>), StoreError> {
    let mut spec = JobSpec::of(submission);
    if matches!(spec, JobSpec::Simulation) {
        return Ok((spec.encode()?, None));
    }
    tokio::task::spawn_blocking(move || {
        let profile = spec.take_profile();
        Ok((spec.encode()?, profile))
    })
    .await
    .map_err(|e| StoreError::Corrupt(format!("writing a job's spec failed: {e}")))?
}

/// Keeps apart the road profiles of the fits and sweeps queued before they were (their
/// spec holding the profile whole), one job at a time; returns how many it moved.
///
/// # Errors
/// Database errors.
pub async fn move_earlier_profiles(store: &Store) -> Result<usize, StoreError> {
    let mut moved = 0;
    for id in store.jobs_with_whole_profiles().await? {
        let Some(text) = store.job_spec(&id).await? else {
            continue;
        };
        // A spec this version cannot read is left as it is; its job fails when it runs.
        let Ok(mut spec) = JobSpec::decode(&text) else {
            continue;
        };
        let Some(profile) = spec.take_profile() else {
            continue;
        };
        store
            .keep_job_profile_apart(&id, &spec.encode()?, &profile)
            .await?;
        moved += 1;
    }
    Ok(moved)
}

/// A fit: the request as validated against its experiment, and that run's name and tags
/// (which the fitted run takes over).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FitJob {
    pub request: FitRequest,
    pub experiment_name: String,
    #[serde(default)]
    pub experiment_tags: BTreeMap<String, String>,
}

/// The stored form of a job's spec.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum JobSpec {
    /// Computes the run the job belongs to.
    Simulation,
    Fit(Box<FitJob>),
    Sweep(Box<SweepRequest>),
    /// The grid points `from..to` of the chunked sweep the job is part of (whose spec is
    /// the sweep's request).
    SweepChunk {
        from: usize,
        to: usize,
    },
    /// Joins the parts of the chunked sweep the job is part of, computes its traces and
    /// stores its result.
    SweepAssembly,
}

impl JobSpec {
    /// The stored spec of a submission.
    #[must_use]
    pub fn of(submission: &Submission) -> Self {
        match submission {
            Submission::Simulation(_) => Self::Simulation,
            Submission::Fit(f) => Self::Fit(f.clone()),
            Submission::Sweep(s) => Self::Sweep(s.clone()),
        }
    }

    #[must_use]
    pub fn kind(&self) -> JobKind {
        match self {
            Self::Simulation => JobKind::Simulation,
            Self::Fit(_) => JobKind::Fit,
            Self::Sweep(_) | Self::SweepChunk { .. } | Self::SweepAssembly => JobKind::Sweep,
        }
    }

    /// The JSON the queue row keeps.
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] if it cannot be written (never for valid requests).
    pub fn encode(&self) -> Result<String, StoreError> {
        serde_json::to_string(self).map_err(|e| StoreError::Corrupt(e.to_string()))
    }

    /// Reads a queue row's spec back.
    ///
    /// # Errors
    /// A message when the text is not a spec of this version.
    pub fn decode(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("stored job spec unreadable: {e}"))
    }

    /// The excitation of a fit's or sweep's request (as its submitter wrote it), where a
    /// road profile can be.
    fn excitation_mut(&mut self) -> Option<&mut Value> {
        match self {
            Self::Fit(f) => f.request.excitation.as_mut(),
            Self::Sweep(s) => Some(&mut s.base.excitation),
            Self::Simulation | Self::SweepChunk { .. } | Self::SweepAssembly => None,
        }
    }

    /// Takes the road profile out of a fit's or sweep's request, leaving its stub, and
    /// returns it; `None` (the spec unchanged) for any other excitation or job.
    pub fn take_profile(&mut self) -> Option<Profile> {
        let slot = self.excitation_mut()?;
        let Ok(Excitation::Profile(profile)) = Excitation::deserialize(&*slot) else {
            return None;
        };
        *slot = profile_stub(&profile);
        Some(profile)
    }

    /// Puts a profile [`Self::take_profile`] took back in its place.
    ///
    /// # Errors
    /// A message when the spec has no excitation to hold it.
    pub fn restore_profile(&mut self, profile: Profile) -> Result<(), String> {
        let slot = self
            .excitation_mut()
            .ok_or("a road profile is stored for a job whose spec has no excitation")?;
        *slot = serde_json::to_value(Excitation::Profile(profile))
            .map_err(|e| format!("a road profile could not be restored: {e}"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_simulation_spec_is_only_its_kind() {
        assert_eq!(
            JobSpec::Simulation.encode().unwrap(),
            r#"{"kind":"simulation"}"#
        );
        assert!(matches!(
            JobSpec::decode(r#"{"kind":"simulation"}"#),
            Ok(JobSpec::Simulation)
        ));
        assert!(JobSpec::decode(r#"{"kind":"dance"}"#).is_err());
    }

    #[test]
    fn a_chunk_spec_is_its_range_of_points_and_an_assembly_only_its_kind() {
        let chunk = JobSpec::SweepChunk { from: 5, to: 10 };
        assert_eq!(
            chunk.encode().unwrap(),
            r#"{"kind":"sweep_chunk","from":5,"to":10}"#
        );
        assert_eq!(
            JobSpec::SweepAssembly.encode().unwrap(),
            r#"{"kind":"sweep_assembly"}"#
        );
        assert!(matches!(
            JobSpec::decode(r#"{"kind":"sweep_chunk","from":5,"to":10}"#),
            Ok(JobSpec::SweepChunk { from: 5, to: 10 })
        ));
    }

    fn profile() -> Profile {
        Profile {
            t_s: vec![0.0, 0.1, 0.3, 1.0 / 3.0 + 1.0],
            z_r_m: vec![0.0, -1e-300, 0.012_345_678_901_234_5, 0.5],
        }
    }

    fn sweep(excitation: &Value) -> JobSpec {
        JobSpec::Sweep(Box::new(
            serde_json::from_value(json!({
                "base": {"params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8,
                    "k_t": 10000}, "excitation": excitation, "duration_s": 1,
                    "sample_rate_hz": 500},
                "vary": {"k_s": [100, 200]}
            }))
            .unwrap(),
        ))
    }

    fn fit(excitation: &Value) -> JobSpec {
        JobSpec::Fit(Box::new(FitJob {
            request: serde_json::from_value(json!({
                "experiment": "x", "free": ["k_s"], "excitation": excitation,
                "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000}
            }))
            .unwrap(),
            experiment_name: "bench".into(),
            experiment_tags: BTreeMap::new(),
        }))
    }

    #[test]
    fn a_studys_profile_is_taken_out_for_its_stub_and_restored_bit_for_bit() {
        let whole = serde_json::to_value(Excitation::Profile(profile())).unwrap();
        for mut spec in [sweep(&whole), fit(&whole)] {
            let written = spec.encode().unwrap();
            assert_eq!(spec.take_profile(), Some(profile()));
            let text = spec.encode().unwrap();
            assert!(!text.contains("t_s") && !text.contains("z_r_m"), "{text}");
            assert!(
                text.contains(
                    r#""excitation":{"duration_s":1.3333333333333333,"kind":"profile","points":4}"#
                ),
                "{text}"
            );
            let mut back = JobSpec::decode(&text).unwrap();
            assert_eq!(back.take_profile(), None, "a stub is no profile");
            back.restore_profile(profile()).unwrap();
            assert_eq!(back.encode().unwrap(), written);
        }
    }

    #[test]
    fn other_excitations_and_jobs_keep_their_spec() {
        let harmonic = json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9});
        for mut spec in [
            sweep(&harmonic),
            fit(&harmonic),
            JobSpec::Simulation,
            JobSpec::SweepChunk { from: 0, to: 2 },
        ] {
            let written = spec.encode().unwrap();
            assert_eq!(spec.take_profile(), None);
            assert_eq!(spec.encode().unwrap(), written);
        }
        assert!(JobSpec::Simulation.restore_profile(profile()).is_err());
    }
}
