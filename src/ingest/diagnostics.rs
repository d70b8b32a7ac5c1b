//! Provenance of a parsed upload: what kind of export it was, how it was read, what was
//! dropped or recomputed. Serialises with snake_case field names for the API.

use serde::Serialize;

use super::decode::TextEncoding;
use super::delimiter::Delimiter;
use super::lines::LineEnding;
use super::number::DecimalSeparator;
use super::plausible::ImplausibleUnit;
use super::units::Conversion;

/// Which of Tracker's text layouts the file has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// File > Export > Data of Tracker 6.x: name row starting with a delimiter.
    #[serde(rename = "export_6x")]
    Export6x,
    /// The same with several tracks, announced by a `#multi:` line.
    #[serde(rename = "export_6x_multi")]
    Export6xMulti,
    /// Datatable copy: a tab and the track name (spaces as `_`), no trailing delimiter.
    TableCopy,
    /// Tracker ≤ 6.0.7: the bare track name (`mass_A`) on the first line.
    Legacy,
    /// Only the column-name row, no track name.
    BareColumns,
}

/// How the time column was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Plain notation in the time column (Tracker's default "formatted" export, `0.000`).
    Formatted,
    /// Scientific notation in the time column (`1.666667E-2`, full precision or copy).
    Full,
}

/// One track and the (normalised) names of its columns, in file order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackColumns {
    pub name: String,
    pub columns: Vec<String>,
}

/// Unit handling of one column.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnUnit {
    /// Track the column belongs to; `None` for the shared time column.
    pub track: Option<String>,
    pub column: String,
    /// The header cell as written.
    pub header: String,
    #[serde(flatten)]
    pub conversion: Conversion,
}

/// Data rows that were read but not kept, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct DroppedRows {
    /// Every cell empty (a line of delimiters only); not counted as a frame.
    pub all_values_missing: usize,
    /// A time but no other value (a frame without marks).
    pub only_time: usize,
    /// Values present but the time cell is empty.
    pub time_missing: usize,
    /// The sprung track's `y` is empty.
    pub sprung_missing: usize,
}

impl DroppedRows {
    pub fn total(&self) -> usize {
        self.all_values_missing + self.only_time + self.time_missing + self.sprung_missing
    }
}

/// Kept rows where the unsprung track has no `y`: the sprung track keeps them, and the
/// unsprung channel has a gap (NaN) there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct UnsprungGaps {
    /// Kept rows without the unsprung `y`.
    pub rows: usize,
    /// Runs of consecutive such rows.
    pub gaps: usize,
}

/// How the returned times were rebuilt, when they were.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum TimeRecompute {
    /// From the caller's frame rate: `t = (row − first kept row) / fps`.
    FpsOption { fps: f64 },
    /// Rounded (1 ms) but uniform times that a standard video rate (60, 59.94, 30,
    /// 120, 240 fps) reproduces within 1 ms: `t = (n0 + n) / fps`, with `n0` the frame
    /// nearest to the first time.
    SnappedRate { fps: f64 },
    /// Rounded but uniform times at a non-standard rate: `t = t0 + n · span / frames`.
    UniformSpan { frame_interval_s: f64 },
}

/// Everything worth knowing about how the upload was read.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostics {
    pub variant: Variant,
    pub encoding: TextEncoding,
    pub line_ending: LineEnding,
    pub delimiter: Delimiter,
    pub decimal_separator: DecimalSeparator,
    pub precision: Precision,
    /// Every track found, with its columns.
    pub tracks: Vec<TrackColumns>,
    pub sprung_track: String,
    pub unsprung_track: Option<String>,
    /// Non-blank lines below the headers.
    pub rows_read: usize,
    /// Rows returned.
    pub rows_kept: usize,
    pub rows_dropped: DroppedRows,
    /// Where the unsprung track is missing from kept rows (zero without that track).
    pub unsprung_gaps: UnsprungGaps,
    /// Empty lines, ignored and not counted as rows or frames.
    pub blank_lines: usize,
    /// Median time step per frame in the file's time column (s).
    pub frame_interval_s: f64,
    /// Largest difference between a time step and the median step (s).
    pub frame_interval_max_deviation_s: f64,
    /// Whether that deviation is within 1 ms (rounded times) or 1 % of the median.
    pub frame_interval_uniform: bool,
    /// Whether every time in the file is a whole number of milliseconds.
    pub time_rounded_to_ms: bool,
    pub time_recomputed: bool,
    pub time_recompute: Option<TimeRecompute>,
    /// Unit found and conversion applied, per column (time first).
    pub units: Vec<ColumnUnit>,
    /// Used position columns whose values do not fit the bench in the unit assumed.
    pub implausible_units: Vec<ImplausibleUnit>,
    pub warnings: Vec<String>,
}
