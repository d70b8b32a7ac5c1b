//! Splitting text into lines at CRLF, LF or a bare CR, numbering them from 1 and noting
//! which line ends were seen.

use serde::Serialize;

/// The line ends found in the part of the file that was read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LineEnding {
    Crlf,
    Lf,
    Cr,
    /// More than one kind.
    Mixed,
    /// A single line without a terminator.
    None,
}

/// Iterator over `(line number, line without its terminator)`.
pub struct Lines<'a> {
    rest: &'a str,
    number: usize,
    crlf: bool,
    lf: bool,
    cr: bool,
}

impl<'a> Lines<'a> {
    pub fn new(text: &'a str) -> Self {
        Self {
            rest: text,
            number: 0,
            crlf: false,
            lf: false,
            cr: false,
        }
    }

    /// Summary of the terminators met so far.
    pub fn ending(&self) -> LineEnding {
        match (self.crlf, self.lf, self.cr) {
            (false, false, false) => LineEnding::None,
            (true, false, false) => LineEnding::Crlf,
            (false, true, false) => LineEnding::Lf,
            (false, false, true) => LineEnding::Cr,
            _ => LineEnding::Mixed,
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a str);

    fn next(&mut self) -> Option<Self::Item> {
        if self.rest.is_empty() {
            return None;
        }
        self.number += 1;
        let bytes = self.rest.as_bytes();
        let Some(end) = bytes.iter().position(|&b| b == b'\n' || b == b'\r') else {
            let line = self.rest;
            self.rest = "";
            return Some((self.number, line));
        };
        let line = &self.rest[..end];
        let skip = if bytes[end] == b'\n' {
            self.lf = true;
            1
        } else if bytes.get(end + 1) == Some(&b'\n') {
            self.crlf = true;
            2
        } else {
            self.cr = true;
            1
        };
        self.rest = &self.rest[end + skip..];
        Some((self.number, line))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(text: &str) -> (Vec<(usize, &str)>, LineEnding) {
        let mut lines = Lines::new(text);
        let collected = lines.by_ref().collect();
        (collected, lines.ending())
    }

    #[test]
    fn splits_crlf_lf_and_bare_cr_alike() {
        for (text, ending) in [
            ("a\r\nb\r\n", LineEnding::Crlf),
            ("a\nb\n", LineEnding::Lf),
            ("a\rb\r", LineEnding::Cr),
        ] {
            assert_eq!(split(text), (vec![(1, "a"), (2, "b")], ending), "{text:?}");
        }
    }

    #[test]
    fn keeps_empty_lines_and_a_last_line_without_terminator() {
        let (lines, ending) = split("a\n\r\nb");
        assert_eq!(lines, vec![(1, "a"), (2, ""), (3, "b")]);
        assert_eq!(ending, LineEnding::Mixed);
    }

    #[test]
    fn reports_none_for_a_single_unterminated_line() {
        assert_eq!(split("t x y"), (vec![(1, "t x y")], LineEnding::None));
    }
}
