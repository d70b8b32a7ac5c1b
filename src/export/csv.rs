//! CSV in the two dialects spreadsheets read (pure): every CSV the server and the command
//! line write goes through [`CsvWriter`].
//!
//! - [`CsvFormat::DecimalPoint`] (the default): `1.5,2`, cells separated by commas.
//! - [`CsvFormat::DecimalComma`]: `1,5;2`, cells separated by semicolons, the numbers
//!   with a decimal comma, as spreadsheets set to Portuguese (Brazil) and most European
//!   languages open a `.csv`.
//!
//! Numbers are written in the shortest form that reads back to the same f64 (`0.5`,
//! `1e-7`), with the format's decimal separator; a missing or non-finite value is an
//! empty cell. Text cells (headers, names, tags) are defused for spreadsheets: a cell
//! starting with `=`, `+`, `-`, `@`, a tab or a carriage return gets a leading `'` so it
//! cannot run as a formula; numbers are never touched (`-0.5` is a number, not a
//! formula). A text cell holding the format's delimiter, a quote or a line break is
//! quoted, its quotes doubled.

use super::Column;
use super::chunks::CsvChunks;

/// The dialect of a CSV file: its decimal separator and the delimiter that goes with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CsvFormat {
    /// A decimal point, cells separated by commas.
    #[default]
    DecimalPoint,
    /// A decimal comma, cells separated by semicolons.
    DecimalComma,
}

impl CsvFormat {
    /// The format named by the value of a `decimal` parameter: `point` or `comma`.
    #[must_use]
    pub fn from_decimal(value: &str) -> Option<Self> {
        match value {
            "point" => Some(Self::DecimalPoint),
            "comma" => Some(Self::DecimalComma),
            _ => None,
        }
    }

    /// What separates two cells of a row.
    #[must_use]
    pub fn delimiter(self) -> char {
        match self {
            Self::DecimalPoint => ',',
            Self::DecimalComma => ';',
        }
    }

    /// What separates the whole part of a number from its fraction.
    #[must_use]
    pub fn decimal_separator(self) -> char {
        match self {
            Self::DecimalPoint => '.',
            Self::DecimalComma => ',',
        }
    }
}

/// One cell of a CSV table of records.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell<'a> {
    /// Text, defused and quoted as needed.
    Text(std::borrow::Cow<'a, str>),
    /// A number in its shortest exact form; empty when absent or not finite.
    Number(Option<f64>),
    /// A count, written as an integer (`2`, not `2.0`); empty when absent.
    Count(Option<usize>),
}

/// Writes a CSV table row by row, cell by cell, in one format. Every row ends with `\n`.
pub struct CsvWriter {
    format: CsvFormat,
    out: String,
    numbers: zmij::Buffer,
    /// Whether the current row has a cell yet.
    in_row: bool,
}

impl CsvWriter {
    #[must_use]
    pub fn new(format: CsvFormat) -> Self {
        Self::with_capacity(format, 0)
    }

    /// A writer whose text starts with room for `bytes`.
    #[must_use]
    pub fn with_capacity(format: CsvFormat, bytes: usize) -> Self {
        Self {
            format,
            out: String::with_capacity(bytes),
            numbers: zmij::Buffer::new(),
            in_row: false,
        }
    }

    /// Starts a cell: the delimiter before every cell but a row's first.
    fn start_cell(&mut self) {
        if self.in_row {
            self.out.push(self.format.delimiter());
        }
        self.in_row = true;
    }

    /// A text cell, defused for spreadsheets and quoted where it holds the delimiter, a
    /// quote or a line break.
    pub fn text(&mut self, text: &str) {
        self.start_cell();
        let defuse = text.starts_with(['=', '+', '-', '@', '\t', '\r']);
        let quote = text.contains([self.format.delimiter(), '"', '\n', '\r']);
        if quote {
            self.out.push('"');
        }
        if defuse {
            self.out.push('\'');
        }
        if quote {
            self.out.push_str(&text.replace('"', "\"\""));
            self.out.push('"');
        } else {
            self.out.push_str(text);
        }
    }

    /// A number cell; empty for a missing or non-finite value.
    pub fn number(&mut self, value: Option<f64>) {
        self.start_cell();
        let Some(value) = value.filter(|v| v.is_finite()) else {
            return;
        };
        let text = self.numbers.format_finite(value);
        match self.format.decimal_separator() {
            '.' => self.out.push_str(text),
            separator => self
                .out
                .extend(text.chars().map(|c| if c == '.' { separator } else { c })),
        }
    }

    /// A count cell; empty when absent.
    pub fn count(&mut self, value: Option<usize>) {
        self.start_cell();
        if let Some(n) = value {
            self.out.push_str(&n.to_string());
        }
    }

    /// A cell of a record.
    pub fn cell(&mut self, cell: &Cell<'_>) {
        match cell {
            Cell::Text(text) => self.text(text),
            Cell::Number(v) => self.number(*v),
            Cell::Count(n) => self.count(*n),
        }
    }

    /// A row of text cells (a header).
    pub fn text_row<'a>(&mut self, cells: impl IntoIterator<Item = &'a str>) {
        for cell in cells {
            self.text(cell);
        }
        self.end_row();
    }

    /// Ends the current row.
    pub fn end_row(&mut self) {
        self.out.push('\n');
        self.in_row = false;
    }

    /// Bytes written so far.
    #[must_use]
    pub fn len(&self) -> usize {
        self.out.len()
    }

    /// Whether nothing is written yet.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.out.is_empty()
    }

    /// The text written.
    #[must_use]
    pub fn finish(self) -> String {
        self.out
    }
}

/// CSV of records: a header row, then one row of cells per record.
#[must_use]
pub fn records_csv<'a>(
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<Cell<'a>>>,
    format: CsvFormat,
) -> String {
    let mut csv = CsvWriter::new(format);
    csv.text_row(header.iter().copied());
    for row in rows {
        for cell in &row {
            csv.cell(cell);
        }
        csv.end_row();
    }
    csv.finish()
}

/// CSV of the columns (all of the first column's length; shorter ones leave cells empty).
#[must_use]
pub fn columns_csv(columns: &[Column<'_>], format: CsvFormat) -> String {
    CsvChunks::new(columns.to_vec(), format).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const POINT: CsvFormat = CsvFormat::DecimalPoint;
    const COMMA: CsvFormat = CsvFormat::DecimalComma;

    fn text_cell(text: &str, format: CsvFormat) -> String {
        let mut csv = CsvWriter::new(format);
        csv.text(text);
        csv.finish()
    }

    #[test]
    fn csv_headers_cannot_run_as_formulas_but_negative_numbers_stay_numbers() {
        let v = [-0.5];
        let text = columns_csv(
            &[("=HYPERLINK(\"x\")", &v), ("@sum", &v), ("z_s", &v)],
            POINT,
        );
        assert_eq!(
            text,
            "\"'=HYPERLINK(\"\"x\"\")\",'@sum,z_s\n-0.5,-0.5,-0.5\n"
        );
        let text = columns_csv(&[("=SUM(A1;A2)", &v), ("z_s", &v)], COMMA);
        assert_eq!(text, "\"'=SUM(A1;A2)\";z_s\n-0,5;-0,5\n");
    }

    #[test]
    fn text_cells_starting_with_a_tab_or_carriage_return_are_defused_too() {
        assert_eq!(text_cell("\tcmd", POINT), "'\tcmd");
        assert_eq!(text_cell("\rcmd", POINT), "\"'\rcmd\"");
        assert_eq!(text_cell("plain text", POINT), "plain text");
    }

    #[test]
    fn a_cell_is_quoted_for_the_delimiter_of_its_format() {
        assert_eq!(text_cell("a,b", POINT), "\"a,b\"");
        assert_eq!(text_cell("a,b", COMMA), "a,b");
        assert_eq!(text_cell("a;b", POINT), "a;b");
        assert_eq!(text_cell("a;b", COMMA), "\"a;b\"");
        for format in [POINT, COMMA] {
            assert_eq!(text_cell("say \"hi\"", format), "\"say \"\"hi\"\"\"");
            assert_eq!(text_cell("two\nlines", format), "\"two\nlines\"");
        }
    }

    #[test]
    fn records_mix_defused_text_and_exact_numbers() {
        let rows = || {
            [
                vec![
                    Cell::Text("+1".into()),
                    Cell::Number(Some(-200.0)),
                    Cell::Count(Some(3)),
                ],
                vec![
                    Cell::Text("a,b;c".into()),
                    Cell::Number(None),
                    Cell::Count(None),
                ],
            ]
        };
        assert_eq!(
            records_csv(&["name", "k_s", "n"], rows(), POINT),
            "name,k_s,n\n'+1,-200.0,3\n\"a,b;c\",,\n"
        );
        assert_eq!(
            records_csv(&["name", "k_s", "n"], rows(), COMMA),
            "name;k_s;n\n'+1;-200,0;3\n\"a,b;c\";;\n"
        );
    }

    #[test]
    fn numbers_read_back_exactly_in_both_formats() {
        let values = [1.0 / 3.0, -2.5e-7, 6.02e23, 0.0, 12345.678];
        for format in [POINT, COMMA] {
            let text = columns_csv(&[("x", &values)], format);
            let read: Vec<f64> = text
                .lines()
                .skip(1)
                .map(|cell| {
                    cell.replace(format.decimal_separator(), ".")
                        .parse()
                        .unwrap()
                })
                .collect();
            assert_eq!(read, values, "{format:?}");
        }
    }

    #[test]
    fn every_channel_name_is_a_safe_csv_header_as_it_is() {
        for c in crate::model::channels::Channel::ALL {
            for format in [POINT, COMMA] {
                assert_eq!(text_cell(c.name(), format), c.name());
            }
        }
    }

    #[test]
    fn csv_has_a_header_and_a_row_per_sample() {
        let t = [0.0, 0.5];
        let z = [1.5, -2.0];
        assert_eq!(
            columns_csv(&[("t", &t), ("z_s", &z)], POINT),
            "t,z_s\n0.0,1.5\n0.5,-2.0\n"
        );
        assert_eq!(
            columns_csv(&[("t", &t), ("z_s", &z)], COMMA),
            "t;z_s\n0,0;1,5\n0,5;-2,0\n"
        );
    }

    #[test]
    fn decimal_values_name_the_formats() {
        assert_eq!(CsvFormat::from_decimal("point"), Some(POINT));
        assert_eq!(CsvFormat::from_decimal("comma"), Some(COMMA));
        assert_eq!(CsvFormat::from_decimal("Comma"), None);
        assert_eq!(CsvFormat::default(), POINT);
    }
}
