//! Sample tables written piece by piece (pure): the text of columnar JSON or CSV as a
//! sequence of chunks of about [`CHUNK_BYTES`] each, so a large table is sent while it is
//! written and never held whole as text.
//!
//! The chunks joined are exactly [`super::columns_json`] and [`super::columns_csv`] (which
//! are built from them). Columns may be borrowed (`&[f64]`) or owned (`Vec<f64>`); owned
//! ones make a `'static` iterator a response body can hold.

use super::csv::{CsvFormat, CsvWriter};
use std::fmt::Write as _;

/// Bytes of text after which a chunk is handed out.
pub const CHUNK_BYTES: usize = 64 << 10;

/// Where a JSON writer stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum JsonAt {
    /// Before `{`.
    Start,
    /// At value `row` of column `column` (its name already written when `row > 0`).
    Value {
        column: usize,
        row: usize,
    },
    Done,
}

/// Columnar JSON (`{"t":[...],"z_s":[...]}`) in chunks. Non-finite values are `null`.
pub struct JsonChunks<N, C> {
    columns: Vec<(N, C)>,
    at: JsonAt,
    numbers: zmij::Buffer,
}

impl<N: AsRef<str>, C: AsRef<[f64]>> JsonChunks<N, C> {
    #[must_use]
    pub fn new(columns: Vec<(N, C)>) -> Self {
        Self {
            columns,
            at: JsonAt::Start,
            numbers: zmij::Buffer::new(),
        }
    }

    /// Writes from where it stands until `out` holds `limit` bytes or the table ends.
    fn write(&mut self, out: &mut String, limit: usize) {
        while out.len() < limit {
            match self.at {
                JsonAt::Start => {
                    out.push('{');
                    self.at = if self.columns.is_empty() {
                        out.push('}');
                        JsonAt::Done
                    } else {
                        JsonAt::Value { column: 0, row: 0 }
                    };
                }
                JsonAt::Value { column, row } => {
                    let (name, values) = &self.columns[column];
                    let values = values.as_ref();
                    if row == 0 {
                        if column > 0 {
                            out.push(',');
                        }
                        let _ = write!(out, "{}:[", serde_json::Value::from(name.as_ref()));
                    }
                    let end = values.len().min(row + 1024);
                    for (k, v) in values[row..end].iter().enumerate() {
                        if row + k > 0 {
                            out.push(',');
                        }
                        if v.is_finite() {
                            out.push_str(self.numbers.format_finite(*v));
                        } else {
                            out.push_str("null");
                        }
                    }
                    self.at = if end < values.len() {
                        JsonAt::Value { column, row: end }
                    } else {
                        out.push(']');
                        if column + 1 < self.columns.len() {
                            JsonAt::Value {
                                column: column + 1,
                                row: 0,
                            }
                        } else {
                            out.push('}');
                            JsonAt::Done
                        }
                    };
                }
                JsonAt::Done => return,
            }
        }
    }
}

impl<N: AsRef<str>, C: AsRef<[f64]>> Iterator for JsonChunks<N, C> {
    type Item = String;

    fn next(&mut self) -> Option<String> {
        if self.at == JsonAt::Done {
            return None;
        }
        let mut out = String::with_capacity(CHUNK_BYTES + (32 << 10));
        self.write(&mut out, CHUNK_BYTES);
        Some(out)
    }
}

/// CSV of columns in chunks: a header row, then one row per sample (all of the first
/// column's length; shorter columns leave cells empty).
pub struct CsvChunks<N, C> {
    columns: Vec<(N, C)>,
    format: CsvFormat,
    /// The next row to write; `None` before the header.
    row: Option<usize>,
}

impl<N: AsRef<str>, C: AsRef<[f64]>> CsvChunks<N, C> {
    #[must_use]
    pub fn new(columns: Vec<(N, C)>, format: CsvFormat) -> Self {
        Self {
            columns,
            format,
            row: None,
        }
    }

    fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, v)| v.as_ref().len())
    }
}

impl<N: AsRef<str>, C: AsRef<[f64]>> Iterator for CsvChunks<N, C> {
    type Item = String;

    fn next(&mut self) -> Option<String> {
        let n = self.rows();
        let mut csv = CsvWriter::with_capacity(self.format, CHUNK_BYTES + 4096);
        let mut k = match self.row {
            None => {
                csv.text_row(self.columns.iter().map(|(name, _)| name.as_ref()));
                0
            }
            Some(k) if k >= n => return None,
            Some(k) => k,
        };
        while k < n && csv.len() < CHUNK_BYTES {
            for (_, values) in &self.columns {
                csv.number(values.as_ref().get(k).copied());
            }
            csv.end_row();
            k += 1;
        }
        self.row = Some(k);
        Some(csv.finish())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(n: usize) -> Vec<(&'static str, Vec<f64>)> {
        let t: Vec<f64> = (0..n).map(|k| k as f64 / 1000.0).collect();
        let z: Vec<f64> = (0..n)
            .map(|k| {
                if k == 7 {
                    f64::NAN
                } else {
                    (k as f64).sin() / 3.0
                }
            })
            .collect();
        vec![("t", t), ("z_s", z)]
    }

    #[test]
    fn json_chunks_join_into_the_columnar_document_and_stay_bounded() {
        let columns = table(50_000);
        let chunks: Vec<String> = JsonChunks::new(columns.clone()).collect();
        assert!(chunks.len() > 10, "{} chunks", chunks.len());
        // A chunk ends after at most one run of 1024 numbers past the limit.
        assert!(chunks.iter().all(|c| c.len() < CHUNK_BYTES + 1024 * 40));
        let doc: serde_json::Value = serde_json::from_str(&chunks.concat()).unwrap();
        assert_eq!(doc["t"].as_array().unwrap().len(), 50_000);
        assert!(doc["z_s"][7].is_null());
        for k in [0, 1, 8, 49_999] {
            assert_eq!(doc["z_s"][k].as_f64(), Some(columns[1].1[k]), "{k}");
        }
        let none: Vec<(&str, Vec<f64>)> = Vec::new();
        assert_eq!(JsonChunks::new(none).collect::<String>(), "{}");
    }

    #[test]
    fn csv_chunks_end_on_row_boundaries_and_read_back() {
        let columns = table(30_000);
        let chunks: Vec<String> =
            CsvChunks::new(columns.clone(), CsvFormat::DecimalComma).collect();
        assert!(chunks.len() > 5);
        assert!(chunks.iter().all(|c| c.ends_with('\n')));
        let text = chunks.concat();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t;z_s");
        assert_eq!(lines.len(), 30_001);
        assert_eq!(lines[8], "0,007;", "a NaN is an empty cell");
        let z: f64 = lines[30_000]
            .split(';')
            .nth(1)
            .unwrap()
            .replace(',', ".")
            .parse()
            .unwrap();
        assert_eq!(z, columns[1].1[29_999]);
    }
}
