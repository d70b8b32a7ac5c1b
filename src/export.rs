//! Text renderings of sample columns (pure): columnar JSON and CSV.
//!
//! Columnar JSON is `{"t": [...], "z_s": [...]}`, the data shape of uPlot. CSV has a header
//! row of channel names and one row per sample. Numbers are written in the shortest form
//! that reads back to the same f64; a non-finite value (never stored, but a derived value
//! could overflow) is written as `null` in JSON and left empty in CSV.
//!
//! CSV text cells (headers, names, tags) are defused for spreadsheets: a cell starting
//! with `=`, `+`, `-`, `@`, a tab or a carriage return gets a leading `'` so it cannot run
//! as a formula. Numbers are never touched (`-0.5` is a number, not a formula), and a cell
//! holding the delimiter, a quote or a line break is quoted.

use std::fmt::Write as _;

/// A named column of values.
pub type Column<'a> = (&'a str, &'a [f64]);

fn push_number(out: &mut String, buf: &mut ryu::Buffer, v: f64, missing: &str) {
    if v.is_finite() {
        out.push_str(buf.format_finite(v));
    } else {
        out.push_str(missing);
    }
}

/// A text cell safe in a spreadsheet: formula triggers defused, special characters quoted.
#[must_use]
pub fn csv_text_cell(text: &str) -> String {
    let defused = if text.starts_with(['=', '+', '-', '@', '\t', '\r']) {
        format!("'{text}")
    } else {
        text.to_string()
    };
    if defused.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", defused.replace('"', "\"\""))
    } else {
        defused
    }
}

/// The header row of names, defused, with its line break.
fn header_row<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let mut row = names.map(csv_text_cell).collect::<Vec<_>>().join(",");
    row.push('\n');
    row
}

/// One cell of a CSV table of records.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell<'a> {
    /// Text, defused and quoted by [`csv_text_cell`].
    Text(std::borrow::Cow<'a, str>),
    /// A number in its shortest exact form; empty when absent or not finite.
    Number(Option<f64>),
    /// A count, written as an integer (`2`, not `2.0`); empty when absent.
    Count(Option<usize>),
}

/// CSV of records: a header row, then one row of cells per record.
#[must_use]
pub fn records_csv<'a>(header: &[&str], rows: impl IntoIterator<Item = Vec<Cell<'a>>>) -> String {
    let mut out = header_row(header.iter().copied());
    let mut buf = ryu::Buffer::new();
    for row in rows {
        for (i, cell) in row.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            match cell {
                Cell::Text(text) => out.push_str(&csv_text_cell(text)),
                Cell::Number(v) => push_number(&mut out, &mut buf, v.unwrap_or(f64::NAN), ""),
                Cell::Count(Some(n)) => out.push_str(&n.to_string()),
                Cell::Count(None) => {}
            }
        }
        out.push('\n');
    }
    out
}

/// Columnar JSON of the columns, in the given order.
#[must_use]
pub fn columns_json(columns: &[Column<'_>]) -> String {
    let n: usize = columns.iter().map(|(_, v)| v.len()).sum();
    let mut out = String::with_capacity(16 + n * 22);
    out.push('{');
    let mut buf = ryu::Buffer::new();
    for (i, (name, values)) in columns.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{}:[", serde_json::Value::from(*name));
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            push_number(&mut out, &mut buf, *v, "null");
        }
        out.push(']');
    }
    out.push('}');
    out
}

/// CSV of the columns (all of the first column's length; shorter ones leave cells empty).
#[must_use]
pub fn columns_csv(columns: &[Column<'_>]) -> String {
    let n = columns.first().map_or(0, |(_, v)| v.len());
    let mut out = String::with_capacity(64 + n * columns.len() * 22);
    out.push_str(&header_row(columns.iter().map(|(name, _)| *name)));
    let mut buf = ryu::Buffer::new();
    for k in 0..n {
        for (i, (_, values)) in columns.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            if let Some(v) = values.get(k) {
                push_number(&mut out, &mut buf, *v, "");
            }
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_is_columnar_and_reads_back_exactly() {
        let t = [0.0, 0.001];
        let z = [1.0 / 3.0, f64::NAN];
        let text = columns_json(&[("t", &t), ("z_s", &z)]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["z_s"][0].as_f64(), Some(1.0 / 3.0));
        assert!(v["z_s"][1].is_null());
    }

    #[test]
    fn csv_headers_cannot_run_as_formulas_but_negative_numbers_stay_numbers() {
        let v = [-0.5];
        let text = columns_csv(&[("=HYPERLINK(\"x\")", &v), ("@sum", &v), ("z_s", &v)]);
        assert_eq!(
            text,
            "\"'=HYPERLINK(\"\"x\"\")\",'@sum,z_s\n-0.5,-0.5,-0.5\n"
        );
    }

    #[test]
    fn text_cells_starting_with_a_tab_or_carriage_return_are_defused_too() {
        assert_eq!(csv_text_cell("\tcmd"), "'\tcmd");
        assert_eq!(csv_text_cell("\rcmd"), "\"'\rcmd\"");
        assert_eq!(csv_text_cell("plain text"), "plain text");
    }

    #[test]
    fn records_mix_defused_text_and_exact_numbers() {
        let text = records_csv(
            &["name", "k_s"],
            [
                vec![Cell::Text("+1".into()), Cell::Number(Some(-200.0))],
                vec![Cell::Text("a,b".into()), Cell::Number(None)],
            ],
        );
        assert_eq!(text, "name,k_s\n'+1,-200.0\n\"a,b\",\n");
    }

    #[test]
    fn every_channel_name_is_a_safe_csv_header_as_it_is() {
        for c in crate::model::channels::Channel::ALL {
            assert_eq!(csv_text_cell(c.name()), c.name());
        }
    }

    #[test]
    fn csv_has_a_header_and_a_row_per_sample() {
        let t = [0.0, 0.5];
        let z = [1.5, -2.0];
        assert_eq!(
            columns_csv(&[("t", &t), ("z_s", &z)]),
            "t,z_s\n0.0,1.5\n0.5,-2.0\n"
        );
    }
}
