//! Every rejection: its code, its HTTP status and, where it applies, the 1-based line
//! and field of the offending cell.

use super::common::{file, fixture, reject, reject_with, tab_rows};
use quartercar::ingest::{
    IngestError, IngestErrorKind, Limits, MIN_ROWS, ParseOptions, TrackSelection, parse_tracker,
};

/// Tab export header (two lines) followed by `rows`; data row `k` is on line `k + 3`.
fn export(rows: &[String]) -> Vec<u8> {
    file(&["\tmass A\t", "t\ty\t"], rows, "\r\n")
}

fn with_row(index: usize, row: &str) -> Vec<u8> {
    let mut rows = tab_rows(10);
    rows[index] = row.to_owned();
    export(&rows)
}

/// The status the API answers for each kind of refusal.
fn status(kind: IngestErrorKind) -> u16 {
    match kind {
        IngestErrorKind::NotText => 415,
        IngestErrorKind::OverLimit => 413,
        IngestErrorKind::Unreadable => 422,
    }
}

fn where_(e: &IngestError) -> (&'static str, u16, Option<usize>, Option<usize>) {
    (e.code(), status(e.kind()), e.line(), e.column())
}

#[test]
fn rejects_an_empty_file() {
    for bytes in [&b""[..], b"\xef\xbb\xbf", b" \r\n\r\n"] {
        assert_eq!(where_(&reject(bytes)), ("empty_file", 422, None, None));
    }
}

#[test]
fn rejects_a_header_only_file() {
    let e = reject(b"\tmass A\t\t\r\nt\tx\ty\t\r\n");
    assert_eq!(where_(&e), ("no_data_rows", 422, None, None));
    assert_eq!(reject(b"\tmass A\t\t\r\n").code(), "no_data_rows");
}

#[test]
fn rejects_a_file_whose_rows_all_lack_the_position() {
    let rows: Vec<String> = (0..10)
        .map(|n| format!("{:.3}\t", n as f64 / 60.0))
        .collect();
    let e = reject(&export(&rows));
    assert_eq!(e.code(), "no_data_rows");
    assert!(e.to_string().contains("10 rows were read"), "{e}");
}

#[test]
fn rejects_compressed_and_binary_uploads_with_415() {
    for bytes in [
        &b"\x1f\x8b\x08\x00\x00\x00"[..],
        b"PK\x03\x04\x14\x00",
        b"\x89PNG\r\n\x1a\n\0\0",
        b"%PDF-1.4\n%\xe2\xe3",
        b"t\ty\n0\0\t1\n",
    ] {
        assert_eq!(where_(&reject(bytes)), ("binary_content", 415, None, None));
    }
}

#[test]
fn rejects_damaged_utf16_with_415() {
    let e = reject(&[0xfe, 0xff, 0xd8, 0x00, 0x00, b't']);
    assert_eq!(where_(&e), ("invalid_encoding", 415, None, None));
}

#[test]
fn rejects_comma_delimiter_with_comma_decimals() {
    let e = reject(&fixture("ambiguous_comma_comma.csv"));
    // `0,000,9,957E-2,…`: the second field `000` is the torn-off fraction of t.
    assert_eq!(where_(&e), ("ambiguous_delimiter", 422, Some(3), Some(2)));
    assert!(e.to_string().contains("Tab or Semicolon"));
}

#[test]
fn rejects_comma_decimals_detected_by_the_field_count() {
    let rows: Vec<String> = (0..10).map(|n| format!("{n},5,{},5", 50 - n)).collect();
    let e = reject(&file(&[",mass A,", "t,y,"], &rows, "\n"));
    assert_eq!(where_(&e), ("ambiguous_delimiter", 422, Some(3), Some(3)));
}

#[test]
fn rejects_a_file_without_header_lines() {
    let e = reject(&file(&[], &tab_rows(10), "\n"));
    assert_eq!(where_(&e), ("missing_header", 422, Some(1), None));
    assert!(e.to_string().contains("header"));
}

#[test]
fn rejects_a_non_numeric_cell_with_its_line_and_column() {
    let e = reject(&with_row(4, "0.067\t0,5x"));
    assert_eq!(where_(&e), ("invalid_number", 422, Some(7), Some(2)));
    let e = reject(&with_row(2, "abc\t0.5"));
    assert_eq!(where_(&e), ("invalid_number", 422, Some(5), Some(1)));
}

#[test]
fn rejects_a_decimal_separator_that_changes_within_the_file() {
    let e = reject(&with_row(5, "0,083\t0,45"));
    assert_eq!(where_(&e), ("invalid_number", 422, Some(8), Some(1)));
}

#[test]
fn rejects_nan_and_infinite_values() {
    assert_eq!(
        where_(&reject(&with_row(3, "0.050\tNaN"))),
        ("non_finite_value", 422, Some(6), Some(2))
    );
    assert_eq!(
        where_(&reject(&with_row(3, "0.050\t-Infinity"))),
        ("non_finite_value", 422, Some(6), Some(2))
    );
    assert_eq!(
        where_(&reject(&with_row(3, "0.050\t1E999"))),
        ("non_finite_value", 422, Some(6), Some(2))
    );
}

#[test]
fn rejects_absurd_magnitudes_after_conversion() {
    let e = reject(&with_row(1, "0.017\t2.5E6"));
    assert_eq!(where_(&e), ("value_out_of_range", 422, Some(4), Some(2)));
    let mut rows = tab_rows(10);
    rows[1] = "0.017\t2000000000".into();
    let e = reject(&file(&["t\ty (mm)"], &rows, "\n"));
    assert_eq!(where_(&e), ("value_out_of_range", 422, Some(3), Some(2)));
}

#[test]
fn rejects_time_that_does_not_increase() {
    let e = reject(&with_row(6, "0.083\t0.44"));
    assert_eq!(where_(&e), ("time_not_increasing", 422, Some(9), Some(1)));
}

#[test]
fn rejects_fewer_than_min_rows() {
    let e = reject(&export(&tab_rows(MIN_ROWS - 1)));
    assert_eq!(where_(&e), ("too_few_rows", 422, None, None));
    assert!(parse_tracker(&export(&tab_rows(MIN_ROWS)), &ParseOptions::default()).is_ok());
}

#[test]
fn rejects_more_rows_than_the_limit_while_reading() {
    let opts = ParseOptions {
        limits: Limits {
            max_rows: 10,
            ..Limits::default()
        },
        ..ParseOptions::default()
    };
    assert!(parse_tracker(&export(&tab_rows(10)), &opts).is_ok());
    let e = reject_with(&export(&tab_rows(11)), &opts);
    assert_eq!(where_(&e), ("too_many_rows", 413, Some(13), None));
}

#[test]
fn rejects_more_columns_than_the_limit() {
    let opts = ParseOptions {
        limits: Limits {
            max_columns: 2,
            ..Limits::default()
        },
        ..ParseOptions::default()
    };
    let e = reject_with(
        &file(&["\tmass A\t\t", "t\tx\ty\t"], &tab_rows(10), "\n"),
        &opts,
    );
    assert_eq!(where_(&e), ("too_many_columns", 413, Some(2), None));
}

#[test]
fn rejects_a_file_larger_than_the_byte_limit() {
    let bytes = fixture("sample_tracker_tab.txt");
    let opts = ParseOptions {
        limits: Limits {
            max_bytes: bytes.len() - 1,
            ..Limits::default()
        },
        ..ParseOptions::default()
    };
    let e = reject_with(&bytes, &opts);
    assert_eq!(where_(&e), ("too_large", 413, None, None));
}

#[test]
fn rejects_a_value_right_of_the_last_named_column() {
    let e = reject(&with_row(2, "0.033\t0.48\t\t7"));
    assert_eq!(where_(&e), ("too_many_fields", 422, Some(5), Some(4)));
}

#[test]
fn rejects_a_column_row_without_time() {
    let e = reject(&file(
        &["\tmass A\t\t", "frame\tx\ty\t"],
        &tab_rows(10),
        "\n",
    ));
    assert_eq!(where_(&e), ("missing_time_column", 422, Some(2), Some(1)));
}

#[test]
fn rejects_a_track_without_y() {
    let rows: Vec<String> = tab_rows(10);
    let e = reject(&file(&["\tmass A\t", "t\tx\t"], &rows, "\n"));
    assert_eq!(where_(&e), ("missing_position_column", 422, Some(2), None));
    assert!(e.to_string().contains("`mass A`"));
    let e = reject(&file(&["t"], &rows, "\n"));
    assert_eq!(e.code(), "missing_position_column");
}

#[test]
fn rejects_an_unknown_track_name_and_lists_the_tracks() {
    let opts = ParseOptions {
        tracks: TrackSelection {
            sprung: Some("carro".into()),
            unsprung: None,
        },
        ..ParseOptions::default()
    };
    let e = reject_with(&fixture("export_multi_comma.csv"), &opts);
    assert_eq!(where_(&e), ("unknown_track", 422, None, None));
    assert!(e.to_string().contains("sprung, unsprung"), "{e}");
}

#[test]
fn rejects_two_tracks_that_cannot_be_told_apart() {
    let rows: Vec<String> = (0..10)
        .map(|n| format!("{:.3};0,5;0,2", n as f64 / 60.0).replace('.', ","))
        .collect();
    let e = reject(&file(&["#multi:", ";left;right;", "t;y;y;"], &rows, "\n"));
    assert_eq!(where_(&e), ("ambiguous_tracks", 422, None, None));
}

#[test]
fn rejects_a_unit_that_does_not_fit_the_column() {
    let e = reject(&file(&["t (s)\ty (px)"], &tab_rows(10), "\n"));
    assert_eq!(where_(&e), ("unsupported_unit", 422, Some(1), Some(2)));
}

#[test]
fn rejects_an_unusable_frame_rate() {
    let opts = ParseOptions {
        fps: Some(-30.0),
        ..ParseOptions::default()
    };
    let e = reject_with(&fixture("sample_tracker_tab.txt"), &opts);
    assert_eq!(where_(&e), ("invalid_options", 422, None, None));
}
