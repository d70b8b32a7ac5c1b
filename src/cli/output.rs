//! What the commands share: reading a JSON spec file with error locations, writing a
//! result, the output formats and progress bars on standard error.

use crate::export::{Column, CsvFormat, columns_csv, columns_json};
use crate::wire::parse_json;
use clap::ValueEnum;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum OutputFormat {
    Csv,
    Json,
}

pub(super) fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    parse_file(path, &read_file(path)?)
}

/// The bytes of a spec file.
pub(super) fn read_file(path: &Path) -> anyhow::Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))
}

/// The bytes of the spec file `path` as `T`, errors named after the file.
pub(super) fn parse_file<T: serde::de::DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
) -> anyhow::Result<T> {
    parse_json(bytes).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

pub(super) fn write_output(out: Option<&PathBuf>, text: &str) -> anyhow::Result<()> {
    match out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display())),
        None => {
            std::io::stdout().write_all(text.as_bytes())?;
            Ok(())
        }
    }
}

/// Renders columns in `format`.
pub(super) fn columns(format: OutputFormat, columns: &[Column<'_>]) -> String {
    match format {
        OutputFormat::Json => columns_json(columns),
        OutputFormat::Csv => columns_csv(columns, CsvFormat::default()),
    }
}

pub(super) fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {percent:>3}% eta {eta}",
    ) {
        bar.set_style(style);
    }
    bar.set_message(what.to_string());
    bar
}
