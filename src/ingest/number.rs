//! Reading one cell as a number.
//!
//! Accepted: an optional sign, digits with at most one decimal separator (`.` or `,`,
//! whichever the file uses), and an optional exponent `E`/`e` with optional sign.
//! Plain and scientific notation may alternate within a column. No grouping
//! separators, no `NaN`/`inf` words; an empty cell is a missing value.

use serde::{Serialize, Serializer};

/// The character between the integer and the fraction part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DecimalSeparator {
    #[default]
    Point,
    Comma,
}

impl DecimalSeparator {
    fn byte(self) -> u8 {
        match self {
            Self::Point => b'.',
            Self::Comma => b',',
        }
    }

    fn from_byte(b: u8) -> Self {
        if b == b',' { Self::Comma } else { Self::Point }
    }
}

impl Serialize for DecimalSeparator {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(if *self == Self::Comma { "," } else { "." })
    }
}

/// What a trimmed cell turned out to be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    Empty,
    Number {
        value: f64,
        scientific: bool,
    },
    /// `NaN`, `inf`, `∞`, or a number beyond the range of `f64`.
    NonFinite,
    /// Not a number, or a number using the other decimal separator.
    Text,
}

/// Longest numeric token accepted; Tracker's longest is about 17 characters.
const MAX_TOKEN: usize = 64;

/// The shape of a token that matched the number grammar.
struct Shape {
    separator: Option<u8>,
    scientific: bool,
    /// The value when it can be computed exactly here (see [`exact_value`]).
    exact: Option<f64>,
}

/// Powers of ten that are exact in an `f64`.
const EXACT_POWERS: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `mantissa · 10^exponent`, correctly rounded, when both factors are exact doubles (at
/// most 15 significant digits, |exponent| ≤ 22): one multiplication or division of
/// exact operands rounds correctly. Otherwise `None`, and the standard parser is used.
fn exact_value(negative: bool, mantissa: u64, significant: usize, exponent: i64) -> Option<f64> {
    if significant > 15 {
        return None;
    }
    let power = *EXACT_POWERS.get(usize::try_from(exponent.unsigned_abs()).ok()?)?;
    let m = mantissa as f64;
    let value = if exponent >= 0 { m * power } else { m / power };
    Some(if negative { -value } else { value })
}

fn shape(token: &[u8]) -> Option<Shape> {
    let negative = token.first() == Some(&b'-');
    let mut i = usize::from(matches!(token.first(), Some(b'+' | b'-')));
    let (mut mantissa, mut significant) = (0u64, 0usize);
    let mut digits = |from: usize| {
        let mut run = 0;
        while let Some(&d) = token.get(from + run).filter(|d| d.is_ascii_digit()) {
            if significant > 0 || d != b'0' {
                significant += 1;
                mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d - b'0'));
            }
            run += 1;
        }
        run
    };
    let int_digits = digits(i);
    i += int_digits;
    let mut separator = None;
    let mut frac_digits = 0;
    if let Some(&b @ (b'.' | b',')) = token.get(i) {
        separator = Some(b);
        frac_digits = digits(i + 1);
        i += 1 + frac_digits;
    }
    if int_digits + frac_digits == 0 {
        return None;
    }
    let mut exponent: i64 = 0;
    let scientific = matches!(token.get(i), Some(b'e' | b'E'));
    if scientific {
        i += 1;
        let exp_negative = token.get(i) == Some(&b'-');
        i += usize::from(matches!(token.get(i), Some(b'+' | b'-')));
        let run = token[i..].iter().take_while(|b| b.is_ascii_digit()).count();
        if run == 0 {
            return None;
        }
        for &d in &token[i..i + run] {
            exponent = (exponent * 10 + i64::from(d - b'0')).min(100_000);
        }
        if exp_negative {
            exponent = -exponent;
        }
        i += run;
    }
    (i == token.len()).then(|| Shape {
        separator,
        scientific,
        exact: exact_value(
            negative,
            mantissa,
            significant,
            exponent - frac_digits as i64,
        ),
    })
}

fn is_non_finite_word(token: &str) -> bool {
    let word = token.trim_start_matches(['+', '-']);
    ["nan", "inf", "infinity", "\u{221e}"]
        .iter()
        .any(|w| word.eq_ignore_ascii_case(w))
}

/// Parses an already trimmed cell. `decimal` is the file's separator once known; when
/// `None`, the first separator met decides and is stored.
pub fn parse_cell(token: &str, decimal: &mut Option<DecimalSeparator>) -> Cell {
    if token.is_empty() {
        return Cell::Empty;
    }
    let bytes = token.as_bytes();
    let Some(shape) = shape(bytes).filter(|_| bytes.len() <= MAX_TOKEN) else {
        return if is_non_finite_word(token) {
            Cell::NonFinite
        } else {
            Cell::Text
        };
    };
    if let Some(sep) = shape.separator {
        match *decimal {
            None => *decimal = Some(DecimalSeparator::from_byte(sep)),
            Some(d) if d.byte() != sep => return Cell::Text,
            Some(_) => {}
        }
    }
    let parsed = if let Some(value) = shape.exact {
        Some(value)
    } else if shape.separator == Some(b',') {
        let mut buf = [0u8; MAX_TOKEN];
        let buf = &mut buf[..bytes.len()];
        buf.copy_from_slice(bytes);
        buf.iter_mut()
            .filter(|b| **b == b',')
            .for_each(|b| *b = b'.');
        std::str::from_utf8(buf)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
    } else {
        token.parse::<f64>().ok()
    };
    match parsed {
        Some(value) if value.is_finite() => Cell::Number {
            value,
            scientific: shape.scientific,
        },
        Some(_) => Cell::NonFinite,
        None => Cell::Text,
    }
}

/// True for tokens that look like the fraction part of a number torn apart at a comma:
/// digits with a leading zero (`017`, `000`), or an exponent on a mantissa without a
/// separator (`957E-2`). Tracker never writes either form.
pub fn looks_like_fraction_part(token: &str) -> bool {
    let b = token.as_bytes();
    let mantissa = b.iter().take_while(|c| c.is_ascii_digit()).count();
    if mantissa == 0 {
        return false;
    }
    match b.get(mantissa) {
        None => mantissa >= 2 && b[0] == b'0',
        Some(b'e' | b'E') => shape(b).is_some(),
        Some(_) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(token: &str, decimal: Option<DecimalSeparator>) -> Option<f64> {
        let mut d = decimal;
        match parse_cell(token, &mut d) {
            Cell::Number { value, .. } => Some(value),
            _ => None,
        }
    }

    #[test]
    fn parses_plain_and_scientific_notation_with_a_point() {
        assert_eq!(value("0.102", None), Some(0.102));
        assert_eq!(value("9.871E-2", None), Some(0.09871));
        assert_eq!(value("-3.512840E0", None), Some(-3.51284));
        assert_eq!(value("120", None), Some(120.0));
        assert_eq!(value("1e+3", None), Some(1000.0));
    }

    #[test]
    fn parses_comma_decimals() {
        let comma = Some(DecimalSeparator::Comma);
        assert_eq!(value("0,550", comma), Some(0.55));
        assert_eq!(value("-1,893E-2", comma), Some(-0.01893));
        assert_eq!(value("5,500000E-1", comma), Some(0.55));
    }

    #[test]
    fn the_first_separator_seen_decides() {
        let mut d = None;
        assert!(matches!(parse_cell("7", &mut d), Cell::Number { .. }));
        assert_eq!(d, None);
        assert!(matches!(parse_cell("0,5", &mut d), Cell::Number { .. }));
        assert_eq!(d, Some(DecimalSeparator::Comma));
        assert_eq!(parse_cell("0.5", &mut d), Cell::Text);
    }

    #[test]
    fn flags_scientific_notation() {
        let mut d = None;
        assert_eq!(
            parse_cell("1.666667E-2", &mut d),
            Cell::Number {
                value: 1.666667e-2,
                scientific: true
            }
        );
        assert!(matches!(
            parse_cell("0.017", &mut d),
            Cell::Number {
                scientific: false,
                ..
            }
        ));
    }

    #[test]
    fn separates_empty_text_and_non_finite_cells() {
        let mut d = None;
        assert_eq!(parse_cell("", &mut d), Cell::Empty);
        for t in [
            "abc", "1.2.3", "1 000", "E5", "1E", "-", ".", "0x10", "1,5.3",
        ] {
            assert_eq!(parse_cell(t, &mut d), Cell::Text, "{t}");
        }
        for t in ["NaN", "-inf", "Infinity", "\u{221e}", "1E400"] {
            assert_eq!(parse_cell(t, &mut d), Cell::NonFinite, "{t}");
        }
    }

    #[test]
    fn the_exact_path_agrees_with_the_standard_parser() {
        let tokens = [
            "0.017",
            "9.871E-2",
            "1.666667E-2",
            "-1.893E-2",
            "0.000000E0",
            "-0.000",
            "120",
            "5.500000E-1",
            "12345678.9012345",
            "1.2345678901234567",
            "7E-22",
            "3E22",
            "1.5E-30",
            "0.1",
            "0.3",
            "123456789012345678",
            "4.100032E0",
            "2.999999999999999E0",
        ];
        for token in tokens {
            let mut d = Some(DecimalSeparator::Point);
            let Cell::Number { value, .. } = parse_cell(token, &mut d) else {
                panic!("{token}");
            };
            let expected: f64 = token.parse().unwrap();
            assert_eq!(value.to_bits(), expected.to_bits(), "{token}");
        }
    }

    #[test]
    fn refuses_overlong_tokens() {
        let long = format!("0.{}", "1".repeat(80));
        assert_eq!(parse_cell(&long, &mut None), Cell::Text);
    }

    #[test]
    fn recognises_torn_fraction_parts() {
        for t in ["000", "017", "957E-2", "000000E0"] {
            assert!(looks_like_fraction_part(t), "{t}");
        }
        for t in ["0", "120", "0.017", "9.957E-2", "", "-017", "abc"] {
            assert!(!looks_like_fraction_part(t), "{t}");
        }
    }
}
