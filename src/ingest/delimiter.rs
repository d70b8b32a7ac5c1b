//! The field delimiter: recognising it in the column-name row and splitting lines by it.
//!
//! Tracker never quotes and writes exactly one delimiter per cell, so fields are split
//! at every occurrence; with Space, two spaces in a row are an empty cell.
//!
//! Older Tracker exports (and hand-tidied files) instead align their columns with runs of
//! spaces: `t                y` over `3.333333333E-2    4.877942062E-3`. A column-name row
//! whose names are separated by two spaces or more is read that way
//! ([`Delimiter::AlignedSpaces`]): every run of spaces is one delimiter, and leading or
//! trailing spaces separate nothing. An empty cell cannot be written in such a file (it
//! would only widen a run), so a short row's values belong to its first columns.

use serde::{Serialize, Serializer};

/// One of Tracker's built-in delimiters, or a user-defined string.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Delimiter {
    Tab,
    Comma,
    Semicolon,
    Space,
    /// Columns aligned with runs of spaces: each run is one delimiter.
    AlignedSpaces,
    Other(String),
}

impl Delimiter {
    /// Recognises the delimiter from the text that separates the time column's name
    /// from the next column name. Two spaces or more are [`Self::AlignedSpaces`]
    /// (Tracker's Space delimiter never leaves a column name empty); a run of another
    /// repeated built-in character counts as that character (an empty column name in
    /// between); spaces around a built-in delimiter are tolerated. Returns `None` for an
    /// empty run.
    pub fn from_separator(run: &str) -> Option<Self> {
        let first = run.chars().next()?;
        if run.len() >= 2 && run.bytes().all(|b| b == b' ') {
            return Some(Self::AlignedSpaces);
        }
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
            Self::Space | Self::AlignedSpaces => " ",
            Self::Other(s) => s,
        }
    }

    /// Whether a field may hold spaces that belong to it (a name like `mass A`): not
    /// with either space delimiter.
    pub fn splits_at_spaces(&self) -> bool {
        matches!(self, Self::Space | Self::AlignedSpaces)
    }

    /// Name used in diagnostics: `tab`, `comma`, `semicolon`, `space`, `aligned_spaces`,
    /// or the user-defined string itself.
    pub fn name(&self) -> &str {
        match self {
            Self::Tab => "tab",
            Self::Comma => "comma",
            Self::Semicolon => "semicolon",
            Self::Space => "space",
            Self::AlignedSpaces => "aligned_spaces",
            Self::Other(s) => s,
        }
    }

    /// The fields of `line`, untrimmed, in order (for [`Self::AlignedSpaces`], the
    /// non-empty runs between spaces).
    pub fn fields<'a>(&'a self, line: &'a str) -> Fields<'a> {
        Fields {
            rest: Some(line),
            delimiter: self.as_str(),
            collapse: *self == Self::AlignedSpaces,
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
    /// Skip the empty fields between repeated delimiters.
    collapse: bool,
}

impl<'a> Iterator for Fields<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        loop {
            let field = self.split_once()?;
            if !(self.collapse && field.is_empty()) {
                return Some(field);
            }
        }
    }
}

impl<'a> Fields<'a> {
    fn split_once(&mut self) -> Option<&'a str> {
        let rest = self.rest?;
        let found = match self.delimiter.as_bytes() {
            [single] => rest.bytes().position(|b| b == *single),
            // `str::find` prepares its search in time linear in the delimiter, even when
            // the rest of the line is too short to hold it: a long custom delimiter would
            // make every short row (a bare time, a text cell) cost its whole length.
            _ if rest.len() < self.delimiter.len() => None,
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
    fn runs_of_spaces_in_the_column_row_mean_aligned_columns() {
        let d = Delimiter::from_separator("                ").unwrap();
        assert_eq!(d, Delimiter::AlignedSpaces);
        assert_eq!(d.name(), "aligned_spaces");
        let fields: Vec<_> = d.fields("  3.333333333E-2    4.877942062E-3 ").collect();
        assert_eq!(fields, ["3.333333333E-2", "4.877942062E-3"]);
        assert_eq!(d.fields("   ").count(), 0);
    }

    #[test]
    fn short_rows_do_not_pay_for_a_long_delimiter() {
        // Found by fuzzing (a generated export scaled up): with a 100 kB custom delimiter,
        // 20 000 rows holding a bare time took 9 s in a debug build, each row preparing a
        // search for the whole delimiter; a 10 MB upload could take tens of minutes. Now a row
        // shorter than the delimiter is one field at once.
        let d = Delimiter::Other(":".repeat(100_000));
        let start = std::time::Instant::now();
        for _ in 0..20_000 {
            assert_eq!(d.fields("0.017").collect::<Vec<_>>(), ["0.017"]);
        }
        let elapsed = start.elapsed();
        assert!(
            elapsed.as_secs_f64() < 2.0,
            "{elapsed:?} for 20 000 short rows"
        );
        let line = format!("1{0}2{0}", d.as_str());
        assert_eq!(d.fields(&line).collect::<Vec<_>>(), ["1", "2", ""]);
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
