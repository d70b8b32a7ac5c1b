//! Field-level validation errors shared by every request the core accepts.
//!
//! Each error names the JSON pointer (RFC 6901) of the offending field, relative to the
//! request body, so the API can answer `422` with `pointer` and the CLI can print the path.

use std::fmt;

/// One invalid field: where it is and what is wrong with it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FieldError {
    /// JSON pointer of the field, e.g. `/params/k_s`.
    pub pointer: String,
    /// What is wrong, in words a student can act on.
    pub message: String,
}

/// `message` prefixed with the pointer it is about: `/params: missing field `m_u``, or the
/// message alone for the body itself (pointer `""`).
#[must_use]
pub fn at_pointer(pointer: &str, message: &str) -> String {
    if pointer.is_empty() {
        message.to_string()
    } else {
        format!("{pointer}: {message}")
    }
}

impl FieldError {
    #[must_use]
    pub fn new(pointer: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            pointer: pointer.into(),
            message: message.into(),
        }
    }
}

/// All the invalid fields of one request, in the order they were found (never empty).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ValidationError {
    pub errors: Vec<FieldError>,
}

/// One line for several field messages: each [`at_pointer`], joined by `; `.
#[must_use]
pub fn summary<'a>(fields: impl IntoIterator<Item = (&'a str, &'a str)>) -> String {
    let parts: Vec<String> = fields
        .into_iter()
        .map(|(pointer, message)| at_pointer(pointer, message))
        .collect();
    parts.join("; ")
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&summary(
            self.errors
                .iter()
                .map(|e| (e.pointer.as_str(), e.message.as_str())),
        ))
    }
}

impl ValidationError {
    #[must_use]
    pub fn single(pointer: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            errors: vec![FieldError::new(pointer, message)],
        }
    }

    /// Pointer of the first invalid field.
    #[must_use]
    pub fn pointer(&self) -> &str {
        self.errors.first().map_or("", |e| e.pointer.as_str())
    }
}

/// Collects field errors under a pointer prefix while a request is being checked.
#[derive(Debug, Default)]
pub struct Checker {
    errors: Vec<FieldError>,
}

impl Checker {
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    pub fn push(&mut self, pointer: impl Into<String>, message: impl Into<String>) {
        self.errors.push(FieldError::new(pointer, message));
    }

    /// Requires a finite value strictly greater than zero.
    pub fn positive(&mut self, pointer: &str, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.push(pointer, format!("must be a finite number > 0, got {value}"));
        }
    }

    /// Requires a finite value greater than or equal to zero.
    pub fn non_negative(&mut self, pointer: &str, value: f64) {
        if !(value.is_finite() && value >= 0.0) {
            self.push(
                pointer,
                format!("must be a finite number >= 0, got {value}"),
            );
        }
    }

    /// Requires a finite value.
    pub fn finite(&mut self, pointer: &str, value: f64) {
        if !value.is_finite() {
            self.push(pointer, format!("must be a finite number, got {value}"));
        }
    }

    /// Requires a finite value within `[lo, hi]`.
    pub fn within(&mut self, pointer: &str, value: f64, lo: f64, hi: f64) {
        if !(value.is_finite() && value >= lo && value <= hi) {
            self.push(
                pointer,
                format!("must be between {lo} and {hi}, got {value}"),
            );
        }
    }

    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.errors.is_empty()
    }

    /// Ends the check: `Ok(value)` when nothing was wrong.
    ///
    /// # Errors
    /// Every field error collected so far.
    pub fn finish<T>(self, value: T) -> Result<T, ValidationError> {
        if self.errors.is_empty() {
            Ok(value)
        } else {
            Err(ValidationError {
                errors: self.errors,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_problem_of_the_whole_body_reads_without_a_pointer() {
        let e = ValidationError {
            errors: vec![
                FieldError::new("", "missing field `sample_rate_hz`"),
                FieldError::new("/params/k_s", "must be > 0"),
            ],
        };
        assert_eq!(
            e.to_string(),
            "missing field `sample_rate_hz`; /params/k_s: must be > 0"
        );
    }
}
