//! The queries of [`crate::store::run`]'s rows, compiled once per backend (see [`crate::store`]).

use super::dialect::*;
use crate::store::profiles::SampleBlobs;
use crate::store::run::*;
use sqlx::types::Json;
use sqlx::{FromRow, Row};

impl FromRow<'_, DbRow> for RunRow {
    fn from_row(row: &DbRow) -> sqlx::Result<Self> {
        Ok(Self {
            seq: row.try_get("seq")?,
            id: row.try_get("id")?,
            kind: row.try_get("kind")?,
            name: row.try_get("name")?,
            status: row.try_get("status")?,
            error: row.try_get("error")?,
            created_at: row.try_get("created_at")?,
            finished_at: row.try_get("finished_at")?,
            params: row.try_get("params")?,
            excitation: row.try_get("excitation")?,
            profile_digest: row.try_get("profile_digest")?,
            profile_samples: profile_samples(row)?,
            initial: row.try_get("initial")?,
            duration_s: row.try_get("duration_s")?,
            sample_rate_hz: row.try_get("sample_rate_hz")?,
            n_samples: row.try_get("n_samples")?,
            notes: row.try_get("notes")?,
            analysis: row.try_get("analysis")?,
            job_id: row.try_get("job_id")?,
            job_status: row.try_get("job_status")?,
            job_progress: row.try_get("job_progress")?,
            stored_channels: row.try_get("stored_channels")?,
            experiment: row.try_get("experiment")?,
            diagnostics: row.try_get("diagnostics")?,
            original_filename: row.try_get("original_filename")?,
            original_media_type: row.try_get("original_media_type")?,
            original_size_bytes: row.try_get("original_size_bytes")?,
            original_sha256: row.try_get("original_sha256")?,
            tags: row.try_get::<Json<_>, _>("tags")?.0,
            course_id: row.try_get("course_id")?,
            course_code: row.try_get("course_code")?,
            team_id: row.try_get("team_id")?,
            team_name: row.try_get("team_name")?,
            author_id: row.try_get("author_id")?,
            author_name: row.try_get("author_name")?,
        })
    }
}

/// A profile's samples, where the query joined them ([`PROFILE_COLUMNS`]; `None` for a
/// list, which leaves those columns out).
fn profile_samples(row: &DbRow) -> sqlx::Result<Option<Option<SampleBlobs>>> {
    let t_s: Option<Vec<u8>> = match row.try_get("profile_t") {
        Err(sqlx::Error::ColumnNotFound(_)) => return Ok(None),
        other => other?,
    };
    let z_r_m: Option<Vec<u8>> = row.try_get("profile_z")?;
    Ok(Some(t_s.zip(z_r_m)))
}

/// What a run read alone adds to [`RUN_COLUMNS`]: its profile's samples, over
/// [`RUN_SOURCES`] and [`PROFILE_JOIN`].
pub(super) const PROFILE_COLUMNS: &str = "p.t_s as profile_t, p.z_r_m as profile_z";

/// The join of a run's profile, after [`RUN_SOURCES`].
pub(super) const PROFILE_JOIN: &str = "left join profiles p on p.digest = r.profile_digest";

/// The columns [`RunRow`] reads, over [`RUN_SOURCES`].
pub(super) const RUN_COLUMNS: &str = concat!(
    "r.seq, r.id, r.kind, r.name, r.status, r.error, \
    r.created_at, r.finished_at, r.params, r.excitation, r.profile_digest, r.initial, r.duration_s, \
    r.sample_rate_hz, r.n_samples, r.notes, r.analysis, j.id as job_id, \
    j.status as job_status, j.progress as job_progress, \
    (select string_agg(c.name, ',') from run_channels c where c.run_seq = r.seq) as stored_channels, \
    e.metadata as experiment, e.diagnostics, e.filename as original_filename, \
    e.media_type as original_media_type, e.size_bytes as original_size_bytes, \
    e.sha256 as original_sha256, \
    (select coalesce(",
    tags_object!(),
    ", '{}') from run_tags t where t.run_seq = r.seq) as tags, \
    co.id as course_id, co.code as course_code, tm.id as team_id, tm.name as team_name, \
    pa.id as author_id, pa.display_name as author_name"
);

/// The runs with their job (simulations) or experiment row (uploads).
pub(super) const RUN_SOURCES: &str = "runs r left join jobs j on j.run_seq = r.seq \
    left join experiments e on e.run_seq = r.seq \
    left join courses co on co.seq = r.course_seq left join teams tm on tm.seq = r.team_seq \
    left join people pa on pa.seq = r.author_seq";
