//! The header lines: optional comment lines (`#multi:`), an optional track-name row and
//! the column-name row, which starts with the time column and fixes the delimiter.
//!
//! Field indices here are 0-based positions in a line split by the delimiter; a track
//! name at position `i` owns the columns from position `max(i, 1)` up to the next name.

use super::delimiter::Delimiter;
use super::diagnostics::Variant;
use super::error::IngestError;
use super::lines::Lines;
use super::number::{Cell, parse_cell};
use super::options::{LengthUnit, Limits};
use super::units::{Conversion, conversion, split_header};

/// One named column of the column-name row.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// 0-based position of the column's cells in every row.
    pub field: usize,
    /// The header cell as written, trimmed.
    pub header: String,
    /// Normalised name (`vx`, `y`, `θ`).
    pub name: String,
    pub conversion: Conversion,
}

/// A track and the indices (into [`Layout::columns`]) of its columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub name: String,
    pub columns: Vec<usize>,
}

/// Everything learnt from the header lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub variant: Variant,
    pub delimiter: Delimiter,
    /// 1-based line of the column-name row.
    pub column_row_line: usize,
    pub time: Column,
    /// Named columns after the time column, in file order.
    pub columns: Vec<Column>,
    pub tracks: Vec<Track>,
    /// Blank lines met among the header lines.
    pub blank_lines: usize,
    pub warnings: Vec<String>,
}

impl Layout {
    /// The column named `name` in track `track`, as an index into `columns`.
    pub fn find(&self, track: usize, name: &str) -> Option<usize> {
        let columns = &self.tracks[track].columns;
        columns
            .iter()
            .copied()
            .find(|&c| self.columns[c].name == name)
    }
}

/// If `line` starts with the time column's header (`t`, `time`, optionally followed by
/// a unit in brackets), the byte offset just after it.
fn time_header_end(line: &str) -> Option<usize> {
    let name = ["time", "Time", "t"].into_iter().find(|p| {
        line.strip_prefix(p).is_some_and(|rest| {
            !rest
                .chars()
                .next()
                .is_some_and(|c| c.is_alphanumeric() || matches!(c, '_' | '{'))
        })
    })?;
    let rest = &line[name.len()..];
    let spaced = rest.trim_start_matches(' ');
    let close = match spaced.chars().next() {
        Some('(') => spaced.find(')'),
        Some('[') => spaced.find(']'),
        _ => None,
    };
    Some(match close {
        Some(at) => line.len() - spaced.len() + at + 1,
        None => name.len(),
    })
}

/// True when a line begins with a number (up to the first built-in delimiter).
fn looks_numeric(line: &str) -> bool {
    let line = line.trim_start();
    let first = line.split(['\t', ';', ',', ' ']).next().unwrap_or_default();
    matches!(parse_cell(first, &mut None), Cell::Number { .. })
}

/// Reads the header lines, leaving `lines` at the first data line.
pub fn read(
    lines: &mut Lines<'_>,
    limits: &Limits,
    default_unit: LengthUnit,
) -> Result<Layout, IngestError> {
    let mut blank_lines = 0;
    let mut multi = false;
    let mut next_line = |multi: &mut bool| {
        for (number, line) in lines.by_ref() {
            let trimmed = line.trim();
            if trimmed.is_empty() {
                blank_lines += 1;
            } else if trimmed.starts_with('#') {
                *multi |= trimmed.starts_with("#multi:");
            } else {
                return Some((number, line));
            }
        }
        None
    };
    let no_rows = || IngestError::NoDataRows {
        detail: " (the file has headers only)".into(),
    };
    let (first_number, first) = next_line(&mut multi).ok_or_else(no_rows)?;
    let (name_row, (number, column_row)) = if time_header_end(first).is_some() {
        (None, (first_number, first))
    } else if looks_numeric(first) {
        return Err(IngestError::MissingHeader { line: first_number });
    } else {
        let second = next_line(&mut multi).ok_or_else(no_rows)?;
        if time_header_end(second.1).is_none() {
            return Err(if looks_numeric(second.1) {
                IngestError::MissingHeader { line: second.0 }
            } else {
                IngestError::MissingTimeColumn { line: second.0 }
            });
        }
        (Some(first), second)
    };
    let time_end = time_header_end(column_row).unwrap_or_default();
    let separator: String = column_row[time_end..]
        .chars()
        .take_while(|&c| !(c.is_alphanumeric() || matches!(c, '_' | '{' | '(' | '[')))
        .collect();
    let delimiter = Delimiter::from_separator(&separator).unwrap_or(Delimiter::Tab);

    let mut warnings = Vec::new();
    let (time, columns) = read_columns(column_row, number, &delimiter, limits, default_unit)?;
    let (mut tracks, ignored, ignored_count) = match name_row {
        Some(row) => named_tracks(row, &delimiter, &columns),
        None => (unnamed_tracks(&columns), Vec::new(), 0),
    };
    for track in &mut tracks {
        dedupe_columns(track, &columns, &mut warnings);
    }
    for name in &ignored {
        warnings.push(format!("track `{name}` has no columns and was ignored"));
    }
    if ignored_count > ignored.len() {
        warnings.push(format!(
            "{} more tracks have no columns and were ignored",
            ignored_count - ignored.len()
        ));
    }

    let trailing = column_row.ends_with(delimiter.as_str());
    let variant = match name_row {
        None => Variant::BareColumns,
        Some(_) if multi => Variant::Export6xMulti,
        Some(row) if row.starts_with('\t') && !trailing => Variant::TableCopy,
        Some(row) if row.starts_with(delimiter.as_str()) => Variant::Export6x,
        Some(_) => Variant::Legacy,
    };
    Ok(Layout {
        variant,
        delimiter,
        column_row_line: number,
        time,
        columns,
        tracks,
        blank_lines,
        warnings,
    })
}

/// Splits the column-name row. With the Space delimiter, a bracketed unit that became a
/// field of its own (`y (cm)`) is joined back to the name before it.
fn read_columns(
    row: &str,
    line: usize,
    delimiter: &Delimiter,
    limits: &Limits,
    default_unit: LengthUnit,
) -> Result<(Column, Vec<Column>), IngestError> {
    let mut cells: Vec<(usize, String)> = Vec::new();
    let mut field = 0;
    for raw in delimiter.fields(row) {
        let text = raw.trim();
        let is_unit = text.starts_with(['(', '[']);
        if delimiter.splits_at_spaces()
            && is_unit
            && let Some((_, last)) = cells.last_mut().filter(|(f, _)| *f + 1 == field)
        {
            last.push(' ');
            last.push_str(text);
            continue;
        }
        if !text.is_empty() {
            if cells.len() == limits.max_columns {
                return Err(IngestError::TooManyColumns {
                    line,
                    max: limits.max_columns,
                });
            }
            cells.push((field, text.to_owned()));
        }
        field += 1;
    }
    let mut columns = cells.into_iter().map(|(field, header)| {
        let (name, unit) = split_header(&header);
        let conversion =
            conversion(&name, unit, default_unit).ok_or_else(|| IngestError::UnsupportedUnit {
                line,
                column: field + 1,
                unit: unit.unwrap_or_default().to_owned(),
            })?;
        Ok(Column {
            field,
            header,
            name,
            conversion,
        })
    });
    let time = columns
        .next()
        .ok_or(IngestError::MissingTimeColumn { line })??;
    let rest = columns.collect::<Result<Vec<_>, _>>()?;
    Ok((time, rest))
}

/// Most tracks without columns named one by one in the warnings; the rest are counted.
const MAX_IGNORED_NAMED: usize = 8;

/// Tracks from a name row, by position, and the names of tracks that own no column (at
/// most [`MAX_IGNORED_NAMED`] of them) with their count. With the Space delimiter a name
/// containing spaces is split into neighbouring fields; those are joined back, and the
/// positions after it shifted accordingly.
///
/// Only tracks that own a column are kept, so what is stored is bounded by the columns
/// (and the column limit), not by the names a row can hold.
fn named_tracks(
    row: &str,
    delimiter: &Delimiter,
    columns: &[Column],
) -> (Vec<Track>, Vec<String>, usize) {
    let mut tracks: Vec<Track> = Vec::new();
    let (mut ignored, mut ignored_count) = (Vec::new(), 0);
    // The name being read.
    let mut open: Option<String> = None;
    let mut next_column = 0;
    // Columns are in field order: each name takes those before `end` (the next name's
    // position) that earlier names left, so the first also owns any column before it.
    let mut close = |open: Option<String>, end: usize| {
        let Some(name) = open else { return };
        let from = next_column;
        while next_column < columns.len() && columns[next_column].field < end {
            next_column += 1;
        }
        if next_column > from {
            tracks.push(Track {
                name,
                columns: (from..next_column).collect(),
            });
        } else {
            ignored_count += 1;
            if ignored.len() < MAX_IGNORED_NAMED {
                ignored.push(name);
            }
        }
    };
    let (mut shift, mut previous_filled, mut names) = (0, false, 0usize);
    for (index, raw) in delimiter.fields(row).enumerate() {
        let text = raw.trim();
        if text.is_empty() {
            previous_filled = false;
            continue;
        }
        match open.as_mut() {
            Some(name) if previous_filled && delimiter.splits_at_spaces() => {
                name.push(' ');
                name.push_str(text);
                shift += 1;
            }
            _ => {
                let start = index - shift;
                close(open.take(), start.max(1));
                open = Some(text.to_owned());
                names += 1;
            }
        }
        previous_filled = true;
    }
    if names == 0 {
        return (unnamed_tracks(columns), Vec::new(), 0);
    }
    close(open, usize::MAX);
    (tracks, ignored, ignored_count)
}

/// Tracks without a name row: a new track starts whenever a column name repeats.
fn unnamed_tracks(columns: &[Column]) -> Vec<Track> {
    let mut tracks: Vec<Track> = Vec::new();
    for (c, column) in columns.iter().enumerate() {
        let repeats = tracks
            .last()
            .is_none_or(|t| t.columns.iter().any(|&k| columns[k].name == column.name));
        if repeats {
            tracks.push(Track {
                name: format!("track {}", tracks.len() + 1),
                columns: Vec::new(),
            });
        }
        if let Some(track) = tracks.last_mut() {
            track.columns.push(c);
        }
    }
    tracks
}

/// Keeps the first of several equally named columns in a track.
fn dedupe_columns(track: &mut Track, columns: &[Column], warnings: &mut Vec<String>) {
    let mut kept: Vec<usize> = Vec::with_capacity(track.columns.len());
    for &c in &track.columns {
        if kept.iter().any(|&k| columns[k].name == columns[c].name) {
            warnings.push(format!(
                "track `{}` has a second `{}` column (field {}); it was ignored",
                track.name,
                columns[c].name,
                columns[c].field + 1
            ));
        } else {
            kept.push(c);
        }
    }
    track.columns = kept;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(text: &str) -> Result<Layout, IngestError> {
        read(&mut Lines::new(text), &Limits::default(), LengthUnit::M)
    }

    fn summary(l: &Layout) -> Vec<(String, Vec<String>)> {
        l.tracks
            .iter()
            .map(|t| {
                let names = t
                    .columns
                    .iter()
                    .map(|&c| l.columns[c].name.clone())
                    .collect();
                (t.name.clone(), names)
            })
            .collect()
    }

    fn track(name: &str, columns: &[&str]) -> (String, Vec<String>) {
        (name.into(), columns.iter().map(|c| c.to_string()).collect())
    }

    #[test]
    fn finds_the_time_header_with_and_without_unit() {
        assert_eq!(time_header_end("t\tx"), Some(1));
        assert_eq!(time_header_end("t (s);y"), Some(5));
        assert_eq!(time_header_end("t[ms] y"), Some(5));
        assert_eq!(time_header_end("time,y"), Some(4));
        assert_eq!(time_header_end("t"), Some(1));
        assert_eq!(time_header_end("tire"), None);
        assert_eq!(time_header_end("t_A"), None);
        assert_eq!(time_header_end("\tt"), None);
    }

    #[test]
    fn reads_a_multi_track_export() {
        let l = layout("#multi:\n,sprung,,unsprung,,\nt,x,y,x,y,\n").unwrap();
        assert_eq!(l.variant, Variant::Export6xMulti);
        assert_eq!(l.delimiter, Delimiter::Comma);
        assert_eq!(l.column_row_line, 3);
        assert_eq!(
            summary(&l),
            [track("sprung", &["x", "y"]), track("unsprung", &["x", "y"])]
        );
        assert_eq!(l.columns[3].field, 4);
    }

    #[test]
    fn tells_table_copy_from_export_and_legacy() {
        assert_eq!(
            layout("\tmass A\t\t\nt\tx\ty\t\n").unwrap().variant,
            Variant::Export6x
        );
        assert_eq!(
            layout("\tmassa_A\nt\tx\ty\n").unwrap().variant,
            Variant::TableCopy
        );
        assert_eq!(
            layout("\tmassa_A\nt;x;y\n").unwrap().variant,
            Variant::TableCopy
        );
        assert_eq!(
            layout("mass_A\nt\tx\ty\n").unwrap().variant,
            Variant::Legacy
        );
        assert_eq!(layout("t\tx\ty\n").unwrap().variant, Variant::BareColumns);
    }

    #[test]
    fn joins_track_names_split_by_the_space_delimiter() {
        let l = layout(" mass A  mass B  \nt x y x y \n").unwrap();
        assert_eq!(l.delimiter, Delimiter::Space);
        assert_eq!(
            summary(&l),
            [track("mass A", &["x", "y"]), track("mass B", &["x", "y"])]
        );
    }

    #[test]
    fn joins_units_split_by_the_space_delimiter() {
        let l = layout("t (s) y (cm)\n").unwrap();
        assert_eq!(l.time.header, "t (s)");
        assert_eq!(
            (l.columns[0].header.as_str(), l.columns[0].field),
            ("y (cm)", 1)
        );
    }

    #[test]
    fn splits_unnamed_repeated_column_groups_into_tracks() {
        let l = layout("t\tx\ty\tx\ty\n").unwrap();
        assert_eq!(
            summary(&l),
            [track("track 1", &["x", "y"]), track("track 2", &["x", "y"])]
        );
    }

    #[test]
    fn normalises_tex_names_in_legacy_headers() {
        let l = layout("mass_A\nt\ty\tv_{y}\ta_{y}\n").unwrap();
        assert_eq!(summary(&l), [track("mass_A", &["y", "vy", "ay"])]);
    }

    #[test]
    fn rejects_a_file_without_headers() {
        let e = layout("\n0.0\t0.5\n").unwrap_err();
        assert_eq!((e.code(), e.line()), ("missing_header", Some(2)));
        let e = layout("mass_A\n0.0\t0.5\n").unwrap_err();
        assert_eq!((e.code(), e.line()), ("missing_header", Some(2)));
    }

    #[test]
    fn rejects_a_column_row_without_time() {
        let e = layout("\tmass A\t\t\nframe\tx\ty\t\n").unwrap_err();
        assert_eq!(
            (e.code(), e.line(), e.column()),
            ("missing_time_column", Some(2), Some(1))
        );
    }

    #[test]
    fn rejects_more_columns_than_the_limit() {
        let limits = Limits {
            max_columns: 3,
            ..Limits::default()
        };
        let e = read(&mut Lines::new("t\tx\ty\tvx\n"), &limits, LengthUnit::M).unwrap_err();
        assert_eq!((e.code(), e.line()), ("too_many_columns", Some(1)));
        assert!(read(&mut Lines::new("t\tx\ty\t\t\n"), &limits, LengthUnit::M).is_ok());
    }

    #[test]
    fn rejects_a_length_column_with_a_time_unit() {
        let e = layout("t;y (s)\n").unwrap_err();
        assert_eq!(
            (e.code(), e.line(), e.column()),
            ("unsupported_unit", Some(1), Some(2))
        );
    }

    #[test]
    fn names_without_columns_are_counted_not_kept() {
        // Found by fuzzing (bytes allocated by a generated export): every name of the
        // name row became a track, and every track without columns a warning, so 200 kB
        // of one-letter names allocated 27 MB and left 100 000 warnings in the stored
        // diagnostics. Only tracks that own a column are kept now; a few names of the
        // others are given, and their count.
        let mut text = String::from("\tmass A");
        text.push_str(&"\tn".repeat(100_000));
        text.push_str("\nt\ty\n");
        let l = layout(&text).unwrap();
        assert_eq!(summary(&l), [track("mass A", &["y"])]);
        assert_eq!(
            l.warnings.len(),
            MAX_IGNORED_NAMED + 1,
            "{:?}",
            &l.warnings[..3]
        );
        assert_eq!(l.warnings[0], "track `n` has no columns and was ignored");
        assert_eq!(
            l.warnings[MAX_IGNORED_NAMED],
            "99992 more tracks have no columns and were ignored"
        );
        // A name owns the columns from its position to the next name's, and one named
        // past the last column owns nothing.
        let l = layout("a\t\t\tb\t\tc\nt\tx\t\ty\n").unwrap();
        assert_eq!(summary(&l), [track("a", &["x"]), track("b", &["y"])]);
        assert_eq!(l.warnings, ["track `c` has no columns and was ignored"]);
        let l = layout("a\t\tb\t\tc\t\td\nt\t\tx\t\ty\n").unwrap();
        assert_eq!(summary(&l), [track("b", &["x"]), track("c", &["y"])]);
        assert_eq!(l.warnings.len(), 2, "{:?}", l.warnings);
    }

    #[test]
    fn ignores_a_second_column_of_the_same_name() {
        let l = layout(",a,,,\nt,x,y,y,\n").unwrap();
        assert_eq!(summary(&l), [track("a", &["x", "y"])]);
        assert_eq!(l.warnings.len(), 1);
    }
}
