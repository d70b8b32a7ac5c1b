//! Road profiles stored once, apart from the runs that use them.
//!
//! A `profile` excitation can carry a million points: as JSON in the run's row it made
//! every list of runs read and parse megabytes for a summary. Its samples are kept instead
//! in the `profiles` table as two little-endian f64 blobs (times [s], heights [m]) under
//! the lower-case hex SHA-256 of their point count and bytes, shared by every run with the
//! same profile. The run's `excitation` column keeps the profile's stub, its size and span
//! (what a list shows), and `profile_digest` names the row. A run read whole joins the
//! row and has its profile back, bit for bit; a run read by a list does not, and has its
//! summary. Runs stored before the table existed, their profile whole in `excitation`,
//! are moved apart when the server starts (`Store::move_earlier_profiles`) and read whole
//! until then.
//!
//! A fit or sweep given a profile refers to its row the same way (`jobs.profile_digest`;
//! its spec holds the stub, see `crate::jobs`), and reads it back when it runs
//! (`Store::job_profile`). A profile is deleted once no run and no job refers to it; jobs
//! are kept, so a study's profile stays with its record.

use super::StoreError;
use super::blob;
use crate::model::excitation::{Excitation, Profile, ProfileSummary};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// A run's excitation as the store read it.
#[derive(Debug, Clone, PartialEq)]
pub enum StoredExcitation {
    /// Whole: every kind but a profile read by a list.
    Whole(Excitation),
    /// A road profile read by a list: its size and span; its samples stayed in storage.
    Profile(ProfileSummary),
}

impl StoredExcitation {
    /// The excitation, when it was read whole.
    #[must_use]
    pub fn whole(&self) -> Option<&Excitation> {
        match self {
            Self::Whole(e) => Some(e),
            Self::Profile(_) => None,
        }
    }

    /// The excitation, when it was read whole, by value.
    #[must_use]
    pub fn into_whole(self) -> Option<Excitation> {
        match self {
            Self::Whole(e) => Some(e),
            Self::Profile(_) => None,
        }
    }

    /// The height to add to displacements for absolute heights [m] (see
    /// [`Excitation::offset_m`]; a profile has none).
    #[must_use]
    pub fn offset_m(&self) -> Option<f64> {
        self.whole().and_then(Excitation::offset_m)
    }
}

/// A profile's times and heights as stored, undecoded.
pub(super) type SampleBlobs = (Vec<u8>, Vec<u8>);

/// A profile's samples as stored: its digest, point count and the two blobs.
pub(super) struct ProfileBlobs {
    pub(super) digest: String,
    pub(super) points: i64,
    pub(super) t_s: Vec<u8>,
    pub(super) z_r_m: Vec<u8>,
}

impl ProfileBlobs {
    /// The blobs of a profile excitation (`None` for the other kinds), to encode before
    /// the write transaction that stores them.
    pub(super) fn of_excitation(excitation: &Excitation) -> Option<Self> {
        match excitation {
            Excitation::Profile(p) => Some(Self::of(p)),
            _ => None,
        }
    }

    /// [`Self::of_excitation`] worked out on a blocking thread (a profile of a million
    /// points takes tens of milliseconds to encode and hash; the profile is copied there).
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when that thread panicked.
    pub(super) async fn of_excitation_blocking(
        excitation: &Excitation,
    ) -> Result<Option<Self>, StoreError> {
        match excitation {
            Excitation::Profile(profile) => Self::of_profile_blocking(profile).await.map(Some),
            _ => Ok(None),
        }
    }

    /// The blobs of `profile`, worked out on a blocking thread (see
    /// [`Self::of_excitation_blocking`]).
    ///
    /// # Errors
    /// [`StoreError::Corrupt`] when that thread panicked.
    pub(super) async fn of_profile_blocking(profile: &Profile) -> Result<Self, StoreError> {
        let profile = profile.clone();
        tokio::task::spawn_blocking(move || Self::of(&profile))
            .await
            .map_err(|e| StoreError::Corrupt(format!("encoding a road profile failed: {e}")))
    }

    fn of(profile: &Profile) -> Self {
        let (t_s, z_r_m) = (blob::encode(&profile.t_s), blob::encode(&profile.z_r_m));
        let points = profile.t_s.len();
        let mut hash = Sha256::new();
        hash.update((points as u64).to_le_bytes());
        hash.update(&t_s);
        hash.update(&z_r_m);
        Self {
            digest: format!("{:x}", hash.finalize()),
            points: points as i64,
            t_s,
            z_r_m,
        }
    }
}

/// What a run's `excitation` column holds for a profile kept in `profiles`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Stub {
    kind: StubKind,
    points: usize,
    duration_s: f64,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum StubKind {
    Profile,
}

impl Stub {
    fn of(profile: &Profile) -> Self {
        let ProfileSummary { points, duration_s } = profile.summary();
        Self {
            kind: StubKind::Profile,
            points,
            duration_s,
        }
    }
}

/// The `excitation` column of a new run: the profile's stub, or the excitation whole.
pub(super) fn column_of(excitation: &Excitation) -> Result<String, StoreError> {
    let encoded = match excitation {
        Excitation::Profile(p) => serde_json::to_string(&Stub::of(p)),
        other => serde_json::to_string(other),
    };
    encoded.map_err(|e| StoreError::Corrupt(e.to_string()))
}

/// What stands for `profile` where it is kept apart (a run's `excitation` column, a
/// fit's or sweep's request): `{"kind": "profile", "points": …, "duration_s": …}`.
#[must_use]
pub fn profile_stub(profile: &Profile) -> serde_json::Value {
    serde_json::json!(Stub::of(profile))
}

/// Decodes a run's excitation from its column and, for a profile kept in `profiles`,
/// the samples the query joined: `None` when it did not (a list), `Some(None)` when it
/// found no row.
///
/// # Errors
/// A description of what is damaged or missing.
pub(super) fn decode(
    column: &str,
    kept_apart: bool,
    samples: Option<Option<(&[u8], &[u8])>>,
) -> Result<StoredExcitation, String> {
    if !kept_apart {
        return serde_json::from_str(column)
            .map(StoredExcitation::Whole)
            .map_err(|e| e.to_string());
    }
    let stub: Stub = serde_json::from_str(column).map_err(|e| format!("profile stub: {e}"))?;
    let Some(joined) = samples else {
        return Ok(StoredExcitation::Profile(ProfileSummary {
            points: stub.points,
            duration_s: stub.duration_s,
        }));
    };
    let (t_s, z_r_m) = joined.ok_or("its profile's samples are missing")?;
    let profile = profile_of(t_s, z_r_m)?;
    if profile.t_s.len() != stub.points {
        return Err(format!(
            "profile has {} points where its stub says {}",
            profile.t_s.len(),
            stub.points
        ));
    }
    Ok(StoredExcitation::Whole(Excitation::Profile(profile)))
}

/// A profile from its two stored blobs.
///
/// # Errors
/// A description of what is damaged: blobs that are not whole f64 values, or times and
/// heights of different counts.
pub(super) fn profile_of(t_s: &[u8], z_r_m: &[u8]) -> Result<Profile, String> {
    let (Some(t_s), Some(z_r_m)) = (blob::decode(t_s), blob::decode(z_r_m)) else {
        return Err("profile samples are not whole f64 values".into());
    };
    if t_s.len() != z_r_m.len() {
        return Err(format!(
            "profile has {} times and {} heights",
            t_s.len(),
            z_r_m.len()
        ));
    }
    Ok(Profile { t_s, z_r_m })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile() -> Profile {
        Profile {
            t_s: vec![0.0, 0.5, 1.0 / 3.0 + 1.0],
            z_r_m: vec![0.0, -1e-300, 0.012_345_678_901_234_5],
        }
    }

    #[test]
    fn a_profile_round_trips_bit_for_bit_through_its_stub_and_blobs() {
        let p = profile();
        let column = column_of(&Excitation::Profile(p.clone())).unwrap();
        assert!(!column.contains("t_s"), "{column}");
        let blobs = ProfileBlobs::of(&p);
        let back = decode(&column, true, Some(Some((&blobs.t_s, &blobs.z_r_m)))).unwrap();
        assert_eq!(
            back,
            StoredExcitation::Whole(Excitation::Profile(p.clone()))
        );
        let listed = decode(&column, true, None).unwrap();
        assert_eq!(listed, StoredExcitation::Profile(p.summary()));
    }

    #[test]
    fn equal_profiles_share_a_digest_and_any_change_makes_another() {
        let p = profile();
        let digest = ProfileBlobs::of(&p).digest;
        assert_eq!(digest.len(), 64);
        assert_eq!(ProfileBlobs::of(&p.clone()).digest, digest);
        let mut q = p.clone();
        q.z_r_m[2] = f64::from_bits(q.z_r_m[2].to_bits() + 1);
        assert_ne!(ProfileBlobs::of(&q).digest, digest);
        // The times and heights are not interchangeable.
        let swapped = Profile {
            t_s: p.z_r_m.clone(),
            z_r_m: p.t_s.clone(),
        };
        assert_ne!(ProfileBlobs::of(&swapped).digest, digest);
    }

    #[test]
    fn damaged_profiles_are_refused() {
        let p = profile();
        let column = column_of(&Excitation::Profile(p.clone())).unwrap();
        let blobs = ProfileBlobs::of(&p);
        assert!(decode(&column, true, Some(Some((&blobs.t_s[..12], &blobs.z_r_m)))).is_err());
        assert!(
            decode(
                &column,
                true,
                Some(Some((&blobs.t_s[..16], &blobs.z_r_m[..16])))
            )
            .is_err()
        );
        assert!(decode(&column, true, Some(None)).is_err());
        assert!(profile_of(&blobs.t_s, &blobs.z_r_m[..16]).is_err());
        assert_eq!(profile_of(&blobs.t_s, &blobs.z_r_m), Ok(p));
        assert!(decode("{\"kind\":\"profile\"}", true, None).is_err());
    }

    #[test]
    fn other_kinds_and_older_rows_are_read_whole() {
        let harmonic = r#"{"kind":"harmonic","amplitude_m":0.01,"frequency_hz":2.0}"#;
        let read = decode(harmonic, false, None).unwrap();
        assert_eq!(read.whole().map(Excitation::kind), Some("harmonic"));
        let old = serde_json::to_string(&Excitation::Profile(profile())).unwrap();
        let read = decode(&old, false, None).unwrap();
        assert_eq!(
            read,
            StoredExcitation::Whole(Excitation::Profile(profile()))
        );
    }
}
