//! Helpers shared by the integration tests.
use quartercar::ingest::{IngestError, ParseOptions, ParsedTrack, parse_tracker};

/// Bytes of a file in `tests/fixtures`.
pub fn fixture(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/tests/fixtures/tracker/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

pub fn parse(bytes: &[u8]) -> ParsedTrack {
    parse_with(bytes, &ParseOptions::default())
}

pub fn parse_with(bytes: &[u8], opts: &ParseOptions) -> ParsedTrack {
    parse_tracker(bytes, opts).unwrap_or_else(|e| panic!("{}: {e}", e.code()))
}

pub fn reject(bytes: &[u8]) -> IngestError {
    reject_with(bytes, &ParseOptions::default())
}

pub fn reject_with(bytes: &[u8], opts: &ParseOptions) -> IngestError {
    match parse_tracker(bytes, opts) {
        Ok(p) => panic!("expected a rejection, got {:?}", p.diagnostics),
        Err(e) => e,
    }
}

/// A text file from header lines and data rows, joined with `eol` after every line.
pub fn file(headers: &[&str], rows: &[String], eol: &str) -> Vec<u8> {
    let mut text = String::new();
    for line in headers
        .iter()
        .copied()
        .chain(rows.iter().map(String::as_str))
    {
        text.push_str(line);
        text.push_str(eol);
    }
    text.into_bytes()
}

/// `count` rows of `t<TAB>y` in Tracker's formatted style at 60 fps, with
/// y = 0.5 − 0.01·n.
pub fn tab_rows(count: usize) -> Vec<String> {
    (0..count)
        .map(|n| format!("{:.3}\t{:.3}", n as f64 / 60.0, 0.5 - 0.01 * n as f64))
        .collect()
}

/// The column `name` of the first track that has it.
pub fn column<'a>(parsed: &'a ParsedTrack, track: &str, name: &str) -> &'a [Option<f64>] {
    &parsed
        .columns
        .iter()
        .find(|c| c.track == track && c.name == name)
        .unwrap_or_else(|| panic!("no column {name} in track {track}"))
        .values
}

pub fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}
