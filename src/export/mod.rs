//! Text renderings of tables (pure): columnar JSON of sample columns ([`json`]), and CSV
//! in the dialect a spreadsheet expects ([`csv`]), from columns or from records.

pub mod chunks;
pub mod csv;
pub mod json;

pub use chunks::{CsvChunks, JsonChunks};
pub use csv::{Cell, CsvFormat, CsvWriter, columns_csv, records_csv};
pub use json::columns_json;

/// A named column of values.
pub type Column<'a> = (&'a str, &'a [f64]);
