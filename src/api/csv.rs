//! CSV answers: the `decimal` parameter every CSV route takes (`point`, the default, or
//! `comma` for spreadsheets that read a decimal comma and a semicolon between cells), and
//! the download they are sent as.

use super::error::{ApiError, ApiResult};
use crate::export::CsvFormat;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

/// What the OpenAPI document says of `decimal`.
pub const DECIMAL_DESCRIPTION: &str = "CSV only: `point` (default) writes `1.5` with \
    commas between cells; `comma` writes `1,5` with semicolons between cells, as \
    spreadsheets set to Portuguese (Brazil) read it.";

/// The CSV format a `decimal` parameter names (`point` when it is absent).
///
/// # Errors
/// `invalid_parameters` naming `decimal` for any other value.
pub fn decimal(value: Option<&str>) -> ApiResult<CsvFormat> {
    value.map_or(Ok(CsvFormat::default()), |v| {
        CsvFormat::from_decimal(v)
            .ok_or_else(|| ApiError::bad_parameter("decimal", "decimal must be `point` or `comma`"))
    })
}

/// A CSV download named `filename` (which must be a plain file name).
#[must_use]
pub fn download(body: impl Into<axum::body::Body>, filename: &str) -> Response {
    let mut response = (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        )],
        body.into(),
    )
        .into_response();
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\"")) {
        response
            .headers_mut()
            .insert(header::CONTENT_DISPOSITION, v);
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_names_a_format_or_is_refused_with_its_parameter() {
        assert_eq!(decimal(None).unwrap(), CsvFormat::DecimalPoint);
        assert_eq!(decimal(Some("point")).unwrap(), CsvFormat::DecimalPoint);
        assert_eq!(decimal(Some("comma")).unwrap(), CsvFormat::DecimalComma);
        for bad in ["foo", "", "COMMA"] {
            let e = decimal(Some(bad)).unwrap_err();
            assert_eq!(e.code, "invalid_parameters");
            assert_eq!(e.extra["parameter"], "decimal", "{bad}");
        }
    }
}
