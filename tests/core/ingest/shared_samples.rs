//! The two synthetic sample exports in `tests/fixtures/tracker/` (`sample_tracker_tab.txt`
//! and `sample_tracker_comma_decimal.csv`), checked against the ground truth they were
//! generated with: 181 rows at 60 fps, first y exactly 0.550 m, identical y in both files,
//! trough near 0.300 s at about 0.274 m, rest near 0.370 m.

use super::common::{close, column, fixture, parse, parse_with};
use quartercar::ingest::{
    DecimalSeparator, Delimiter, LineEnding, ParseOptions, ParsedTrack, Precision, TextEncoding,
    TimeRecompute, Variant,
};

fn tab() -> ParsedTrack {
    parse(&fixture("sample_tracker_tab.txt"))
}

fn semicolon() -> ParsedTrack {
    parse(&fixture("sample_tracker_comma_decimal.csv"))
}

#[test]
fn the_fixtures_are_byte_exact_copies() {
    assert_eq!(fixture("sample_tracker_tab.txt").len(), 3_698);
    assert_eq!(fixture("sample_tracker_comma_decimal.csv").len(), 5_065);
}

#[test]
fn both_samples_have_181_rows_starting_at_exactly_0_550_m() {
    for p in [tab(), semicolon()] {
        assert_eq!(p.t.len(), 181);
        assert_eq!(p.z_s.len(), 181);
        assert_eq!(p.z_s[0], 0.550);
        assert_eq!(p.diagnostics.rows_read, 181);
        assert_eq!(p.diagnostics.rows_dropped.total(), 0);
        assert!(p.z_u.is_none());
    }
}

#[test]
fn sample_times_are_rebuilt_as_sixtieths_of_a_second() {
    for p in [tab(), semicolon()] {
        assert_eq!(p.t[0], 0.0);
        assert_eq!(p.t[180], 3.0);
        assert!(p.t.iter().enumerate().all(|(n, &t)| t == n as f64 / 60.0));
        let d = &p.diagnostics;
        assert!(d.time_recomputed && d.time_rounded_to_ms && d.frame_interval_uniform);
        assert_eq!(
            d.time_recompute,
            Some(TimeRecompute::SnappedRate { fps: 60.0 })
        );
        assert!(
            close(d.frame_interval_s, 0.017, 1e-9),
            "{}",
            d.frame_interval_s
        );
        assert!(d.frame_interval_max_deviation_s <= 0.001 + 1e-9);
    }
}

#[test]
fn detects_the_tab_sample_layout() {
    let d = tab().diagnostics;
    assert_eq!(d.variant, Variant::Export6x);
    assert_eq!(d.delimiter, Delimiter::Tab);
    assert_eq!(d.decimal_separator, DecimalSeparator::Point);
    assert_eq!(d.precision, Precision::Formatted);
    assert_eq!(d.line_ending, LineEnding::Crlf);
    assert_eq!(d.encoding, TextEncoding::Utf8);
    assert_eq!(d.sprung_track, "mass A");
    assert_eq!(d.tracks.len(), 1);
    assert_eq!(d.tracks[0].columns, ["x", "y"]);
}

#[test]
fn detects_the_semicolon_sample_layout() {
    let d = semicolon().diagnostics;
    assert_eq!(d.variant, Variant::Export6x);
    assert_eq!(d.delimiter, Delimiter::Semicolon);
    assert_eq!(d.decimal_separator, DecimalSeparator::Comma);
    assert_eq!(d.precision, Precision::Formatted);
    assert_eq!(d.line_ending, LineEnding::Crlf);
    assert_eq!(d.sprung_track, "massa A");
    assert_eq!(d.tracks[0].columns, ["y", "vy", "ay"]);
}

#[test]
fn y_is_identical_in_both_samples() {
    assert_eq!(tab().z_s, semicolon().z_s);
}

#[test]
fn the_first_trough_matches_the_ground_truth() {
    let p = tab();
    let (at, low) = (0..40)
        .map(|n| (p.t[n], p.z_s[n]))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(close(at, 0.300, 0.034), "trough at {at}");
    assert!(close(low, 0.274, 0.003), "trough {low}");
    let tail = &p.z_s[150..];
    let rest = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!(close(rest, 0.370, 0.002), "rest {rest}");
}

#[test]
fn x_mixes_plain_and_scientific_notation_and_stays_horizontal() {
    let p = tab();
    let x = column(&p, "mass A", "x");
    assert_eq!(x.len(), 181);
    assert!(
        x.iter()
            .all(|v| v.is_some_and(|x| (0.0975..=0.1020).contains(&x)))
    );
    assert!(x.contains(&Some(0.102)));
    assert!(x.contains(&Some(9.871e-2)));
    assert_ne!(p.z_s[0], x[0].unwrap());
}

#[test]
fn velocity_cells_are_empty_at_the_ends_and_match_finite_differences() {
    let p = semicolon();
    let vy = column(&p, "massa A", "vy");
    let ay = column(&p, "massa A", "ay");
    assert!(vy[0].is_none() && vy[180].is_none() && vy[1].is_some());
    assert!(ay[..2].iter().all(Option::is_none) && ay[179..].iter().all(Option::is_none));
    assert!(ay[2].is_some() && ay[178].is_some());
    for (n, got) in vy.iter().enumerate().take(180).skip(1) {
        let expected = (p.z_s[n + 1] - p.z_s[n - 1]) * 30.0;
        let got = got.unwrap();
        let tolerance = 0.031 + 0.005 * expected.abs();
        assert!(
            close(got, expected, tolerance),
            "row {n}: {got} vs {expected}"
        );
    }
}

#[test]
fn the_fps_option_replaces_the_file_times() {
    let opts = ParseOptions {
        fps: Some(30.0),
        ..ParseOptions::default()
    };
    let p = parse_with(&fixture("sample_tracker_tab.txt"), &opts);
    assert_eq!(p.t[180], 6.0);
    assert_eq!(
        p.diagnostics.time_recompute,
        Some(TimeRecompute::FpsOption { fps: 30.0 })
    );
    assert!(p.diagnostics.warnings.iter().any(|w| w.contains("30 fps")));
}

#[test]
fn accepts_the_samples_with_lf_or_bare_cr_line_ends() {
    let original = fixture("sample_tracker_comma_decimal.csv");
    let text = String::from_utf8(original).unwrap();
    for (eol, ending) in [("\n", LineEnding::Lf), ("\r", LineEnding::Cr)] {
        let p = parse(text.replace("\r\n", eol).as_bytes());
        assert_eq!(p.diagnostics.line_ending, ending);
        assert_eq!(p.z_s, semicolon().z_s);
    }
}

#[test]
fn accepts_the_samples_with_a_utf8_bom() {
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(fixture("sample_tracker_tab.txt"));
    let p = parse(&bytes);
    assert_eq!(p.diagnostics.encoding, TextEncoding::Utf8Bom);
    assert_eq!(p.diagnostics.sprung_track, "mass A");
    assert_eq!(p.z_s, tab().z_s);
}

#[test]
fn accepts_the_samples_as_utf16_with_either_byte_order() {
    let text = String::from_utf8(fixture("sample_tracker_comma_decimal.csv")).unwrap();
    let units: Vec<u16> = text.encode_utf16().collect();
    let le: Vec<u8> = [0xff, 0xfe]
        .into_iter()
        .chain(units.iter().flat_map(|u| u.to_le_bytes()))
        .collect();
    let be: Vec<u8> = [0xfe, 0xff]
        .into_iter()
        .chain(units.iter().flat_map(|u| u.to_be_bytes()))
        .collect();
    for (bytes, encoding) in [(le, TextEncoding::Utf16Le), (be, TextEncoding::Utf16Be)] {
        let p = parse(&bytes);
        assert_eq!(p.diagnostics.encoding, encoding);
        assert_eq!(p.z_s, semicolon().z_s);
    }
}
