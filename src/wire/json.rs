//! Reading JSON request bodies with precise error locations (pure).
//!
//! Syntax errors keep their line and column; data errors (wrong type, unknown field,
//! missing field, an array where an object belongs) keep the JSON pointer of the field at
//! fault.

use super::objects::Objects;
use crate::model::validation::at_pointer;
use serde::de::DeserializeOwned;

/// Why a JSON body could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JsonError {
    /// Not JSON at all (or a number JSON cannot hold, such as `NaN` or `1e400`).
    #[error("malformed JSON at line {line}, column {column}: {message}")]
    Syntax {
        message: String,
        line: usize,
        column: usize,
    },
    /// Well-formed JSON of the wrong shape, at `pointer` (`""` for the body itself, as
    /// for a missing field of the top level).
    #[error("{}", at_pointer(pointer, message))]
    Data { pointer: String, message: String },
}

/// JSON pointer (RFC 6901) of a serde path, `""` for the root.
#[must_use]
pub fn pointer_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        out.push('/');
        match segment {
            Segment::Seq { index } => out.push_str(&index.to_string()),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                out.push_str(&key.replace('~', "~0").replace('/', "~1"));
            }
            Segment::Unknown => out.push('?'),
        }
    }
    out
}

/// Deserialises `bytes` into `T`, locating any error. Every struct of `T` must be written
/// as a JSON object ([`Objects`]), never as an array of its values.
///
/// # Errors
/// [`JsonError::Syntax`] for malformed input, [`JsonError::Data`] for a wrong shape.
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, JsonError> {
    let de = &mut serde_json::Deserializer::from_slice(bytes);
    match serde_path_to_error::deserialize(Objects(&mut *de)) {
        Ok(v) => match de.end() {
            Ok(()) => Ok(v),
            Err(e) => Err(JsonError::Syntax {
                message: strip_position(&e.to_string()),
                line: e.line(),
                column: e.column(),
            }),
        },
        Err(e) => {
            let pointer = pointer_of(e.path());
            let inner = e.into_inner();
            if inner.is_data() {
                Err(JsonError::Data {
                    pointer,
                    message: strip_position(&inner.to_string()),
                })
            } else {
                Err(JsonError::Syntax {
                    message: strip_position(&inner.to_string()),
                    line: inner.line(),
                    column: inner.column(),
                })
            }
        }
    }
}

/// serde_json appends " at line L column C"; the caller reports those separately.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        inner: Inner,
    }
    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        k_s: f64,
    }

    #[test]
    fn wrong_type_reports_the_field_pointer() {
        let err = parse_json::<Outer>(br#"{"inner": {"k_s": "x"}}"#).unwrap_err();
        assert!(matches!(err, JsonError::Data { ref pointer, .. } if pointer == "/inner/k_s"));
    }

    #[test]
    fn nan_and_huge_numbers_are_syntax_errors() {
        for body in [
            &br#"{"inner": {"k_s": NaN}}"#[..],
            br#"{"inner": {"k_s": 1e400}}"#,
        ] {
            let err = parse_json::<Outer>(body).unwrap_err();
            assert!(matches!(err, JsonError::Syntax { line: 1, .. }), "{err:?}");
        }
    }

    #[test]
    fn a_struct_written_as_an_array_points_at_its_value() {
        let err = parse_json::<Outer>(br#"{"inner": [1]}"#).unwrap_err();
        assert!(
            matches!(err, JsonError::Data { ref pointer, ref message }
                if pointer == "/inner" && message.contains("a JSON object")),
            "{err:?}"
        );
        let err = parse_json::<Outer>(br#"[{"k_s": 1}]"#).unwrap_err();
        assert!(matches!(err, JsonError::Data { ref pointer, .. } if pointer.is_empty()));
    }

    #[test]
    fn text_after_the_document_is_a_syntax_error() {
        let err = parse_json::<Outer>(br#"{"inner": {"k_s": 1}} {"#).unwrap_err();
        assert!(
            matches!(
                err,
                JsonError::Syntax {
                    line: 1,
                    column: 23,
                    ..
                }
            ),
            "{err:?}"
        );
    }

    #[test]
    fn unknown_field_is_a_data_error() {
        let err = parse_json::<Outer>(br#"{"inner": {"k_s": 1, "k_z": 2}}"#).unwrap_err();
        assert!(matches!(err, JsonError::Data { ref message, .. } if message.contains("k_z")));
    }
}
