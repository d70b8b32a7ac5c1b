//! Parser for the text that Open Source Physics **Tracker** exports, turning a student's
//! upload into the time series of the quarter-car bench.
//!
//! Pure code: [`parse_tracker`] takes the uploaded bytes and options and returns either
//! a [`ParsedTrack`] or an [`IngestError`]; it does no I/O and keeps no state.
//!
//! # Conventions
//!
//! * Output is SI: time in seconds, positions in metres, velocities in m/s,
//!   accelerations in m/s². Headers may carry a unit (`y (cm)`, `t[ms]`); columns
//!   without one are taken to be in [`ParseOptions::default_length_unit`] (time in s).
//!   When nobody stated that unit, a used `y` column that does not fit the bench in it
//!   is reported in [`Diagnostics::implausible_units`] (see the `plausible` module).
//! * `z_s` and `z_u` are Tracker's `y` (vertical, up) of the sprung and the unsprung
//!   track, as absolute positions in Tracker's world frame: no offset is removed.
//!   Tracker's `x` is horizontal and is never used for either.
//! * Lines and columns in errors are 1-based; a "column" is the field index within the
//!   line after splitting at the delimiter.
//! * Accepted layouts: Tracker 6.x File > Export > Data (one or several tracks), the
//!   data-table copy, Tracker ≤ 6.0.7 exports, and a bare column-name row; any of Tab,
//!   comma, semicolon, space (one per cell), runs of spaces aligning the columns, or a
//!   custom delimiter; `.` or `,` decimals; UTF-8 (with or without BOM), UTF-16 with BOM,
//!   or Windows-1252.
//! * Missing cells are `None` in [`ColumnInfo::values`]. Rows without a time or the
//!   sprung track's `y` are dropped and counted in [`Diagnostics::rows_dropped`]; rows
//!   where only the unsprung track's `y` is missing are kept, and [`ParsedTrack::z_u`] is
//!   NaN there (a gap, counted in [`Diagnostics::unsprung_gaps`]). No other non-finite
//!   number is ever returned.

mod decode;
mod delimiter;
mod diagnostics;
mod error;
mod layout;
mod lines;
mod number;
mod options;
mod plausible;
mod samples_csv;
mod table;
mod time;
mod tracks;
mod units;

use serde::Serialize;

pub use decode::TextEncoding;
pub use delimiter::Delimiter;
pub use diagnostics::{
    ColumnUnit, Diagnostics, DroppedRows, Precision, TimeRecompute, TrackColumns, UnsprungGaps,
    Variant,
};
pub use error::{IngestError, IngestErrorKind};
pub use lines::LineEnding;
pub use number::DecimalSeparator;
pub use options::{LengthUnit, Limits, MAX_ABS_VALUE, MIN_ROWS, ParseOptions, TrackSelection};
pub use plausible::{ImplausibleUnit, MAX_ABS_M, MAX_SPAN_M};
pub use samples_csv::{TrackSamples, parse_samples_csv, read_track};
pub use tracks::{canonical_track_name, same_track_name};
pub use units::{Conversion, Quantity, UnitSource};

/// One parsed column (other than time), for previews.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnInfo {
    pub track: String,
    /// Normalised name (`y`, `vx`, `θ`).
    pub name: String,
    /// Unit of `values`: the SI unit when converted, otherwise the header's unit.
    pub unit: Option<String>,
    /// One entry per kept row; `None` where the cell was empty or not a number.
    pub values: Vec<Option<f64>>,
}

/// The bench data read from an upload.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParsedTrack {
    /// Time of each kept row (s), strictly increasing.
    pub t: Vec<f64>,
    /// Vertical position `y` of the sprung track (m), absolute.
    pub z_s: Vec<f64>,
    /// Vertical position `y` of the unsprung track (m), when the file has one; NaN in the
    /// rows where that track has no mark.
    pub z_u: Option<Vec<f64>>,
    pub diagnostics: Diagnostics,
    /// Every column of every track, in file order, aligned with `t`.
    pub columns: Vec<ColumnInfo>,
}

/// Parses a Tracker export. See the module documentation for units and conventions.
pub fn parse_tracker(bytes: &[u8], opts: &ParseOptions) -> Result<ParsedTrack, IngestError> {
    opts.validate()?;
    let limits = &opts.limits;
    if bytes.len() > limits.max_bytes {
        return Err(IngestError::TooLarge {
            size: bytes.len(),
            max: limits.max_bytes,
        });
    }
    let (text, encoding) = decode::decode(bytes)?;
    if text.trim().is_empty() {
        return Err(IngestError::EmptyFile);
    }
    let mut lines = lines::Lines::new(&text);
    let mut layout = layout::read(&mut lines, limits, opts.default_length_unit)?;
    if layout.tracks.is_empty() {
        return Err(IngestError::MissingPositionColumn {
            line: layout.column_row_line,
            track: String::from("(none)"),
        });
    }
    let selection = tracks::select(&layout.tracks, &opts.tracks)?;
    let y_of = |track: usize| {
        layout
            .find(track, "y")
            .ok_or_else(|| IngestError::MissingPositionColumn {
                line: layout.column_row_line,
                track: layout.tracks[track].name.clone(),
            })
    };
    let required = table::Required {
        sprung: y_of(selection.sprung)?,
        unsprung: selection.unsprung.map(y_of).transpose()?,
    };
    let mut table = table::read(&mut lines, &layout, required, limits.max_rows)?;
    check_row_count(&table)?;

    let time = time::regularise(&mut table.t, &table.frames, opts.fps);
    let mut warnings = std::mem::take(&mut layout.warnings);
    warnings.extend(selection.warnings);
    warnings.extend(time_warnings(&time, opts.fps));
    let gaps = table.unsprung_gaps;
    if gaps.rows > 0 {
        warnings.push(format!(
            "the unsprung track has no y in {} rows ({} gaps); the sprung track keeps them, and z_u is missing there",
            gaps.rows, gaps.gaps
        ));
    }
    if table.short_rows > 0 {
        warnings.push(format!(
            "{} rows have fewer values than the {} columns; in a file aligned with spaces an empty cell cannot be seen, so their values were given to the first columns",
            table.short_rows,
            1 + layout.columns.len()
        ));
    }
    let owner = owners(&layout);
    for (c, &count) in table.text_cells.iter().enumerate().filter(|(_, n)| **n > 0) {
        warnings.push(format!(
            "column `{}` of track `{}`: {count} cells are not numbers and were left empty",
            layout.columns[c].name, layout.tracks[owner[c]].name
        ));
    }
    // The sprung y is present in every kept row; the unsprung y may leave gaps (NaN).
    let channel = |c: usize| -> Vec<f64> {
        table.values[c]
            .iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect()
    };
    let z_s = channel(required.sprung);
    let z_u = required.unsprung.map(channel);
    let implausible_units: Vec<ImplausibleUnit> = std::iter::once((required.sprung, &z_s))
        .chain(required.unsprung.zip(z_u.as_ref()))
        .filter(|&(c, _)| {
            !opts.length_unit_stated && layout.columns[c].conversion.source == UnitSource::Default
        })
        .filter_map(|(c, values)| {
            let track = &layout.tracks[owner[c]].name;
            plausible::check(
                track,
                &layout.columns[c].name,
                values,
                opts.default_length_unit,
            )
        })
        .collect();
    warnings.extend(implausible_units.iter().map(ImplausibleUnit::message));

    let diagnostics = Diagnostics {
        variant: layout.variant,
        encoding,
        line_ending: lines.ending(),
        delimiter: layout.delimiter.clone(),
        decimal_separator: table.decimal,
        precision: table.precision,
        tracks: layout
            .tracks
            .iter()
            .map(|t| TrackColumns {
                name: t.name.clone(),
                columns: t
                    .columns
                    .iter()
                    .map(|&c| layout.columns[c].name.clone())
                    .collect(),
            })
            .collect(),
        sprung_track: layout.tracks[selection.sprung].name.clone(),
        unsprung_track: selection.unsprung.map(|u| layout.tracks[u].name.clone()),
        rows_read: table.rows_read,
        rows_kept: table.t.len(),
        rows_dropped: table.dropped,
        unsprung_gaps: table.unsprung_gaps,
        implausible_units,
        blank_lines: layout.blank_lines + table.blank_lines,
        frame_interval_s: time.frame_interval_s,
        frame_interval_max_deviation_s: time.max_deviation_s,
        frame_interval_uniform: time.uniform,
        time_rounded_to_ms: time.rounded_to_ms,
        time_recomputed: time.recompute.is_some(),
        time_recompute: time.recompute,
        units: std::iter::once((None, &layout.time))
            .chain(
                layout
                    .columns
                    .iter()
                    .enumerate()
                    .map(|(c, col)| (Some(owner[c]), col)),
            )
            .map(|(track, col)| ColumnUnit {
                track: track.map(|t| layout.tracks[t].name.clone()),
                column: col.name.clone(),
                header: col.header.clone(),
                conversion: col.conversion.clone(),
            })
            .collect(),
        warnings,
    };
    let columns = layout
        .columns
        .into_iter()
        .zip(table.values)
        .zip(owner)
        .map(|((col, values), track)| ColumnInfo {
            track: layout.tracks[track].name.clone(),
            name: col.name,
            unit: col
                .conversion
                .si_unit
                .map(str::to_owned)
                .or(col.conversion.unit),
            values,
        })
        .collect();
    Ok(ParsedTrack {
        t: table.t,
        z_s,
        z_u,
        diagnostics,
        columns,
    })
}

fn check_row_count(table: &table::Table) -> Result<(), IngestError> {
    let kept = table.t.len();
    if kept == 0 {
        let dropped = table.dropped.total();
        return Err(IngestError::NoDataRows {
            detail: if dropped == 0 {
                String::new()
            } else {
                format!(" ({dropped} rows were read, none with a time and the tracked y)")
            },
        });
    }
    if kept < MIN_ROWS {
        return Err(IngestError::TooFewRows {
            found: kept,
            min: MIN_ROWS,
        });
    }
    Ok(())
}

/// Track index owning each layout column.
fn owners(layout: &layout::Layout) -> Vec<usize> {
    let mut owner = vec![0; layout.columns.len()];
    for (t, track) in layout.tracks.iter().enumerate() {
        for &c in &track.columns {
            owner[c] = t;
        }
    }
    owner
}

fn time_warnings(time: &time::TimeBase, fps: Option<f64>) -> Vec<String> {
    let mut warnings = Vec::new();
    if !time.uniform {
        warnings.push(format!(
            "time steps are not uniform (largest deviation {:.4} s from the median {:.4} s); frames may have been skipped or dropped",
            time.max_deviation_s, time.frame_interval_s
        ));
    }
    if let Some(fps) = fps
        && (time.frame_interval_s * fps - 1.0).abs() > 0.01
    {
        warnings.push(format!(
            "the file's frame interval {:.5} s does not match the given {fps} fps; the given rate was used",
            time.frame_interval_s
        ));
    }
    match time.recompute {
        Some(TimeRecompute::SnappedRate { fps }) => warnings.push(format!(
            "times were rounded to 1 ms; they were rebuilt at exactly {fps:.3} fps"
        )),
        Some(TimeRecompute::UniformSpan { frame_interval_s }) => warnings.push(format!(
            "times were rounded to 1 ms; they were rebuilt with a uniform step of {frame_interval_s:.6} s"
        )),
        _ => {}
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tracker ≤ 6.0.7, columns aligned with runs of spaces, 9-decimal E notation: 72
    /// frames at 60 fps of y = d0·e^{−σt}(cos ω_d t + σ/ω_d·sin ω_d t) with f_n = 1.70 Hz,
    /// ζ = 0.10 and d0 = 5.196257187 mm, CRLF.
    const ALIGNED: &[u8] = include_bytes!("../../tests/fixtures/tracker/legacy_aligned_spaces.txt");

    fn aligned_release(t: f64) -> f64 {
        use std::f64::consts::TAU;
        let (omega, zeta) = (TAU * 1.70, 0.10);
        let (sigma, omega_d) = (zeta * omega, omega * (1.0f64 - zeta * zeta).sqrt());
        0.005_196_257_187
            * (-sigma * t).exp()
            * ((omega_d * t).cos() + sigma / omega_d * (omega_d * t).sin())
    }

    #[test]
    fn reads_an_old_export_aligned_with_runs_of_spaces() {
        let p = parse_tracker(ALIGNED, &ParseOptions::default()).unwrap();
        assert_eq!(p.t.len(), 72);
        for (n, (&t, &z)) in p.t.iter().zip(&p.z_s).enumerate() {
            let exact = n as f64 / 60.0;
            // Nine decimals of the mantissa: within 5·10⁻¹⁰ relative.
            assert!((t - exact).abs() <= 5e-10 * exact, "t[{n}] = {t}");
            let y = aligned_release(exact);
            assert!(
                (z - y).abs() <= 5e-10 * y.abs() + 1e-15,
                "y[{n}] = {z}, not {y}"
            );
        }
        assert_eq!(p.z_s[2], 4.877942062e-3);
        let d = &p.diagnostics;
        assert_eq!(d.variant, Variant::Legacy);
        assert_eq!(d.delimiter, Delimiter::AlignedSpaces);
        assert_eq!(d.precision, Precision::Full);
        assert_eq!(d.decimal_separator, DecimalSeparator::Point);
        assert_eq!(d.line_ending, LineEnding::Crlf);
        assert_eq!(d.sprung_track, "mass_A");
        assert_eq!(d.tracks[0].columns, ["y"]);
        assert_eq!((d.rows_read, d.rows_kept), (72, 72));
        assert_eq!(d.rows_dropped, DroppedRows::default());
        assert!((d.frame_interval_s - 1.0 / 60.0).abs() < 1e-9);
        assert!(d.frame_interval_uniform && !d.time_rounded_to_ms && !d.time_recomputed);
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(json["delimiter"], "aligned_spaces");
    }

    #[test]
    fn an_aligned_file_says_when_a_row_is_short_of_values() {
        let mut text = String::from("mass_A\nt        y        vy\n");
        for n in 0..10 {
            let vy = if n == 0 {
                String::new()
            } else {
                format!("{:.3}", -0.6)
            };
            text.push_str(&format!(
                "{:.6}   {:.3}   {vy}\n",
                n as f64 / 60.0,
                0.5 - 0.01 * n as f64
            ));
        }
        text.push_str("   \n");
        let p = parse_tracker(text.as_bytes(), &ParseOptions::default()).unwrap();
        assert_eq!(p.z_s.len(), 10);
        assert_eq!(p.columns[1].values[0], None);
        assert_eq!(p.diagnostics.blank_lines, 1);
        assert!(
            p.diagnostics
                .warnings
                .iter()
                .any(|w| w.starts_with("1 rows have fewer values")),
            "{:?}",
            p.diagnostics.warnings
        );
    }

    /// Tracker 6.x, two tracks (`sprung`, `unsprung`), 181 frames at 60 fps; the unsprung
    /// marker is missing in frames 0–19 (the release), 90–95 and 150–155.
    const TWO_TRACKS: &[u8] =
        include_bytes!("../../tests/fixtures/tracker/export_two_tracks_unsprung_gaps.txt");

    fn unmarked(n: usize) -> bool {
        n < 20 || (90..96).contains(&n) || (150..156).contains(&n)
    }

    #[test]
    fn the_sprung_track_keeps_the_rows_where_only_the_unsprung_mark_is_missing() {
        let p = parse_tracker(TWO_TRACKS, &ParseOptions::default()).unwrap();
        assert_eq!(p.t.len(), 181);
        assert!(p.z_s.iter().all(|z| z.is_finite()));
        assert_eq!(p.z_s[0], 0.55);
        let z_u = p.z_u.as_ref().unwrap();
        for (n, z) in z_u.iter().enumerate() {
            assert_eq!(z.is_nan(), unmarked(n), "frame {n}: {z}");
        }
        let d = &p.diagnostics;
        assert_eq!((d.rows_read, d.rows_kept), (181, 181));
        assert_eq!(d.rows_dropped.total(), 0);
        assert_eq!(d.unsprung_gaps, UnsprungGaps { rows: 32, gaps: 3 });
        assert!(
            d.warnings
                .iter()
                .any(|w| w.contains("no y in 32 rows (3 gaps)")),
            "{:?}",
            d.warnings
        );
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(
            json["unsprung_gaps"],
            serde_json::json!({"rows": 32, "gaps": 3})
        );
    }
}
