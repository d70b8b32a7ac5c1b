//! Rejections of an upload.
//!
//! Every variant has a stable machine code ([`IngestError::code`]), a [`IngestErrorKind`]
//! that says what the uploader must change (the API maps it to a status) and, where it
//! applies, the 1-based line and
//! the 1-based field index ("column") in the decoded text. The `Display` text is meant
//! for the student and says what to change before uploading again.

use thiserror::Error;

/// The three kinds of refusal, by what the uploader has to change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IngestErrorKind {
    /// Binary, compressed or undecodable content: not a text export at all.
    NotText,
    /// Over a size, row or column limit.
    OverLimit,
    /// Text that is not a readable Tracker export (with the line and column at fault).
    Unreadable,
}

/// Why an upload could not be read as a Tracker export.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IngestError {
    /// Nothing but whitespace (or a byte-order mark) was uploaded.
    #[error(
        "The file is empty. Export the data from Tracker (File > Export > Data) and upload that file."
    )]
    EmptyFile,

    /// The upload is larger than [`Limits::max_bytes`](super::Limits).
    #[error(
        "The file has {size} bytes, more than the {max} bytes accepted. Export only the tracks and columns you need."
    )]
    TooLarge { size: usize, max: usize },

    /// Compressed, image, document or other non-text content.
    #[error(
        "This looks like {kind}, not a text export. Upload the .txt or .csv file written by Tracker's File > Export > Data."
    )]
    BinaryContent { kind: &'static str },

    /// A byte-order mark announced UTF-16 but the text is not valid UTF-16.
    #[error(
        "The file starts like {encoding} text but is damaged. Save it again as UTF-8 text, or export it again from Tracker."
    )]
    InvalidEncoding { encoding: &'static str },

    /// Numbers start right away, without the column-name row.
    #[error(
        "Line {line} holds numbers but no column names were found above it. Copy or export the data with its header lines (the row starting with `t`)."
    )]
    MissingHeader { line: usize },

    /// Headers were found but no usable data row.
    #[error(
        "No data rows were found{detail}. Mark the points in Tracker before exporting, and check that the file contains the table, not just its headers."
    )]
    NoDataRows { detail: String },

    /// Comma used both as the field delimiter and as the decimal separator.
    #[error(
        "Line {line}, column {column}: the comma is used both between values and inside numbers, so the values cannot be told apart. In Tracker choose Tab or Semicolon as the delimiter and export again."
    )]
    AmbiguousDelimiter { line: usize, column: usize },

    /// A cell of a required column is not a number.
    #[error(
        "Line {line}, column {column}: `{token}` is not a number (the whole file must use one decimal separator, `.` or `,`). Fix or delete that cell, or export again from Tracker."
    )]
    InvalidNumber {
        line: usize,
        column: usize,
        token: String,
    },

    /// `NaN`, `inf` or a number too large for a double.
    #[error(
        "Line {line}, column {column}: `{token}` is not a finite number. Leave missing values empty instead."
    )]
    NonFiniteValue {
        line: usize,
        column: usize,
        token: String,
    },

    /// A value whose magnitude (after conversion to SI) is implausible.
    #[error(
        "Line {line}, column {column}: the value {value} (in SI units) is implausibly large. Check the calibration and the units in the header."
    )]
    ValueOutOfRange {
        line: usize,
        column: usize,
        value: f64,
    },

    /// The time column does not grow from one row to the next (every row with a time
    /// counts, including rows dropped for other reasons).
    #[error(
        "Line {line}: time {current} s does not come after the previous time {previous} s. Upload the rows in frame order without duplicates."
    )]
    TimeNotIncreasing {
        line: usize,
        previous: f64,
        current: f64,
    },

    /// Fewer usable rows than [`MIN_ROWS`](super::MIN_ROWS).
    #[error(
        "Only {found} usable data rows were found; at least {min} are needed. Mark more frames of the motion in Tracker."
    )]
    TooFewRows { found: usize, min: usize },

    /// More data rows than [`Limits::max_rows`](super::Limits).
    #[error(
        "Line {line}: the file has more than {max} data rows. Shorten the clip or export fewer frames."
    )]
    TooManyRows { line: usize, max: usize },

    /// More columns than [`Limits::max_columns`](super::Limits).
    #[error(
        "Line {line}: more than {max} columns. Export only the columns you need (t and y are enough)."
    )]
    TooManyColumns { line: usize, max: usize },

    /// A data row has a value to the right of the last named column.
    #[error(
        "Line {line}, column {column}: this row has more values than there are column names. Check the header row or export again from Tracker."
    )]
    TooManyFields { line: usize, column: usize },

    /// The column-name row does not start with the time column.
    #[error(
        "Line {line}: the column-name row must start with the time column `t`. Export again from Tracker with the time column included."
    )]
    MissingTimeColumn { line: usize },

    /// The chosen track has no vertical position column `y`.
    #[error(
        "Line {line}: track `{track}` has no `y` column (vertical position). Include y when exporting."
    )]
    MissingPositionColumn { line: usize, track: String },

    /// A track requested by name does not exist in the file.
    #[error("There is no track named `{requested}` in the file. Tracks found: {}.", available.join(", "))]
    UnknownTrack {
        requested: String,
        available: Vec<String>,
    },

    /// Several tracks and no way to tell which is the sprung mass.
    #[error("The file has several tracks ({}) and none is recognisably the sprung mass. Choose the track, or rename it in Tracker to `sprung` (and the wheel to `unsprung`).", available.join(", "))]
    AmbiguousTracks { available: Vec<String> },

    /// A unit in a header that cannot be converted for that column.
    #[error(
        "Line {line}, column {column}: the unit `{unit}` cannot be used for this column. Use m, cm or mm for lengths and s or ms for time."
    )]
    UnsupportedUnit {
        line: usize,
        column: usize,
        unit: String,
    },

    /// The options (e.g. a frame rate typed in the upload form) are unusable.
    #[error("The upload settings are invalid: {reason}.")]
    InvalidOptions { reason: &'static str },
}

impl IngestError {
    /// Stable machine-readable code, e.g. `"ambiguous_delimiter"`.
    pub fn code(&self) -> &'static str {
        match self {
            Self::EmptyFile => "empty_file",
            Self::TooLarge { .. } => "too_large",
            Self::BinaryContent { .. } => "binary_content",
            Self::InvalidEncoding { .. } => "invalid_encoding",
            Self::MissingHeader { .. } => "missing_header",
            Self::NoDataRows { .. } => "no_data_rows",
            Self::AmbiguousDelimiter { .. } => "ambiguous_delimiter",
            Self::InvalidNumber { .. } => "invalid_number",
            Self::NonFiniteValue { .. } => "non_finite_value",
            Self::ValueOutOfRange { .. } => "value_out_of_range",
            Self::TimeNotIncreasing { .. } => "time_not_increasing",
            Self::TooFewRows { .. } => "too_few_rows",
            Self::TooManyRows { .. } => "too_many_rows",
            Self::TooManyColumns { .. } => "too_many_columns",
            Self::TooManyFields { .. } => "too_many_fields",
            Self::MissingTimeColumn { .. } => "missing_time_column",
            Self::MissingPositionColumn { .. } => "missing_position_column",
            Self::UnknownTrack { .. } => "unknown_track",
            Self::AmbiguousTracks { .. } => "ambiguous_tracks",
            Self::UnsupportedUnit { .. } => "unsupported_unit",
            Self::InvalidOptions { .. } => "invalid_options",
        }
    }

    /// What kind of refusal this is: content that is not text, an exceeded limit, or a
    /// text the parser cannot read as a Tracker export.
    #[must_use]
    pub fn kind(&self) -> IngestErrorKind {
        match self {
            Self::BinaryContent { .. } | Self::InvalidEncoding { .. } => IngestErrorKind::NotText,
            Self::TooLarge { .. } | Self::TooManyRows { .. } | Self::TooManyColumns { .. } => {
                IngestErrorKind::OverLimit
            }
            _ => IngestErrorKind::Unreadable,
        }
    }

    /// 1-based line of the decoded text the error refers to, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::MissingHeader { line }
            | Self::AmbiguousDelimiter { line, .. }
            | Self::InvalidNumber { line, .. }
            | Self::NonFiniteValue { line, .. }
            | Self::ValueOutOfRange { line, .. }
            | Self::TimeNotIncreasing { line, .. }
            | Self::TooManyRows { line, .. }
            | Self::TooManyColumns { line, .. }
            | Self::TooManyFields { line, .. }
            | Self::MissingTimeColumn { line }
            | Self::MissingPositionColumn { line, .. }
            | Self::UnsupportedUnit { line, .. } => Some(*line),
            _ => None,
        }
    }

    /// 1-based field index within the line, if the error concerns one cell.
    pub fn column(&self) -> Option<usize> {
        match self {
            Self::AmbiguousDelimiter { column, .. }
            | Self::InvalidNumber { column, .. }
            | Self::NonFiniteValue { column, .. }
            | Self::ValueOutOfRange { column, .. }
            | Self::TooManyFields { column, .. }
            | Self::UnsupportedUnit { column, .. } => Some(*column),
            Self::TimeNotIncreasing { .. } | Self::MissingTimeColumn { .. } => Some(1),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_follow_the_error_family() {
        let kind = |e: IngestError| e.kind();
        assert_eq!(
            kind(IngestError::BinaryContent {
                kind: "a PNG image"
            }),
            IngestErrorKind::NotText
        );
        assert_eq!(
            kind(IngestError::TooLarge { size: 2, max: 1 }),
            IngestErrorKind::OverLimit
        );
        assert_eq!(
            kind(IngestError::TooManyRows { line: 3, max: 1 }),
            IngestErrorKind::OverLimit
        );
        assert_eq!(kind(IngestError::EmptyFile), IngestErrorKind::Unreadable);
        assert_eq!(
            kind(IngestError::InvalidOptions { reason: "x" }),
            IngestErrorKind::Unreadable
        );
    }

    #[test]
    fn time_errors_point_at_the_first_field() {
        let e = IngestError::TimeNotIncreasing {
            line: 7,
            previous: 0.1,
            current: 0.1,
        };
        assert_eq!((e.line(), e.column()), (Some(7), Some(1)));
    }

    #[test]
    fn track_list_is_part_of_the_message() {
        let e = IngestError::UnknownTrack {
            requested: "roda".into(),
            available: vec!["mass A".into(), "mass B".into()],
        };
        let text = e.to_string();
        assert!(
            text.contains("`roda`") && text.contains("mass A, mass B"),
            "{text}"
        );
    }
}
