//! The queries of [`crate::store::profiles`], compiled once per backend (see [`crate::store`]).

use super::dialect::*;
use crate::store::StoreError;
use crate::store::profiles::ProfileBlobs;

/// Stores a profile's samples inside a write transaction, unless a run already did.
pub(super) async fn insert_profile(
    tx: &mut DbConnection,
    profile: &ProfileBlobs,
) -> Result<(), StoreError> {
    query(
        "insert into profiles (digest, points, t_s, z_r_m) values (?, ?, ?, ?) \
         on conflict (digest) do nothing",
    )
    .bind(&profile.digest)
    .bind(profile.points)
    .bind(&profile.t_s)
    .bind(&profile.z_r_m)
    .execute(&mut *tx)
    .await?;
    Ok(())
}

/// Deletes the profile `digest` inside a write transaction once no run uses it.
pub(super) async fn delete_unused_profile(
    tx: &mut DbConnection,
    digest: &str,
) -> Result<(), StoreError> {
    query(
        "delete from profiles where digest = ? \
         and not exists (select 1 from runs where profile_digest = ?)",
    )
    .bind(digest)
    .bind(digest)
    .execute(&mut *tx)
    .await?;
    Ok(())
}
