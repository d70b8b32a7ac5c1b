//! The Tracker parser, `parse_tracker` (what every upload goes through), and `read_track`
//! (the same reader with the samples CSV beside it), under arbitrary bytes, token soup,
//! mutated exports built from the shipped fixtures, and byte flips of those fixtures.
//!
//! Every outcome is checked: a refusal names a line (and field) inside the file; an
//! accepted track has finite values, strictly increasing times, and one value per row in
//! every column. Two targets bound the time: an input repeated 64 times must not cost
//! much more than 32 times the input repeated twice, and a generated export scaled up
//! 32-fold along one of its dimensions (rows, delimiter length, cell length, padding, blank lines, comment
//! lines, track names, columns) must cost about the same per byte. The bytes allocated
//! are bounded by the input's size, for all of these inputs.

use super::support::{config, fastest, linear};
use crate::alloc::allocated_by;
use proptest::prelude::*;
use proptest::sample::Index;
use quartercar::ingest::{
    IngestError, LengthUnit, Limits, MAX_ABS_VALUE, MIN_ROWS, ParseOptions, ParsedTrack,
    TrackSelection, parse_tracker, read_track,
};
use std::time::Duration;

/// The shipped fixtures, each a real export of one Tracker variant.
const FIXTURES: &[&[u8]] = &[
    include_bytes!("../../fixtures/tracker/ambiguous_comma_comma.csv"),
    include_bytes!("../../fixtures/tracker/export_multi_comma.csv"),
    include_bytes!("../../fixtures/tracker/export_space.txt"),
    include_bytes!("../../fixtures/tracker/export_two_tracks_unsprung_gaps.txt"),
    include_bytes!("../../fixtures/tracker/legacy_aligned_spaces.txt"),
    include_bytes!("../../fixtures/tracker/legacy_tex_cr.txt"),
    include_bytes!("../../fixtures/tracker/sample_tracker_comma_decimal.csv"),
    include_bytes!("../../fixtures/tracker/sample_tracker_tab.txt"),
    include_bytes!("../../fixtures/tracker/table_copy_comma_decimal.txt"),
    include_bytes!("../../fixtures/tracker/table_copy_no_name.txt"),
];

// ---------------------------------------------------------------------------------------
// The checks of every outcome.

/// The length (in bytes, or UTF-16 code units after a UTF-16 byte-order mark) of each line
/// of the decoded text, split as the parser splits it: at CRLF, LF or a bare CR.
fn line_lengths(bytes: &[u8]) -> Vec<usize> {
    let units: Vec<u32> = if let Some(rest) = bytes.strip_prefix(b"\xff\xfe") {
        rest.chunks_exact(2)
            .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
            .collect()
    } else if let Some(rest) = bytes.strip_prefix(b"\xfe\xff") {
        rest.chunks_exact(2)
            .map(|c| u32::from(u16::from_be_bytes([c[0], c[1]])))
            .collect()
    } else {
        let rest = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
        rest.iter().map(|&b| u32::from(b)).collect()
    };
    let (cr, lf) = (u32::from(b'\r'), u32::from(b'\n'));
    let mut lengths = Vec::new();
    let (mut i, mut start) = (0, 0);
    while i < units.len() {
        if units[i] == cr || units[i] == lf {
            lengths.push(i - start);
            i += if units[i] == cr && units.get(i + 1) == Some(&lf) {
                2
            } else {
                1
            };
            start = i;
        } else {
            i += 1;
        }
    }
    if start < units.len() {
        lengths.push(units.len() - start);
    }
    lengths
}

/// A refusal names a line of the file and a field that line can have.
fn check_error(bytes: &[u8], e: &IngestError) {
    assert!(!e.code().is_empty() && !e.to_string().is_empty());
    let lines = line_lengths(bytes);
    if let Some(line) = e.line() {
        assert!(
            (1..=lines.len()).contains(&line),
            "{}: line {line} of a file of {} lines",
            e.code(),
            lines.len()
        );
        if let Some(column) = e.column() {
            let fields = lines[line - 1] + 1;
            assert!(
                (1..=fields).contains(&column),
                "{}: field {column} of line {line}, which has at most {fields} fields",
                e.code()
            );
        }
    } else {
        assert_eq!(e.column(), None, "{}: a column without a line", e.code());
    }
}

/// An accepted track is finite, increasing in time, and rectangular.
fn check_track(bytes: &[u8], opts: &ParseOptions, p: &ParsedTrack) {
    let n = p.t.len();
    let finite = |v: f64| v.is_finite() && v.abs() <= MAX_ABS_VALUE;
    assert!(n >= MIN_ROWS, "{n} rows accepted");
    assert!(p.t.iter().all(|t| t.is_finite()), "t not finite: {:?}", p.t);
    assert!(
        p.t.windows(2).all(|w| w[0] < w[1]),
        "t not increasing: {:?}",
        p.t
    );
    assert_eq!(p.z_s.len(), n);
    assert!(p.z_s.iter().all(|&z| finite(z)), "z_s: {:?}", p.z_s);
    if let Some(z_u) = &p.z_u {
        assert_eq!(z_u.len(), n);
        assert!(z_u.iter().all(|&z| z.is_nan() || finite(z)), "z_u: {z_u:?}");
    }
    for c in &p.columns {
        assert_eq!(c.values.len(), n, "column {} of {}", c.name, c.track);
        assert!(c.values.iter().flatten().all(|&v| finite(v)), "{c:?}");
    }
    assert!(
        p.columns.len() < opts.limits.max_columns,
        "time and {} columns",
        p.columns.len()
    );
    let d = &p.diagnostics;
    assert_eq!(d.rows_kept, n);
    assert_eq!(d.rows_read, n + d.rows_dropped.total());
    assert!(d.rows_read <= line_lengths(bytes).len());
    assert!(d.rows_read <= opts.limits.max_rows);
    assert!(d.frame_interval_s.is_finite() && d.frame_interval_s > 0.0);
    assert!(
        d.frame_interval_max_deviation_s.is_finite() && d.frame_interval_max_deviation_s >= 0.0
    );
    assert!(d.tracks.iter().any(|t| t.name == d.sprung_track));
    assert_eq!(p.z_u.is_some(), d.unsprung_track.is_some());
    if opts.fps.is_some() {
        assert_eq!(p.t[0], 0.0, "the fps option starts the clock at 0");
    }
    serde_json::to_string(d).expect("diagnostics serialise");
}

/// Parses `bytes` and checks the outcome, whatever it is.
fn parse_checked(bytes: &[u8], opts: &ParseOptions) {
    match parse_tracker(bytes, opts) {
        Ok(p) => check_track(bytes, opts, &p),
        Err(e) => check_error(bytes, &e),
    }
}

/// The same for `read_track`: a samples CSV or a Tracker export.
fn read_checked(bytes: &[u8], opts: &ParseOptions) {
    match read_track(bytes, opts) {
        Ok(track) => {
            let n = track.t.len();
            assert!(track.t.iter().all(|t| t.is_finite()));
            assert!(track.t.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(track.z_s.len(), n);
            assert!(track.z_s.iter().all(|z| z.is_finite()));
            if let Some(z_u) = &track.z_u {
                assert_eq!(z_u.len(), n);
                assert!(z_u.iter().all(|z| z.is_nan() || z.is_finite()));
            }
            assert!(n <= opts.limits.max_rows);
        }
        // `str::lines` splits only at LF; a samples CSV's errors count lines so.
        Err(e) => {
            if let Some(line) = e.line() {
                let lf_lines = bytes.split(|&b| b == b'\n').count();
                let lines = lf_lines.max(line_lengths(bytes).len());
                assert!((1..=lines).contains(&line), "{}: line {line}", e.code());
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Strategies.

/// Options a caller may pass: mostly the defaults, sometimes tight limits, a unit, a
/// frame rate (valid or not) and track names.
fn options() -> impl Strategy<Value = ParseOptions> {
    let limits = prop_oneof![
        4 => Just(Limits::default()),
        1 => (1usize..8192, 1usize..64, 1usize..8).prop_map(|(max_bytes, max_rows, max_columns)| {
            Limits { max_bytes, max_rows, max_columns }
        }),
    ];
    let unit = prop::sample::select(vec![LengthUnit::M, LengthUnit::Cm, LengthUnit::Mm]);
    let fps = prop_oneof![
        6 => Just(None),
        1 => prop::sample::select(vec![
            60.0, 30.0, 240.0, 1e5, 1e5 + 1.0, 1e-300, 0.0, -60.0, f64::NAN, f64::INFINITY,
        ])
        .prop_map(Some),
    ];
    let name = prop::option::weighted(
        0.15,
        prop::sample::select(vec![
            "sprung", "unsprung", "mass A", "massa A", "mass_A", "MASS B", "track 1", "track 2",
            "roda", "", " ",
        ])
        .prop_map(str::to_owned),
    );
    (limits, unit, any::<bool>(), fps, name.clone(), name).prop_map(
        |(limits, default_length_unit, length_unit_stated, fps, sprung, unsprung)| ParseOptions {
            limits,
            default_length_unit,
            length_unit_stated,
            fps,
            tracks: TrackSelection { sprung, unsprung },
        },
    )
}

/// Bytes of a Tracker export and of everything near one.
const ALPHABET: &[u8] =
    b"0123456789.,;\t \r\n-+eEtyx#()[]ms_{}A\xff\xfe\xef\xbb\xbf\xc3\xa7\x00\x0c\x01";

/// The pieces of an export, to be strung together at random.
const TOKENS: &[&str] = &[
    "t",
    "time",
    "Time",
    "y",
    "x",
    "vy",
    "v_{y}",
    "y (cm)",
    "y [mm]",
    "t (ms)",
    "t[s]",
    "y (kg)",
    "θ",
    "mass A",
    "massa_A",
    "sprung",
    "unsprung",
    "roda",
    "#multi:",
    "#",
    "\t",
    ",",
    ";",
    " ",
    "   ",
    "::",
    "\n",
    "\r\n",
    "\r",
    "0",
    "0.017",
    "0,017",
    "-1.5E-2",
    "9.957E-2",
    "1e400",
    "NaN",
    "-inf",
    "∞",
    "-0",
    "999999999999",
    "1e6",
    "1000001",
    "0.000000000E0",
    "1.666666667E-2",
    "abc",
    "\u{feff}",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    "000",
    "957E-2",
];

fn arbitrary_bytes() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..512),
        prop::collection::vec(prop::sample::select(ALPHABET), 0..1024),
    ]
}

fn token_soup() -> impl Strategy<Value = Vec<u8>> {
    (
        prop::option::of(prop::sample::select(vec![
            "t\ty\n",
            "\tmass A\t\nt\tx\ty\n",
            "t,y\n",
            "t;y;vy\n",
            "t  y\n",
            "#multi:\n,sprung,,unsprung,\nt,x,y,x,y\n",
        ])),
        prop::collection::vec(prop::sample::select(TOKENS), 0..300),
    )
        .prop_map(|(header, tokens)| {
            let mut text = header.unwrap_or_default().to_string();
            text.extend(tokens);
            text.into_bytes()
        })
}

/// A change to an export, seen as lines.
#[derive(Debug, Clone)]
enum Edit {
    /// Cut a line short.
    Truncate(Index, Index),
    Delete(Index),
    Duplicate(Index),
    /// Exchange two lines (data rows out of time order, headers out of place).
    Swap(Index, Index),
    /// Replace one delimiter by another everywhere, or in one line.
    Delimiter(Option<Index>, &'static str, &'static str),
    /// Decimal points to commas, everywhere or in one line.
    DecimalComma(Option<Index>),
    /// Replace a field of a line.
    Cell(Index, Index, String),
    /// Append a long run to a line.
    Long(Index, &'static str, usize),
    /// Add columns to every line.
    Columns(usize),
    /// Insert a blank or whitespace line.
    Blank(Index, &'static str),
    /// Insert a line of tokens.
    Insert(Index, String),
}

/// How the lines are written back out.
#[derive(Debug, Clone, Copy)]
enum Encoding {
    Keep,
    Utf8Bom,
    Utf16Le,
    Utf16Be,
    /// A UTF-16 byte-order mark on text that is not UTF-16.
    FalseBom,
    /// Windows-1252 bytes (a degree sign in a header).
    Latin,
}

#[derive(Debug, Clone)]
struct Mutant {
    fixture: usize,
    edits: Vec<Edit>,
    eol: Option<&'static str>,
    encoding: Encoding,
}

/// Cell values at and beyond the number grammar and the limits.
const CELLS: &[&str] = &[
    "",
    " ",
    "1e308",
    "-1e308",
    "1.8e308",
    "1e400",
    "NaN",
    "-inf",
    "∞",
    "-0",
    "0",
    "5e-324",
    "1e-320",
    "1000000",
    "1000001",
    "-999999.9",
    "123456789012345678901234567890",
    "0,5",
    "0.5.5",
    "1e",
    "E5",
    "0x10",
    "+1",
    "--1",
    "1 000",
    "abc",
    "١٢",
    "0.017",
    "000",
    "957E-2",
    "1e-5",
];

fn edit() -> impl Strategy<Value = Edit> {
    let delimiter = prop::sample::select(vec!["\t", ",", ";", " ", "  ", "|", "::", ""]);
    let cell = prop_oneof![
        4 => prop::sample::select(CELLS).prop_map(str::to_owned),
        1 => (1usize..100).prop_map(|n| "7".repeat(n)),
        1 => (1usize..100).prop_map(|n| format!("0.{}", "1".repeat(n))),
    ];
    let run = prop::sample::select(vec!["x", "0", "\t", " ", ",", ";", "9.9", "é"]);
    prop_oneof![
        1 => (any::<Index>(), any::<Index>()).prop_map(|(l, at)| Edit::Truncate(l, at)),
        1 => any::<Index>().prop_map(Edit::Delete),
        1 => any::<Index>().prop_map(Edit::Duplicate),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Edit::Swap(a, b)),
        1 => (prop::option::of(any::<Index>()), delimiter.clone(), delimiter)
            .prop_map(|(l, a, b)| Edit::Delimiter(l, a, b)),
        1 => prop::option::of(any::<Index>()).prop_map(Edit::DecimalComma),
        3 => (any::<Index>(), any::<Index>(), cell).prop_map(|(l, f, c)| Edit::Cell(l, f, c)),
        1 => (any::<Index>(), run, prop_oneof![1usize..100, 1000usize..20_000])
            .prop_map(|(l, r, n)| Edit::Long(l, r, n)),
        1 => prop_oneof![1usize..8, 60usize..70].prop_map(Edit::Columns),
        1 => (any::<Index>(), prop::sample::select(vec!["", " ", "\t", "\t\t", ",,", ";", "#c"]))
            .prop_map(|(l, b)| Edit::Blank(l, b)),
        1 => (any::<Index>(), prop::collection::vec(prop::sample::select(TOKENS), 0..12))
            .prop_map(|(l, t)| Edit::Insert(l, t.concat().replace(['\n', '\r'], ""))),
    ]
}

fn mutant() -> impl Strategy<Value = Mutant> {
    let eol = prop::option::weighted(0.2, prop::sample::select(vec!["\n", "\r\n", "\r"]));
    let encoding = prop_oneof![
        6 => Just(Encoding::Keep),
        1 => Just(Encoding::Utf8Bom),
        1 => Just(Encoding::Utf16Le),
        1 => Just(Encoding::Utf16Be),
        1 => Just(Encoding::FalseBom),
        1 => Just(Encoding::Latin),
    ];
    (
        0..FIXTURES.len(),
        prop::collection::vec(edit(), 1..6),
        eol,
        encoding,
    )
        .prop_map(|(fixture, edits, eol, encoding)| Mutant {
            fixture,
            edits,
            eol,
            encoding,
        })
}

/// The lines of a fixture and its line terminator.
fn lines_of(bytes: &[u8]) -> (Vec<String>, &'static str) {
    let text = std::str::from_utf8(bytes).expect("fixtures are UTF-8");
    let eol = if text.contains("\r\n") {
        "\r\n"
    } else if text.contains('\n') {
        "\n"
    } else {
        "\r"
    };
    let lines = text.split(eol).map(str::to_owned).collect::<Vec<_>>();
    (lines, eol)
}

/// The delimiter a line most likely uses.
fn delimiter_of(line: &str) -> &'static str {
    ["\t", ";", ","]
        .into_iter()
        .find(|d| line.contains(d))
        .unwrap_or(" ")
}

/// The byte offset of the character boundary nearest below `at` of `s`.
fn floor_boundary(s: &str, at: usize) -> usize {
    (0..=at.min(s.len()))
        .rev()
        .find(|&i| s.is_char_boundary(i))
        .unwrap_or(0)
}

fn apply(lines: &mut Vec<String>, edit: &Edit) {
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    match edit {
        Edit::Truncate(l, at) => {
            let line = &mut lines[l.index(n)];
            let cut = floor_boundary(line, at.index(line.len() + 1));
            line.truncate(cut);
        }
        Edit::Delete(l) => {
            lines.remove(l.index(n));
        }
        Edit::Duplicate(l) => {
            let i = l.index(n);
            lines.insert(i, lines[i].clone());
        }
        Edit::Swap(a, b) => lines.swap(a.index(n), b.index(n)),
        Edit::Delimiter(l, from, to) => {
            if !from.is_empty() {
                match l {
                    Some(l) => {
                        let i = l.index(n);
                        lines[i] = lines[i].replace(from, to);
                    }
                    None => lines.iter_mut().for_each(|s| *s = s.replace(from, to)),
                }
            }
        }
        Edit::DecimalComma(l) => match l {
            Some(l) => {
                let i = l.index(n);
                lines[i] = lines[i].replace('.', ",");
            }
            None => lines.iter_mut().for_each(|s| *s = s.replace('.', ",")),
        },
        Edit::Cell(l, f, cell) => {
            let i = l.index(n);
            let d = delimiter_of(&lines[i]);
            let mut fields: Vec<String> = lines[i].split(d).map(str::to_owned).collect();
            let j = f.index(fields.len());
            fields[j] = cell.clone();
            lines[i] = fields.join(d);
        }
        Edit::Long(l, run, count) => lines[l.index(n)].push_str(&run.repeat(*count)),
        Edit::Columns(count) => {
            for (k, line) in lines.iter_mut().enumerate() {
                let d = delimiter_of(line);
                for c in 0..*count {
                    line.push_str(d);
                    line.push_str(&if k < 3 {
                        format!("c{c}")
                    } else {
                        format!("{c}.5")
                    });
                }
            }
        }
        Edit::Blank(l, text) => lines.insert(l.index(n + 1), (*text).to_owned()),
        Edit::Insert(l, text) => lines.insert(l.index(n + 1), text.clone()),
    }
}

fn render(m: &Mutant) -> Vec<u8> {
    let (mut lines, eol) = lines_of(FIXTURES[m.fixture]);
    for e in &m.edits {
        apply(&mut lines, e);
    }
    let text = lines.join(m.eol.unwrap_or(eol));
    match m.encoding {
        Encoding::Keep => text.into_bytes(),
        Encoding::Utf8Bom => [&b"\xef\xbb\xbf"[..], text.as_bytes()].concat(),
        Encoding::Utf16Le => [0xff, 0xfe]
            .into_iter()
            .chain(text.encode_utf16().flat_map(u16::to_le_bytes))
            .collect(),
        Encoding::Utf16Be => [0xfe, 0xff]
            .into_iter()
            .chain(text.encode_utf16().flat_map(u16::to_be_bytes))
            .collect(),
        Encoding::FalseBom => [&b"\xff\xfe"[..], text.as_bytes()].concat(),
        Encoding::Latin => {
            // A degree sign after the first `y`, as one Windows-1252 byte.
            let mut bytes = text.into_bytes();
            let at = bytes.iter().position(|&b| b == b'y').map_or(0, |p| p + 1);
            bytes.insert(at, 0xb0);
            bytes
        }
    }
}

/// A fixture with bytes overwritten, inserted or removed at random places.
fn flipped() -> impl Strategy<Value = Vec<u8>> {
    (
        0..FIXTURES.len(),
        prop::collection::vec((any::<Index>(), any::<u8>(), 0u8..3), 1..12),
    )
        .prop_map(|(f, flips)| {
            let mut bytes = FIXTURES[f].to_vec();
            for (at, byte, how) in flips {
                let i = at.index(bytes.len() + 1);
                match how {
                    0 if i < bytes.len() => bytes[i] = byte,
                    1 if i < bytes.len() => {
                        bytes.remove(i);
                    }
                    _ => bytes.insert(i, byte),
                }
            }
            bytes
        })
}

/// Any of the inputs above.
fn any_input() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        arbitrary_bytes(),
        token_soup(),
        mutant().prop_map(|m| render(&m)),
        flipped(),
    ]
}

// ---------------------------------------------------------------------------------------
// Scaled exports: one dimension of a generated export grows with the scale.

/// What grows with the scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dimension {
    Rows,
    /// The custom delimiter's length, and the rows.
    DelimiterLength,
    /// A text cell's length, and the rows.
    CellLength,
    /// Trailing padding of every row, and the rows.
    Padding,
    /// Blank lines after every row, and the rows.
    BlankLines,
    /// Comment lines above the headers, and the rows.
    Comments,
    /// Track names in the name row (one letter each, 256 more per unit of scale).
    TrackNames,
    /// Named columns (up to the limit), and the rows.
    Columns,
}

const DIMENSIONS: [Dimension; 8] = [
    Dimension::Rows,
    Dimension::DelimiterLength,
    Dimension::CellLength,
    Dimension::Padding,
    Dimension::BlankLines,
    Dimension::Comments,
    Dimension::TrackNames,
    Dimension::Columns,
];

/// The shape of a data row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Row {
    /// Every column has a value.
    Full,
    /// Only the time, without delimiters.
    TimeOnly,
    /// The time and empty cells (an unmarked frame).
    Unmarked,
    /// A text cell in a column that is not required.
    Text,
    /// Whitespace only.
    Spaces,
}

#[derive(Debug, Clone)]
struct Recipe {
    /// `None` for runs of spaces that align the columns.
    delimiter: Option<&'static str>,
    /// How many times a custom (multi-character) delimiter repeats its text.
    repeat: usize,
    comma_decimal: bool,
    name_row: bool,
    columns: usize,
    rows: usize,
    shapes: Vec<Row>,
    jitter: bool,
}

fn recipe() -> impl Strategy<Value = Recipe> {
    let delimiter = prop_oneof![
        2 => prop::sample::select(vec!["\t", ";", ",", " "]).prop_map(Some),
        1 => Just(None),
        3 => prop::sample::select(vec!["::", " | ", "||", "->", "\t;", "<>"]).prop_map(Some),
    ];
    let shape = prop_oneof![
        2 => Just(Row::Full),
        3 => Just(Row::TimeOnly),
        1 => Just(Row::Unmarked),
        1 => Just(Row::Text),
        1 => Just(Row::Spaces),
    ];
    (
        (delimiter, 1usize..=1024),
        any::<bool>(),
        any::<bool>(),
        1usize..5,
        8usize..24,
        prop::collection::vec(shape, 1..3),
        any::<bool>(),
    )
        .prop_map(
            |((delimiter, repeat), comma_decimal, name_row, columns, rows, shapes, jitter)| {
                Recipe {
                    delimiter,
                    repeat,
                    comma_decimal: comma_decimal && delimiter != Some(","),
                    name_row,
                    columns,
                    rows,
                    shapes,
                    jitter,
                }
            },
        )
}

fn scaled(r: &Recipe, along: Dimension, scale: usize) -> Vec<u8> {
    let grow = |d: Dimension| if d == along { scale } else { 1 };
    let d = match r.delimiter {
        Some(d) if d.len() > 1 => d.repeat(r.repeat * grow(Dimension::DelimiterLength)),
        Some(d) => d.to_string(),
        None => "    ".to_string(),
    };
    let columns = (r.columns * grow(Dimension::Columns)).min(60);
    let names = ["y", "x", "vy", "ay", "θ"];
    let header: Vec<String> = (0..columns)
        .map(|c| match c {
            0 => "y".to_string(),
            c if c < names.len() => names[c].to_string(),
            c => format!("q{c}"),
        })
        .collect();
    let mut text = String::new();
    for c in 0..4 * grow(Dimension::Comments) - 3 {
        text.push_str(if c == 0 { "#multi:\n" } else { "# a comment\n" });
    }
    if r.name_row || along == Dimension::TrackNames {
        let tracks = 256 * grow(Dimension::TrackNames) - 255;
        let names: Vec<String> = (0..tracks)
            .map(|k| {
                if k == 0 {
                    "mass A".to_string()
                } else {
                    ["n", "m", "k"][k % 3].to_string()
                }
            })
            .collect();
        text.push_str(&d);
        text.push_str(&names.join(&d));
        text.push('\n');
    }
    text.push('t');
    for h in &header {
        text.push_str(&d);
        text.push_str(h);
    }
    text.push('\n');
    let number = |v: f64, decimals: usize| {
        let s = format!("{v:.decimals$}");
        if r.comma_decimal {
            s.replace('.', ",")
        } else {
            s
        }
    };
    let pad = " ".repeat(4 * grow(Dimension::Padding) - 4);
    let long = "w".repeat(8 * grow(Dimension::CellLength));
    let rows = r.rows
        * if along == Dimension::TrackNames {
            1
        } else {
            scale
        };
    for i in 0..rows {
        let t = i as f64 / 60.0 + if r.jitter && i % 3 == 1 { 0.002 } else { 0.0 };
        let cells: Vec<String> = match r.shapes[i % r.shapes.len()] {
            Row::Full => (0..columns)
                .map(|c| number(0.5 - 0.001 * (i % 97) as f64 + c as f64, 3))
                .collect(),
            Row::TimeOnly => Vec::new(),
            Row::Unmarked => vec![String::new(); columns],
            Row::Text => (0..columns)
                .map(|c| if c == 0 { number(0.4, 3) } else { long.clone() })
                .collect(),
            Row::Spaces => {
                text.push_str("   \n");
                continue;
            }
        };
        text.push_str(&number(t, 3));
        for c in &cells {
            text.push_str(&d);
            text.push_str(c);
        }
        text.push_str(&pad);
        text.push('\n');
        for _ in 0..grow(Dimension::BlankLines) - 1 {
            text.push('\n');
        }
    }
    text.into_bytes()
}

// ---------------------------------------------------------------------------------------
// The targets.

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn arbitrary_bytes_are_read_or_refused_with_a_line_inside_the_file(
        bytes in arbitrary_bytes(), opts in options(),
    ) {
        parse_checked(&bytes, &opts);
        read_checked(&bytes, &opts);
    }

    #[test]
    fn token_soup_is_read_or_refused_with_a_line_inside_the_file(
        bytes in token_soup(), opts in options(),
    ) {
        parse_checked(&bytes, &opts);
        read_checked(&bytes, &opts);
    }

    #[test]
    fn mutated_exports_are_read_or_refused_with_a_line_inside_the_file(
        m in mutant(), opts in options(),
    ) {
        let bytes = render(&m);
        parse_checked(&bytes, &opts);
        read_checked(&bytes, &opts);
    }

    #[test]
    fn fixtures_with_flipped_bytes_are_read_or_refused_with_a_line_inside_the_file(
        bytes in flipped(), opts in options(),
    ) {
        parse_checked(&bytes, &opts);
        read_checked(&bytes, &opts);
    }

    #[test]
    fn the_bytes_allocated_are_linear_in_the_input(bytes in any_input()) {
        let opts = ParseOptions::default();
        let (_, allocated) = allocated_by(|| parse_tracker(&bytes, &opts));
        // A row keeps one `Option<f64>` (16 bytes) per column for every line of at least
        // two bytes, and growing vectors copy what they hold: 64 bytes per input byte
        // leaves room for both, and nothing quadratic fits under it.
        prop_assert!(
            allocated <= 64 * bytes.len() + (1 << 16),
            "{allocated} bytes allocated for {} input bytes", bytes.len()
        );
    }
}

proptest! {
    #![proptest_config(config(24))]

    #[test]
    fn an_input_repeated_64_times_costs_about_32_times_its_double(bytes in any_input()) {
        // Twice the input, not the input, is the reference: where one copy ends and the
        // next begins the text can read differently (a last line without its end joins
        // the next copy's first), so only from two copies on does each copy cost alike.
        const K1: usize = 2;
        const K2: usize = 64;
        prop_assume!(!bytes.is_empty() && bytes.len() * K2 <= 1 << 18);
        let opts = ParseOptions::default();
        let (twice, all) = (bytes.repeat(K1), bytes.repeat(K2));
        let t_twice = fastest(7, || parse_tracker(&twice, &opts));
        let t_all = fastest(3, || parse_tracker(&all, &opts));
        prop_assert!(
            linear(t_twice, K1, t_all, K2, 8.0, Duration::from_millis(25)),
            "{t_twice:?} for the input twice, {t_all:?} for it {K2} times"
        );
    }
}

proptest! {
    #![proptest_config(config(12))]

    #[test]
    fn a_scaled_export_costs_about_the_same_per_byte(r in recipe()) {
        // The allowance and the factor leave room for a loaded machine (the shortest of
        // several runs is compared); a cost that grows with the product of two dimensions
        // exceeds them many times over.
        const K: usize = 32;
        let opts = ParseOptions::default();
        for along in DIMENSIONS {
            let small = scaled(&r, along, 1);
            let big = scaled(&r, along, K);
            if big.len() > 2 << 20 {
                // Long delimiters in every cell of many rows: too big to time here.
                continue;
            }
            let (_, allocated) = allocated_by(|| parse_tracker(&big, &opts));
            prop_assert!(
                allocated <= 64 * big.len() + (1 << 16),
                "along {along:?}: {allocated} bytes allocated for {} input bytes", big.len()
            );
            let t_small = fastest(5, || parse_tracker(&small, &opts));
            let t_big = fastest(3, || parse_tracker(&big, &opts));
            prop_assert!(
                linear(t_small, small.len(), t_big, big.len(), 6.0, Duration::from_millis(25)),
                "along {along:?}: {t_small:?} for {} bytes, {t_big:?} for {} bytes",
                small.len(), big.len()
            );
        }
    }
}

#[test]
fn every_fixture_parses_and_passes_the_checks() {
    // The checks themselves hold on the real exports (all but the one that is ambiguous
    // by design).
    for (i, bytes) in FIXTURES.iter().enumerate() {
        let opts = ParseOptions::default();
        match parse_tracker(bytes, &opts) {
            Ok(p) => check_track(bytes, &opts, &p),
            Err(e) => {
                assert_eq!((i, e.code()), (0, "ambiguous_delimiter"), "fixture {i}");
                check_error(bytes, &e);
            }
        }
    }
}

#[test]
fn the_mutations_reach_acceptance_and_every_kind_of_refusal() {
    // The near-valid generator is only worth its cases if many of them get past the
    // headers: render a fixed sample and count the outcomes.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut accepted, mut codes) = (0, std::collections::BTreeSet::new());
    for _ in 0..400 {
        let m = mutant().new_tree(&mut runner).expect("a mutant").current();
        match parse_tracker(&render(&m), &ParseOptions::default()) {
            Ok(_) => accepted += 1,
            Err(e) => {
                codes.insert(e.code());
            }
        }
    }
    assert!(accepted >= 40, "only {accepted} of 400 mutants accepted");
    assert!(codes.len() >= 10, "only these refusals: {codes:?}");
}

#[test]
fn short_rows_under_a_long_custom_delimiter_cost_linear_time() {
    // The case the scaled-export target shrank to (640 rows of a bare time under a 6.6 kB
    // custom delimiter cost 11 times as much per byte as 20 rows under a 208-byte one,
    // each row searching for the whole delimiter), with a longer delimiter so that the
    // difference stands far above the timing allowance.
    let r = Recipe {
        delimiter: Some("::"),
        repeat: 1024,
        comma_decimal: false,
        name_row: false,
        columns: 1,
        rows: 20,
        shapes: vec![Row::TimeOnly],
        jitter: false,
    };
    let opts = ParseOptions::default();
    let (small, big) = (
        scaled(&r, Dimension::DelimiterLength, 1),
        scaled(&r, Dimension::DelimiterLength, 32),
    );
    let t_small = fastest(7, || parse_tracker(&small, &opts));
    let t_big = fastest(5, || parse_tracker(&big, &opts));
    assert!(
        linear(
            t_small,
            small.len(),
            t_big,
            big.len(),
            5.0,
            Duration::from_millis(15)
        ),
        "{t_small:?} for {} bytes, {t_big:?} for {} bytes",
        small.len(),
        big.len()
    );
}

#[test]
fn thousands_of_track_names_allocate_in_proportion_to_the_file() {
    // The case the scaled-export target shrank to: 7 937 one-letter track names over one
    // column allocated 1.9 MB for a 16 kB file (121 bytes a byte), every name a track
    // and every track without columns a warning.
    let r = Recipe {
        delimiter: Some("\t"),
        repeat: 1,
        comma_decimal: false,
        name_row: false,
        columns: 1,
        rows: 8,
        shapes: vec![Row::Full],
        jitter: false,
    };
    let big = scaled(&r, Dimension::TrackNames, 32);
    let (parsed, allocated) = allocated_by(|| parse_tracker(&big, &ParseOptions::default()));
    let p = parsed.expect("the export is read");
    assert_eq!(p.diagnostics.tracks.len(), 1);
    assert!(
        p.diagnostics.warnings.len() < 16,
        "{} warnings",
        p.diagnostics.warnings.len()
    );
    assert!(
        allocated <= 64 * big.len() + (1 << 16),
        "{allocated} bytes allocated for {} input bytes",
        big.len()
    );
}
