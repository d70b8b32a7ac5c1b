//! One small file per layout Tracker (or a spreadsheet) produces. The fixtures in
//! `tests/fixtures` were written with y = 0.55 − 0.01·n (sprung), y = 0.200 − 0.001·n
//! (unsprung) and t = n/60, so the expected values follow from those formulas.

use super::common::{close, column, file, fixture, parse, parse_with, tab_rows};
use quartercar::ingest::{
    DecimalSeparator, Delimiter, LengthUnit, LineEnding, ParseOptions, Precision, TextEncoding,
    TimeRecompute, TrackSelection, UnitSource, Variant,
};

fn sprung_formula(n: usize) -> f64 {
    0.55 - 0.01 * n as f64
}

#[test]
fn reads_a_multi_track_export_side_by_side() {
    let p = parse(&fixture("export_multi_comma.csv"));
    let d = &p.diagnostics;
    assert_eq!(d.variant, Variant::Export6xMulti);
    assert_eq!(d.delimiter, Delimiter::Comma);
    assert_eq!(
        (d.sprung_track.as_str(), d.unsprung_track.as_deref()),
        ("sprung", Some("unsprung"))
    );
    // Row 6 (time only) is gone; row 4 has no unsprung y, so z_u has a gap there while
    // the sprung track keeps it.
    let kept = [0, 1, 2, 3, 4, 5, 7, 8, 9, 10, 11];
    assert_eq!(p.t.len(), kept.len());
    let z_u = p.z_u.as_ref().unwrap();
    for (i, &n) in kept.iter().enumerate() {
        assert!(close(p.z_s[i], sprung_formula(n), 1e-12));
        if n == 4 {
            assert!(z_u[i].is_nan());
        } else {
            assert!(close(z_u[i], 0.200 - 0.001 * n as f64, 1e-12));
        }
        assert_eq!(p.t[i], n as f64 / 60.0);
    }
    assert_eq!(d.rows_read, 12);
    assert_eq!(d.rows_dropped.only_time, 1);
    assert_eq!((d.unsprung_gaps.rows, d.unsprung_gaps.gaps), (1, 1));
    assert!(d.warnings.iter().any(|w| w.contains("no y in 1 rows")));
    assert_eq!(column(&p, "unsprung", "x")[0], Some(0.101));
}

#[test]
fn never_takes_x_for_the_unsprung_displacement() {
    let p = parse(&fixture("export_multi_comma.csv"));
    let z_u = p.z_u.as_ref().unwrap();
    assert!(
        z_u.iter()
            .filter(|z| !z.is_nan())
            .all(|&z| z < 0.2001 && z > 0.18)
    );
    assert!(column(&p, "sprung", "x").iter().all(|x| *x == Some(0.100)));
}

#[test]
fn explicit_track_selection_overrides_the_names() {
    let opts = ParseOptions {
        tracks: TrackSelection {
            sprung: Some("UNSPRUNG".into()),
            unsprung: None,
        },
        ..ParseOptions::default()
    };
    let p = parse_with(&fixture("export_multi_comma.csv"), &opts);
    assert_eq!(p.diagnostics.sprung_track, "unsprung");
    assert!(close(p.z_s[0], 0.200, 1e-12));
    assert_eq!(p.diagnostics.unsprung_track, None);
}

#[test]
fn reads_a_full_precision_table_copy_with_comma_decimals() {
    let p = parse(&fixture("table_copy_comma_decimal.txt"));
    let d = &p.diagnostics;
    assert_eq!(d.variant, Variant::TableCopy);
    assert_eq!(d.decimal_separator, DecimalSeparator::Comma);
    assert_eq!(d.precision, Precision::Full);
    assert_eq!(d.sprung_track, "massa_A");
    assert!(!d.time_rounded_to_ms && !d.time_recomputed);
    assert!(close(d.frame_interval_s, 1.0 / 60.0, 1e-6));
    assert_eq!(p.t.len(), 10);
    assert!((0..10).all(|n| close(p.z_s[n], sprung_formula(n), 1e-9)));
}

#[test]
fn reads_a_table_copy_without_the_track_name_line() {
    let p = parse(&fixture("table_copy_no_name.txt"));
    assert_eq!(p.diagnostics.variant, Variant::BareColumns);
    assert_eq!(p.diagnostics.sprung_track, "track 1");
    assert_eq!(p.z_s.len(), 9);
    assert!((0..9).all(|n| close(p.z_s[n], sprung_formula(n), 1e-12)));
}

#[test]
fn reads_a_legacy_export_with_tex_names_and_bare_cr() {
    let p = parse(&fixture("legacy_tex_cr.txt"));
    let d = &p.diagnostics;
    assert_eq!(d.variant, Variant::Legacy);
    assert_eq!(d.line_ending, LineEnding::Cr);
    assert_eq!(d.tracks[0].columns, ["x", "y", "vx", "vy"]);
    let vy = column(&p, "mass_A", "vy");
    assert_eq!((vy[0], vy[5], vy[9]), (None, Some(-0.6), None));
    assert_eq!(p.z_s.len(), 10);
    assert_eq!(p.t[1], 1.666666667e-2);
}

#[test]
fn reads_a_space_delimited_export_without_collapsing_empty_cells() {
    let p = parse(&fixture("export_space.txt"));
    assert_eq!(p.diagnostics.delimiter, Delimiter::Space);
    assert_eq!(p.diagnostics.sprung_track, "mass A");
    let x = column(&p, "mass A", "x");
    for (n, cell) in x.iter().enumerate() {
        assert_eq!(cell.is_none(), n % 3 == 0, "row {n}");
        assert!(close(p.z_s[n], sprung_formula(n), 1e-12));
    }
}

#[test]
fn reads_old_6_0_x_angle_headers_with_degree_units() {
    let rows: Vec<String> = (0..10)
        .map(|n| format!("{:.3}\t{:.3}\t{}", n as f64 / 60.0, 0.5, 10 * n))
        .collect();
    let p = parse(&file(
        &["\tmass A\t\t", "t\ty\t\u{3b8}(\u{b0})\t"],
        &rows,
        "\r\n",
    ));
    let theta = column(&p, "mass A", "\u{3b8}");
    assert_eq!(theta[3], Some(30.0));
    let unit = p
        .diagnostics
        .units
        .iter()
        .find(|u| u.column == "\u{3b8}")
        .unwrap();
    assert_eq!(unit.conversion.unit.as_deref(), Some("\u{b0}"));
    assert_eq!(unit.conversion.source, UnitSource::Unconverted);
}

#[test]
fn accepts_trailing_delimiters_on_data_rows_and_scientific_frames() {
    let rows: Vec<String> = (0..8)
        .map(|n| {
            let t = n as f64 / 60.0;
            format!("{t:.6E},{:.6E},-3.512840E0,4.100032E0,", 120.0 + n as f64)
        })
        .collect();
    let p = parse(&file(&[",mass A,,,", "t,frame,x,y,"], &rows, "\n"));
    assert_eq!(p.z_s, vec![4.100032; 8]);
    assert_eq!(column(&p, "mass A", "frame")[7], Some(127.0));
}

#[test]
fn reads_a_windows_1252_spreadsheet_with_units_in_the_headers() {
    let rows: Vec<String> = (0..10)
        .map(|n| format!("{:.3};{:.1};{}", n as f64 / 60.0, 55.0 - n as f64, n).replace('.', ","))
        .collect();
    let header = "t (s);y (cm);\u{e2}ngulo (\u{b0})";
    let text = String::from_utf8(file(&[header], &rows, "\r\n")).unwrap();
    let (bytes, _, _) = encoding_rs::WINDOWS_1252.encode(&text);
    assert!(
        std::str::from_utf8(&bytes).is_err(),
        "the degree sign must be a single byte"
    );
    let p = parse(&bytes);
    let d = &p.diagnostics;
    assert_eq!(d.encoding, TextEncoding::Windows1252);
    assert_eq!(d.decimal_separator, DecimalSeparator::Comma);
    assert!((0..10).all(|n| close(p.z_s[n], sprung_formula(n), 1e-12)));
    let y = d.units.iter().find(|u| u.column == "y").unwrap();
    assert_eq!(
        (y.conversion.factor, y.conversion.source),
        (0.01, UnitSource::Header)
    );
    let angle = d.units.iter().find(|u| u.column == "\u{e2}ngulo").unwrap();
    assert_eq!(angle.conversion.unit.as_deref(), Some("\u{b0}"));
}

#[test]
fn converts_millimetre_and_millisecond_headers() {
    let rows: Vec<String> = (0..10)
        .map(|n| format!("{}\t{}", 20 * n, 550 - 10 * n))
        .collect();
    let p = parse(&file(&["t(ms)\ty [mm]"], &rows, "\n"));
    assert!(close(p.t[9], 0.18, 1e-12));
    assert!((0..10).all(|n| close(p.z_s[n], sprung_formula(n), 1e-12)));
    assert!(p.diagnostics.time_rounded_to_ms);
    assert!(matches!(
        p.diagnostics.time_recompute,
        Some(TimeRecompute::UniformSpan { .. })
    ));
}

#[test]
fn applies_the_default_length_unit_to_unitless_columns() {
    let rows: Vec<String> = (0..10)
        .map(|n| format!("{:.3}\t{}\t{:.1}", n as f64 / 60.0, 55 - n, -60.0))
        .collect();
    let opts = ParseOptions {
        default_length_unit: LengthUnit::Cm,
        ..ParseOptions::default()
    };
    let p = parse_with(&file(&["mass_A", "t\ty\tvy"], &rows, "\n"), &opts);
    assert!((0..10).all(|n| close(p.z_s[n], sprung_formula(n), 1e-12)));
    assert!(close(column(&p, "mass_A", "vy")[0].unwrap(), -0.6, 1e-12));
    let y = p
        .diagnostics
        .units
        .iter()
        .find(|u| u.column == "y")
        .unwrap();
    assert_eq!(
        (y.conversion.unit.as_deref(), y.conversion.source),
        (Some("cm"), UnitSource::Default)
    );
}

#[test]
fn recognises_localised_default_track_names_in_pairs() {
    for (a, b) in [
        ("massa A", "massa B"),
        ("masa A", "masa B"),
        ("Masse A", "Masse B"),
        ("masse A", "masse B"),
    ] {
        let rows: Vec<String> = (0..8)
            .map(|n| format!("{:.3};{:.3};{:.3}", n as f64 / 60.0, 0.2, sprung_formula(n)))
            .collect();
        let names = format!(";{b};{a};");
        let p = parse(&file(&["#multi:", &names, "t;y;y;"], &rows, "\n"));
        assert_eq!(p.diagnostics.sprung_track, a);
        assert_eq!(p.diagnostics.unsprung_track.as_deref(), Some(b));
        assert!(close(p.z_s[7], sprung_formula(7), 1e-12));
    }
}

#[test]
fn drops_and_counts_rows_without_values() {
    let mut rows = tab_rows(11);
    rows[5] = "0.083\t".into();
    rows.insert(3, "\t".into());
    rows.insert(8, String::new());
    let p = parse(&file(&["\tmass A\t", "t\ty\t"], &rows, "\n"));
    let d = &p.diagnostics;
    assert_eq!(d.rows_read, 12);
    assert_eq!(
        (d.rows_dropped.all_values_missing, d.rows_dropped.only_time),
        (1, 1)
    );
    assert_eq!(d.blank_lines, 1);
    assert_eq!(p.t.len(), 10);
    // The time-only row is frame 5; the row of empty cells is no frame at all.
    assert_eq!(p.t[5], 6.0 / 60.0);
    assert!(close(p.z_s[5], 0.44, 1e-12));
}

#[test]
fn drops_rows_where_the_sprung_y_is_missing() {
    let rows: Vec<String> = (0..10)
        .map(|n| {
            let y = if n == 4 {
                String::new()
            } else {
                format!("{:.3}", sprung_formula(n))
            };
            format!("{:.3}\t0.100\t{y}", n as f64 / 60.0)
        })
        .collect();
    let p = parse(&file(&["\tmass A\t\t", "t\tx\ty\t"], &rows, "\n"));
    assert_eq!(p.diagnostics.rows_dropped.sprung_missing, 1);
    assert_eq!(p.t.len(), 9);
    // Frame 4 is missing, yet frame 5 keeps its own time.
    assert_eq!(p.t[4], 5.0 / 60.0);
}

#[test]
fn the_fps_option_counts_dropped_rows_as_frames() {
    let mut rows = tab_rows(10);
    rows[0] = "0.000\t".into();
    let opts = ParseOptions {
        fps: Some(50.0),
        ..ParseOptions::default()
    };
    let p = parse_with(&file(&["t\ty"], &rows, "\n"), &opts);
    assert_eq!(p.t[0], 0.0);
    assert_eq!(p.t[8], 8.0 / 50.0);
}

#[test]
fn keeps_text_cells_of_unused_columns_as_missing_with_a_warning() {
    let rows: Vec<String> = (0..8)
        .map(|n| {
            format!(
                "{:.3}\t{:.3}\t{}",
                n as f64 / 60.0,
                sprung_formula(n),
                if n == 2 { "release" } else { "" }
            )
        })
        .collect();
    let p = parse(&file(&["\tmass A\t\t", "t\ty\tnote\t"], &rows, "\n"));
    assert!(column(&p, "mass A", "note").iter().all(Option::is_none));
    assert!(
        p.diagnostics
            .warnings
            .iter()
            .any(|w| w.contains("`note`") && w.contains("1 cells"))
    );
}

#[test]
fn accepts_a_custom_delimiter_string() {
    let rows: Vec<String> = tab_rows(8).iter().map(|r| r.replace('\t', " | ")).collect();
    let p = parse(&file(&["t | y"], &rows, "\n"));
    assert_eq!(p.diagnostics.delimiter, Delimiter::Other(" | ".into()));
    assert_eq!(p.z_s[7], 0.43);
}
