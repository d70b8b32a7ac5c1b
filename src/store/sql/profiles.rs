//! The queries of [`crate::store::profiles`], compiled once per backend (see [`crate::store`]).

use super::Backend;
use super::dialect::*;
use crate::model::excitation::Profile;
use crate::store::StoreError;
use crate::store::ids::JobId;
use crate::store::jobs::ClaimedJob;
use crate::store::profiles::{self, ProfileBlobs};

/// Stores a profile's samples inside a write transaction, unless a run already did.
///
/// A profile already there is locked, not rewritten (an upsert whose update changes no
/// row still locks it, on PostgreSQL): the deletion of its last other run
/// ([`delete_unused_profile`]) then waits for this transaction and sees its run.
pub(super) async fn insert_profile(
    tx: &mut DbConnection,
    profile: &ProfileBlobs,
) -> Result<(), StoreError> {
    query(
        "insert into profiles (digest, points, t_s, z_r_m) values (?, ?, ?, ?) \
         on conflict (digest) do update set points = excluded.points where false",
    )
    .bind(&profile.digest)
    .bind(profile.points)
    .bind(&profile.t_s)
    .bind(&profile.z_r_m)
    .execute(&mut *tx)
    .await?;
    Ok(())
}

/// Deletes the profile `digest` inside a write transaction once no run or job refers to
/// it (jobs are kept, so a profile a fit or sweep was given stays with its record).
pub(super) async fn delete_unused_profile(
    tx: &mut DbConnection,
    digest: &str,
) -> Result<(), StoreError> {
    // On PostgreSQL the row is locked first: a run being inserted with this profile holds
    // a lock on it ([`insert_profile`]), so the look for users below waits for that
    // insert to commit and sees its run; an insert after this lock waits for this
    // transaction and stores the profile again if it went. (SQLite's single writer does
    // one of the two transactions after the other.)
    query_scalar::<i64>(&format!(
        "select points from profiles where digest = ?{FOR_UPDATE}"
    ))
    .bind(digest)
    .fetch_optional(&mut *tx)
    .await?;
    query(
        "delete from profiles where digest = ? \
         and not exists (select 1 from runs where profile_digest = ?) \
         and not exists (select 1 from jobs where profile_digest = ?)",
    )
    .bind(digest)
    .bind(digest)
    .bind(digest)
    .execute(&mut *tx)
    .await?;
    Ok(())
}

impl Backend {
    pub async fn jobs_with_whole_profiles(&self) -> Result<Vec<JobId>, StoreError> {
        // A request's excitation is written with its keys in order: a profile whole starts
        // with its kind and times; a stub has `duration_s` first.
        Ok(query_scalar(
            "select id from jobs where kind in ('fit', 'sweep') and parent_seq is null \
             and profile_digest is null and spec like '%{\"kind\":\"profile\",\"t_s\":%' \
             order by seq",
        )
        .fetch_all(&self.read)
        .await?)
    }

    pub async fn job_spec(&self, id: &JobId) -> Result<Option<String>, StoreError> {
        Ok(query_scalar("select spec from jobs where id = ?")
            .bind(id)
            .fetch_optional(&self.read)
            .await?)
    }

    pub async fn keep_job_profile_apart(
        &self,
        id: &JobId,
        spec: &str,
        profile: &Profile,
    ) -> Result<(), StoreError> {
        let blobs = ProfileBlobs::of_profile_blocking(profile).await?;
        let mut tx = self.write.begin().await?;
        insert_profile(&mut tx, &blobs).await?;
        let moved = query(
            "update jobs set spec = ?, profile_digest = ? where id = ? and profile_digest is null",
        )
        .bind(spec)
        .bind(&blobs.digest)
        .bind(id)
        .execute(&mut *tx)
        .await?;
        if moved.rows_affected() == 0 {
            delete_unused_profile(&mut tx, &blobs.digest).await?;
        }
        tx.commit().await?;
        Ok(())
    }

    pub async fn job_profile(&self, job: &ClaimedJob) -> Result<Option<Profile>, StoreError> {
        let Some(digest) = &job.profile else {
            return Ok(None);
        };
        let samples: Option<(Vec<u8>, Vec<u8>)> =
            query_as("select t_s, z_r_m from profiles where digest = ?")
                .bind(digest)
                .fetch_optional(&self.read)
                .await?;
        let damaged = |reason: &str| StoreError::Corrupt(format!("job {}: {reason}", job.id));
        let (t_s, z_r_m) = samples.ok_or_else(|| damaged("its road profile is missing"))?;
        profiles::profile_of(&t_s, &z_r_m)
            .map(Some)
            .map_err(|reason| damaged(&reason))
    }
}
