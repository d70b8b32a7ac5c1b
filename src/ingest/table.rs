//! The data rows below the headers: splitting, number parsing, conversion to SI, and
//! deciding which rows to keep.
//!
//! Fields past the last named column must be empty (trailing delimiters are fine); rows
//! may be shorter than the header, the missing cells being empty. Cells that are not
//! numbers are refused in the time column and the chosen `y` columns; elsewhere they are
//! counted and left empty (Tracker text columns).
//!
//! A row is kept when it has a time and the sprung track's `y`; the unsprung track's `y`
//! may be missing (its marker hidden or not clicked in that frame), which leaves a gap in
//! the unsprung channel but loses nothing of the sprung one.

use super::delimiter::Delimiter;
use super::diagnostics::{DroppedRows, Precision, UnsprungGaps};
use super::error::IngestError;
use super::layout::Layout;
use super::lines::Lines;
use super::number::{Cell, DecimalSeparator, looks_like_fraction_part, parse_cell};
use super::options::MAX_ABS_VALUE;

/// The columns (indices into [`Layout::columns`]) a row must have to be kept.
#[derive(Debug, Clone, Copy)]
pub struct Required {
    pub sprung: usize,
    pub unsprung: Option<usize>,
}

/// The kept rows, column by column, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub t: Vec<f64>,
    /// Frame number of each kept row: its 0-based position among the data rows that
    /// hold at least one value (rows of empty cells are not frames).
    pub frames: Vec<usize>,
    /// One vector per layout column, aligned with `t`.
    pub values: Vec<Vec<Option<f64>>>,
    /// Per layout column: cells that were not numbers and were left empty.
    pub text_cells: Vec<usize>,
    /// Rows of a column-aligned file with fewer values than columns (read from the left).
    pub short_rows: usize,
    pub rows_read: usize,
    pub dropped: DroppedRows,
    pub unsprung_gaps: UnsprungGaps,
    pub blank_lines: usize,
    pub decimal: DecimalSeparator,
    pub precision: Precision,
}

/// Where a field's cells go: slot 0 is time, slot `k + 1` is layout column `k`.
struct Slots {
    of_field: Vec<Option<usize>>,
    factor: Vec<f64>,
    required: Vec<bool>,
}

impl Slots {
    fn new(layout: &Layout, required: Required) -> Self {
        let all = std::iter::once(&layout.time).chain(&layout.columns);
        let width = all.clone().map(|c| c.field + 1).max().unwrap_or(1);
        let mut of_field = vec![None; width];
        for (slot, column) in all.clone().enumerate() {
            of_field[column.field] = Some(slot);
        }
        let mut needed = vec![false; layout.columns.len() + 1];
        needed[0] = true;
        for c in std::iter::once(required.sprung).chain(required.unsprung) {
            needed[c + 1] = true;
        }
        Self {
            of_field,
            factor: all.map(|c| c.conversion.factor).collect(),
            required: needed,
        }
    }
}

/// Reads every remaining line of `lines` as a data row.
pub fn read(
    lines: &mut Lines<'_>,
    layout: &Layout,
    required: Required,
    max_rows: usize,
) -> Result<Table, IngestError> {
    let slots = Slots::new(layout, required);
    let comma = layout.delimiter == Delimiter::Comma;
    let mut decimal = comma.then_some(DecimalSeparator::Point);
    let width = slots.factor.len();
    let mut table = Table {
        t: Vec::new(),
        frames: Vec::new(),
        values: vec![Vec::new(); width - 1],
        text_cells: vec![0; width - 1],
        short_rows: 0,
        rows_read: 0,
        dropped: DroppedRows::default(),
        unsprung_gaps: UnsprungGaps::default(),
        blank_lines: 0,
        decimal: DecimalSeparator::Point,
        precision: Precision::Formatted,
    };
    let mut row: Vec<Option<f64>> = vec![None; width];
    let mut previous_time: Option<f64> = None;
    let mut frame_count = 0;
    let (mut scientific_times, mut plain_times) = (0usize, 0usize);

    let aligned = layout.delimiter == Delimiter::AlignedSpaces;
    let named = 1 + layout.columns.len();
    for (line, text) in lines {
        // A line of delimiters is a row of empty cells, except where spaces only align.
        if text.trim().is_empty() && (aligned || !text.contains(layout.delimiter.as_str())) {
            table.blank_lines += 1;
            continue;
        }
        if table.rows_read == max_rows {
            return Err(IngestError::TooManyRows {
                line,
                max: max_rows,
            });
        }
        table.rows_read += 1;
        row.fill(None);
        if aligned && layout.delimiter.fields(text).count() < named {
            table.short_rows += 1;
        }
        for (field, raw) in layout.delimiter.fields(text).enumerate() {
            let token = raw.trim();
            let column = field + 1;
            if comma && looks_like_fraction_part(token) {
                return Err(IngestError::AmbiguousDelimiter { line, column });
            }
            let Some(&slot) = slots.of_field.get(field) else {
                if token.is_empty() {
                    continue;
                }
                return Err(if comma {
                    IngestError::AmbiguousDelimiter { line, column }
                } else {
                    IngestError::TooManyFields { line, column }
                });
            };
            let Some(slot) = slot else { continue };
            match parse_cell(token, &mut decimal) {
                Cell::Empty => {}
                Cell::Number { value, scientific } => {
                    let value = value * slots.factor[slot];
                    if value.abs() > MAX_ABS_VALUE {
                        return Err(IngestError::ValueOutOfRange {
                            line,
                            column,
                            value,
                        });
                    }
                    if slot == 0 {
                        scientific_times += usize::from(scientific);
                        plain_times += usize::from(!scientific);
                    }
                    row[slot] = Some(value);
                }
                Cell::NonFinite => {
                    return Err(IngestError::NonFiniteValue {
                        line,
                        column,
                        token: token.to_owned(),
                    });
                }
                Cell::Text if slots.required[slot] => {
                    return Err(IngestError::InvalidNumber {
                        line,
                        column,
                        token: token.to_owned(),
                    });
                }
                Cell::Text => table.text_cells[slot - 1] += 1,
            }
        }
        if let Some(t) = row[0] {
            if let Some(previous) = previous_time.filter(|&p| t <= p) {
                return Err(IngestError::TimeNotIncreasing {
                    line,
                    previous,
                    current: t,
                });
            }
            previous_time = Some(t);
        }
        frame_count += usize::from(row.iter().any(Option::is_some));
        if let Some(reason) = drop_reason(&row, required, &mut table.dropped) {
            *reason += 1;
            continue;
        }
        if let Some(u) = required.unsprung {
            let missing = row[u + 1].is_none();
            let gap_open = table.values[u].last().is_some_and(Option::is_none);
            table.unsprung_gaps.rows += usize::from(missing);
            table.unsprung_gaps.gaps += usize::from(missing && !gap_open);
        }
        table.t.extend(row[0]);
        table.frames.push(frame_count - 1);
        for (values, cell) in table.values.iter_mut().zip(&row[1..]) {
            values.push(*cell);
        }
    }
    table.decimal = decimal.unwrap_or_default();
    if scientific_times > plain_times {
        table.precision = Precision::Full;
    }
    Ok(table)
}

/// The counter to bump if the row cannot be kept.
fn drop_reason<'a>(
    row: &[Option<f64>],
    required: Required,
    dropped: &'a mut DroppedRows,
) -> Option<&'a mut usize> {
    let has_values = row[1..].iter().any(Option::is_some);
    let reason = match (row[0], has_values) {
        (None, false) => &mut dropped.all_values_missing,
        (None, true) => &mut dropped.time_missing,
        (Some(_), false) => &mut dropped.only_time,
        _ if row[required.sprung + 1].is_none() => &mut dropped.sprung_missing,
        _ => return None,
    };
    Some(reason)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(row: &[Option<f64>], unsprung: Option<usize>) -> DroppedRows {
        let mut dropped = DroppedRows::default();
        let required = Required {
            sprung: 1,
            unsprung,
        };
        if let Some(counter) = drop_reason(row, required, &mut dropped) {
            *counter += 1;
        }
        dropped
    }

    fn one(counter: fn(&mut DroppedRows) -> &mut usize) -> DroppedRows {
        let mut d = DroppedRows::default();
        *counter(&mut d) = 1;
        d
    }

    #[test]
    fn classifies_rows_by_the_first_missing_need() {
        let u = Some(2);
        assert_eq!(
            reason(&[None, None, None, None], u),
            one(|d| &mut d.all_values_missing)
        );
        assert_eq!(
            reason(&[None, Some(1.0), None, None], u),
            one(|d| &mut d.time_missing)
        );
        assert_eq!(
            reason(&[Some(0.0), None, None, None], u),
            one(|d| &mut d.only_time)
        );
        let no_sprung = [Some(0.0), Some(1.0), None, None];
        assert_eq!(reason(&no_sprung, u), one(|d| &mut d.sprung_missing));
    }

    #[test]
    fn keeps_rows_with_the_needed_values() {
        let kept = DroppedRows::default();
        assert_eq!(reason(&[Some(0.0), None, Some(1.0), None], None), kept);
        // Without the unsprung y the row stays, for the sprung track's sake.
        assert_eq!(reason(&[Some(0.0), None, Some(1.0), None], Some(2)), kept);
        assert_eq!(
            reason(&[Some(0.0), None, Some(1.0), Some(2.0)], Some(2)),
            kept
        );
    }
}
