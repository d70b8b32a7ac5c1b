//! The field delimiter: recognising it in the column-name row and splitting lines by it.
//!
//! Tracker never quotes and writes exactly one delimiter per cell, so fields are split
//! at every occurrence; runs are never collapsed (with Space, two spaces in a row are an
//! empty cell).

use serde::{Serialize, Serializer};

/// One of Tracker's built-in delimiters, or a user-defined string.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Delimiter {
    Tab,
    Comma,
    Semicolon,
    Space,
    Other(String),
}

impl Delimiter {
    /// Recognises the delimiter from the text that separates the time column's name
    /// from the next column name. A run of one repeated built-in character counts as
    /// that character (an empty column name in between); spaces around a built-in
    /// delimiter are tolerated. Returns `None` for an empty run.
    pub fn from_separator(run: &str) -> Option<Self> {
        let first = run.chars().next()?;
        let builtin = |c: char| match c {
            '\t' => Some(Self::Tab),
            ';' => Some(Self::Semicolon),
            ',' => Some(Self::Comma),
            ' ' => Some(Self::Space),
            _ => None,
        };
        if run.chars().all(|c| c == first)
            && let Some(d) = builtin(first)
        {
            return Some(d);
        }
        ['\t', ';', ',']
            .into_iter()
            .find(|&c| run.contains(c))
            .and_then(builtin)
            .or_else(|| Some(Self::Other(run.to_owned())))
    }

    /// The delimiter text.
    pub fn as_str(&self) -> &str {
        match self {
            Self::Tab => "\t",
            Self::Comma => ",",
            Self::Semicolon => ";",
            Self::Space => " ",
            Self::Other(s) => s,
        }
    }

    /// Name used in diagnostics: `tab`, `comma`, `semicolon`, `space`, or the
    /// user-defined string itself.
    pub fn name(&self) -> &str {
        match self {
            Self::Tab => "tab",
            Self::Comma => "comma",
            Self::Semicolon => "semicolon",
            Self::Space => "space",
            Self::Other(s) => s,
        }
    }

    /// The fields of `line`, untrimmed, in order.
    pub fn fields<'a>(&'a self, line: &'a str) -> Fields<'a> {
        Fields {
            rest: Some(line),
            delimiter: self.as_str(),
        }
    }
}

impl Serialize for Delimiter {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// Iterator returned by [`Delimiter::fields`].
pub struct Fields<'a> {
    rest: Option<&'a str>,
    delimiter: &'a str,
}

impl<'a> Iterator for Fields<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let rest = self.rest?;
        let found = match self.delimiter.as_bytes() {
            [single] => rest.bytes().position(|b| b == *single),
            _ => rest.find(self.delimiter),
        };
        match found {
            Some(at) => {
                self.rest = Some(&rest[at + self.delimiter.len()..]);
                Some(&rest[..at])
            }
            None => {
                self.rest = None;
                Some(rest)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recognises_the_builtin_delimiters() {
        assert_eq!(Delimiter::from_separator("\t"), Some(Delimiter::Tab));
        assert_eq!(Delimiter::from_separator(";"), Some(Delimiter::Semicolon));
        assert_eq!(Delimiter::from_separator(","), Some(Delimiter::Comma));
        assert_eq!(Delimiter::from_separator(" "), Some(Delimiter::Space));
        assert_eq!(Delimiter::from_separator("\t\t"), Some(Delimiter::Tab));
        assert_eq!(Delimiter::from_separator("; "), Some(Delimiter::Semicolon));
        assert_eq!(Delimiter::from_separator(""), None);
    }

    #[test]
    fn keeps_a_custom_delimiter_string() {
        let d = Delimiter::from_separator("::").unwrap();
        assert_eq!(d, Delimiter::Other("::".into()));
        assert_eq!(d.fields("1::2::").collect::<Vec<_>>(), ["1", "2", ""]);
        assert_eq!(d.name(), "::");
    }

    #[test]
    fn space_delimited_empty_cells_are_not_collapsed() {
        let fields: Vec<_> = Delimiter::Space.fields("0.000  0.550 ").collect();
        assert_eq!(fields, ["0.000", "", "0.550", ""]);
    }

    #[test]
    fn a_line_without_delimiter_is_one_field() {
        assert_eq!(
            Delimiter::Tab.fields("mass_A").collect::<Vec<_>>(),
            ["mass_A"]
        );
        assert_eq!(Delimiter::Tab.fields("").collect::<Vec<_>>(), [""]);
    }
}
