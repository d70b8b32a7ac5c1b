//! Chunked sweeps (see [`crate::store::jobs`]): a sweep above the server's work per chunk
//! ([`super::PoolConfig::sweep_chunk_work`], in point-samples) is queued as chunks of
//! consecutive grid points that any worker may take. A chunk computes its points' rows on
//! every core of its worker and stores them as its part of the table (columnar JSON, as
//! the sweep's table is written); the assembly joins the parts' text in point order, so
//! the table is the one the sweep gives in one piece, value for value and byte for byte,
//! then computes the traces and stores the result as an unchunked sweep does.

use super::failure::Failure;
use super::runner::{Control, Output};
use super::spec::JobSpec;
use super::sweep::{self, SweepInput, TableText};
use crate::model::excitation::Profile;
use crate::model::sweep::run_sweep_part;
use crate::store::{ClaimedJob, StoreError};
use crate::wire::sweep::SweepRequest;
use indexmap::IndexMap;
use serde_json::value::RawValue;
use std::ops::Range;

/// Default work of one chunk, in point-samples: about a second of the batch engine on
/// two cores, so that a sweep at the grid's caps makes a few dozen chunks.
pub const DEFAULT_CHUNK_WORK: u64 = 1 << 26;

/// The specs of the chunks of the sweep `request` asks for, in point order, when it is
/// above `max_work` point-samples; `None` when it runs as one job (or does not apply:
/// the worker says why, as for any sweep).
pub(super) fn plan(
    request: &SweepRequest,
    max_samples: usize,
    max_work: u64,
) -> Result<Option<Vec<String>>, StoreError> {
    let Ok(sweep) = request.clone().validate(max_samples) else {
        return Ok(None);
    };
    let parts = sweep.parts(max_work);
    if parts.len() < 2 {
        return Ok(None);
    }
    parts
        .into_iter()
        .map(|p| {
            JobSpec::SweepChunk {
                from: p.start,
                to: p.end,
            }
            .encode()
        })
        .collect::<Result<_, _>>()
        .map(Some)
}

/// The request of the sweep a chunk or assembly is part of, from its parent's spec and
/// the sweep's road profile, if it has one (see [`JobSpec::take_profile`]).
fn parent_request(job: &ClaimedJob, profile: Option<Profile>) -> Result<SweepRequest, Failure> {
    let not_part = || Failure::Internal(format!("job {} is not part of a sweep", job.id));
    let parent = job.parent.as_ref().ok_or_else(not_part)?;
    let mut spec = JobSpec::decode(&parent.spec).map_err(Failure::Internal)?;
    if let Some(profile) = profile {
        spec.restore_profile(profile).map_err(Failure::Internal)?;
    }
    match spec {
        JobSpec::Sweep(request) => Ok(*request),
        _ => Err(not_part()),
    }
}

/// A chunk ready to compute: its sweep and its points.
pub(super) struct ChunkInput {
    sweep: SweepInput,
    points: Range<usize>,
}

/// The chunk `job` of points `from..to`, with its sweep validated as any sweep is.
pub(super) fn load_chunk(
    job: &ClaimedJob,
    profile: Option<Profile>,
    points: Range<usize>,
    max_samples: usize,
) -> Result<ChunkInput, Failure> {
    let sweep = sweep::load(parent_request(job, profile)?, max_samples)?;
    if points.is_empty() || points.end > sweep.sweep.points {
        return Err(Failure::Internal(format!(
            "points {}..{} are not part of a grid of {} points",
            points.start, points.end, sweep.sweep.points
        )));
    }
    Ok(ChunkInput { sweep, points })
}

/// The chunk's part of the table.
pub(super) fn compute_chunk(input: &ChunkInput, control: &Control<'_>) -> Result<Output, Failure> {
    let table = run_sweep_part(
        &input.sweep.sweep,
        input.points.clone(),
        sweep::threads(),
        control.meter,
        &|f| control.report(f),
    )?;
    Ok(Output::Part {
        part_json: TableText::of(&table).json,
    })
}

/// An assembly ready to compute: its sweep and the parts its chunks stored.
pub(super) struct AssemblyInput {
    sweep: SweepInput,
    parts: Vec<String>,
}

pub(super) fn load_assembly(
    job: &ClaimedJob,
    profile: Option<Profile>,
    parts: Vec<String>,
    max_samples: usize,
) -> Result<AssemblyInput, Failure> {
    let sweep = sweep::load(parent_request(job, profile)?, max_samples)?;
    Ok(AssemblyInput { sweep, parts })
}

/// The sweep's result: its parts joined, its traces computed.
pub(super) fn assemble(input: &AssemblyInput, control: &Control<'_>) -> Result<Output, Failure> {
    let table = join(&input.parts).map_err(Failure::Internal)?;
    sweep::finish(&input.sweep, &table, control, 0.0)
}

/// The columnar JSON parts joined in order: each column's values, as their text, one
/// part after the other. Every part has the same columns in the same order.
fn join(parts: &[String]) -> Result<TableText, String> {
    let mut names: Vec<String> = Vec::new();
    let mut values: Vec<String> = Vec::new();
    for (k, part) in parts.iter().enumerate() {
        let columns: IndexMap<String, Box<RawValue>> = serde_json::from_str(part)
            .map_err(|e| format!("part {k} of the sweep is unreadable: {e}"))?;
        if k == 0 {
            names = columns.keys().cloned().collect();
            values = vec![String::new(); names.len()];
        } else if !columns.keys().eq(names.iter()) {
            return Err(format!("part {k} of the sweep has other columns"));
        }
        for (joined, raw) in values.iter_mut().zip(columns.values()) {
            let inner = raw
                .get()
                .strip_prefix('[')
                .and_then(|t| t.strip_suffix(']'))
                .ok_or_else(|| format!("part {k} of the sweep has a column that is no list"))?;
            if !joined.is_empty() && !inner.is_empty() {
                joined.push(',');
            }
            joined.push_str(inner);
        }
    }
    let mut json = String::from("{");
    for (i, (name, joined)) in names.iter().zip(&values).enumerate() {
        if i > 0 {
            json.push(',');
        }
        json.push_str(&serde_json::Value::from(name.as_str()).to_string());
        json.push_str(":[");
        json.push_str(joined);
        json.push(']');
    }
    json.push('}');
    Ok(TableText { names, json })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::columns_json;

    #[test]
    fn joined_parts_are_the_whole_table_byte_for_byte() {
        let (k_s, f) = ([100.0, 200.0, 300.0], [1.0 / 3.0, f64::NAN, 2.5e-17]);
        let whole = columns_json(&[("k_s", &k_s), ("body_f_hz", &f)]);
        let parts = [
            columns_json(&[("k_s", &k_s[..2]), ("body_f_hz", &f[..2])]),
            columns_json(&[("k_s", &k_s[2..]), ("body_f_hz", &f[2..])]),
        ];
        let joined = join(&parts).unwrap();
        assert_eq!(joined.json, whole);
        assert_eq!(joined.names, ["k_s", "body_f_hz"]);
        let other = columns_json(&[("c_s", &k_s[2..]), ("body_f_hz", &f[2..])]);
        assert!(join(&[parts[0].clone(), other]).is_err());
        assert!(join(&["{\"k_s\":3}".to_string()]).is_err());
    }
}
