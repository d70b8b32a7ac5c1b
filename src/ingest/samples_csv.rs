//! The samples CSV this server writes (`GET /api/v1/runs/{id}/samples?format=csv`): a
//! header row naming the channels, then one row of numbers per sample, comma-separated
//! with a decimal point. Read back so that a run downloaded from the server can be fitted
//! or compared offline like a Tracker export. An empty `z_u` cell is a gap of the
//! unsprung track (the server writes its NaN so) and reads back as NaN.

use super::error::IngestError;
use super::options::{Limits, ParseOptions};
use super::parse_tracker;

/// The channels of a track as read from a file [s, m].
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSamples {
    /// Times, strictly increasing.
    pub t: Vec<f64>,
    /// Sprung-mass height.
    pub z_s: Vec<f64>,
    /// Unsprung-mass height, when the file has it; NaN in its gaps.
    pub z_u: Option<Vec<f64>>,
}

/// Whether `text`'s first non-blank line is a samples CSV header (names `t` and `z_s`).
fn is_samples_header(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .is_some_and(|header| {
            let names: Vec<&str> = header.split(',').map(str::trim).collect();
            names.contains(&"t") && names.contains(&"z_s")
        })
}

/// Reads a samples CSV (see the module documentation).
///
/// # Errors
/// The line and column of a cell that is not a finite number; a missing `t` or `z_s`
/// column; times that do not increase; over the limits.
pub fn parse_samples_csv(text: &str, limits: &Limits) -> Result<TrackSamples, IngestError> {
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let (header_line, header) = rows.next().ok_or(IngestError::EmptyFile)?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let index = |name: &str| names.iter().position(|n| *n == name);
    let t_at = index("t").ok_or(IngestError::MissingTimeColumn { line: header_line })?;
    let z_s_at = index("z_s").ok_or_else(|| IngestError::MissingPositionColumn {
        line: header_line,
        track: "z_s".into(),
    })?;
    let z_u_at = index("z_u");
    let mut out = TrackSamples {
        t: Vec::new(),
        z_s: Vec::new(),
        z_u: z_u_at.map(|_| Vec::new()),
    };
    for (line, row) in rows {
        if out.t.len() >= limits.max_rows {
            return Err(IngestError::TooManyRows {
                line,
                max: limits.max_rows,
            });
        }
        let cells: Vec<&str> = row.split(',').map(str::trim).collect();
        let cell = |at: usize| -> Result<f64, IngestError> {
            let token = cells.get(at).copied().unwrap_or("");
            let value: f64 = token.parse().map_err(|_| IngestError::InvalidNumber {
                line,
                column: at + 1,
                token: token.to_string(),
            })?;
            if value.is_finite() {
                Ok(value)
            } else {
                Err(IngestError::NonFiniteValue {
                    line,
                    column: at + 1,
                    token: token.to_string(),
                })
            }
        };
        let t = cell(t_at)?;
        if let Some(&previous) = out.t.last()
            && t <= previous
        {
            return Err(IngestError::TimeNotIncreasing {
                line,
                previous,
                current: t,
            });
        }
        out.t.push(t);
        out.z_s.push(cell(z_s_at)?);
        if let (Some(at), Some(z_u)) = (z_u_at, out.z_u.as_mut()) {
            let gap = cells.get(at).is_none_or(|c| c.is_empty());
            z_u.push(if gap { f64::NAN } else { cell(at)? });
        }
    }
    Ok(out)
}

/// Reads the track of a file: a samples CSV when its header names `t` and `z_s`, a
/// Tracker export (any variant [`parse_tracker`] reads, under `options`) otherwise.
///
/// # Errors
/// The reader's refusal, with line and column.
pub fn read_track(bytes: &[u8], options: &ParseOptions) -> Result<TrackSamples, IngestError> {
    if let Ok(text) = std::str::from_utf8(bytes)
        && is_samples_header(text)
    {
        return parse_samples_csv(text, &options.limits);
    }
    let parsed = parse_tracker(bytes, options)?;
    Ok(TrackSamples {
        t: parsed.t,
        z_s: parsed.z_s,
        z_u: parsed.z_u,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_what_the_samples_route_writes() {
        let csv = "t,z_s,z_u\n0,0.1,0.01\n0.5,0.05,0.005\n1,0.0,0.0\n";
        let track = read_track(csv.as_bytes(), &ParseOptions::default()).unwrap();
        assert_eq!(track.t, [0.0, 0.5, 1.0]);
        assert_eq!(track.z_s, [0.1, 0.05, 0.0]);
        assert_eq!(track.z_u.unwrap(), [0.01, 0.005, 0.0]);
    }

    #[test]
    fn an_empty_z_u_cell_is_a_gap() {
        let track =
            parse_samples_csv("t,z_s,z_u\n0,0.1,\n0.5,0.05,0.005\n", &Limits::default()).unwrap();
        let z_u = track.z_u.unwrap();
        assert!(z_u[0].is_nan() && z_u[1] == 0.005);
        let e = parse_samples_csv("t,z_s,z_u\n0,,0.1\n", &Limits::default()).unwrap_err();
        assert_eq!((e.code(), e.column()), ("invalid_number", Some(2)));
    }

    #[test]
    fn a_bad_cell_is_named_by_line_and_column() {
        let e = parse_samples_csv("t,z_s\n0,0.1\n0.1,x\n", &Limits::default()).unwrap_err();
        assert_eq!(
            (e.code(), e.line(), e.column()),
            ("invalid_number", Some(3), Some(2))
        );
    }
}
