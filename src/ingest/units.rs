//! Column names and their units.
//!
//! A header cell such as `v_{y} (cm/s)` is split into the name `vy` (old TeX subscripts
//! dropped, as Tracker 6.x does itself) and the unit `cm/s`. Known quantities are
//! converted to SI: lengths to m, time to s, velocities to m/s, accelerations to m/s².
//! Columns whose quantity is not known (angles, energies, user columns) keep their
//! values as written, unless their unit is one of the length/time units above.

use serde::Serialize;

use super::options::LengthUnit;

/// Physical quantity implied by a column name (`t`; `x`, `y`, `r`; `vx`, `vy`, `v`;
/// `ax`, `ay`, `a`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Time,
    Length,
    Velocity,
    Acceleration,
    Other,
}

impl Quantity {
    pub fn of(name: &str) -> Self {
        match name {
            "t" | "time" | "Time" => Self::Time,
            "x" | "y" | "r" => Self::Length,
            "vx" | "vy" | "v" => Self::Velocity,
            "ax" | "ay" | "a" => Self::Acceleration,
            _ => Self::Other,
        }
    }

    fn si_symbol(self) -> Option<&'static str> {
        match self {
            Self::Time => Some("s"),
            Self::Length => Some("m"),
            Self::Velocity => Some("m/s"),
            Self::Acceleration => Some("m/s^2"),
            Self::Other => None,
        }
    }
}

/// Where a column's unit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitSource {
    /// Written in the header, e.g. `y (cm)`.
    Header,
    /// No unit in the header: seconds for time, the caller's default length unit for
    /// lengths and their derivatives.
    Default,
    /// Unknown quantity without a usable unit: values are kept as written.
    Unconverted,
}

/// How the values of one column are turned into SI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conversion {
    pub quantity: Quantity,
    /// Unit as written in the header (or the default length unit's symbol).
    pub unit: Option<String>,
    pub source: UnitSource,
    /// SI value = written value × factor.
    pub factor: f64,
    /// Unit of the converted values; `None` when the quantity is unknown.
    pub si_unit: Option<&'static str>,
}

/// Splits a header cell into the normalised name and the unit text, if any.
pub fn split_header(raw: &str) -> (String, Option<&str>) {
    let raw = raw.trim();
    let unit_at = match raw.chars().last() {
        Some(')') => raw.rfind('('),
        Some(']') => raw.rfind('['),
        _ => None,
    };
    let (base, unit) = match unit_at {
        Some(at) if !raw[..at].trim().is_empty() => (
            raw[..at].trim_end(),
            Some(raw[at + 1..raw.len() - 1].trim()),
        ),
        _ => (raw, None),
    };
    let name = base
        .chars()
        .filter(|c| !matches!(c, '_' | '{' | '}'))
        .collect();
    (name, unit.filter(|u| !u.is_empty()))
}

fn length_factor(unit: &str) -> Option<f64> {
    match unit {
        "m" => Some(1.0),
        "cm" => Some(0.01),
        "mm" => Some(0.001),
        _ => None,
    }
}

fn time_factor(unit: &str) -> Option<f64> {
    match unit {
        "s" => Some(1.0),
        "ms" => Some(0.001),
        _ => None,
    }
}

/// Dimension and factor to SI of a unit such as `cm`, `ms`, `mm/s` or `cm/s²`.
fn parse_unit(unit: &str) -> Option<(Quantity, f64)> {
    let compact: String = unit.chars().filter(|c| !c.is_whitespace()).collect();
    let compact = compact.replace('\u{b2}', "^2");
    if let Some(f) = length_factor(&compact) {
        return Some((Quantity::Length, f));
    }
    if let Some(f) = time_factor(&compact) {
        return Some((Quantity::Time, f));
    }
    let (length, per) = compact.split_once('/')?;
    let length = length_factor(length)?;
    if let Some(t) = time_factor(per) {
        return Some((Quantity::Velocity, length / t));
    }
    let squared = per
        .strip_suffix("^2")
        .or_else(|| per.strip_suffix('2'))
        .or_else(|| per.split_once('/').filter(|(a, b)| a == b).map(|(a, _)| a))?;
    time_factor(squared).map(|t| (Quantity::Acceleration, length / (t * t)))
}

/// Decides the conversion of a column. `None` means the header's unit does not fit the
/// column's quantity (or is unknown for a known quantity).
pub fn conversion(name: &str, unit: Option<&str>, default: LengthUnit) -> Option<Conversion> {
    let quantity = Quantity::of(name);
    let parsed = unit.map(parse_unit);
    let (quantity, factor, source) = match (quantity, parsed) {
        (Quantity::Other, Some(Some((q, f)))) => (q, f, UnitSource::Header),
        (Quantity::Other, _) => (Quantity::Other, 1.0, UnitSource::Unconverted),
        (q, Some(Some((found, f)))) if found == q => (q, f, UnitSource::Header),
        (_, Some(_)) => return None,
        (Quantity::Time, None) => (Quantity::Time, 1.0, UnitSource::Default),
        // Only lengths and their derivatives are left here.
        (q, None) => (q, default.to_metres(), UnitSource::Default),
    };
    let unit = match (unit, source) {
        (Some(u), _) => Some(u.to_owned()),
        (None, UnitSource::Default) if quantity == Quantity::Time => Some("s".to_owned()),
        (None, UnitSource::Default) => Some(unit_with_length(quantity, default)),
        _ => None,
    };
    Some(Conversion {
        quantity,
        unit,
        source,
        factor,
        si_unit: quantity.si_symbol(),
    })
}

/// The unit a length-derived column has when its lengths are in `default`.
fn unit_with_length(quantity: Quantity, default: LengthUnit) -> String {
    let si = quantity.si_symbol().unwrap_or_default();
    si.replacen('m', default.symbol(), 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_tex_subscripts_and_units() {
        assert_eq!(split_header("v_{x}"), ("vx".to_owned(), None));
        assert_eq!(split_header("t (s)"), ("t".to_owned(), Some("s")));
        assert_eq!(split_header(" y [mm] "), ("y".to_owned(), Some("mm")));
        assert_eq!(split_header("t(ms)"), ("t".to_owned(), Some("ms")));
        assert_eq!(
            split_header("\u{3b8}(\u{b0})"),
            ("\u{3b8}".to_owned(), Some("\u{b0}"))
        );
        assert_eq!(split_header("(s)"), ("(s)".to_owned(), None));
    }

    #[test]
    fn converts_header_units_to_si() {
        let c = |name, unit| conversion(name, Some(unit), LengthUnit::M).unwrap().factor;
        assert_eq!(c("y", "cm"), 0.01);
        assert_eq!(c("t", "ms"), 0.001);
        assert_eq!(c("vy", "mm/s"), 0.001);
        assert_eq!(c("ay", "cm/s\u{b2}"), 0.01);
        assert_eq!(c("ay", "cm/s^2"), 0.01);
        assert_eq!(c("ay", "m/ms/ms"), 1e6);
    }

    #[test]
    fn applies_the_default_length_unit_only_to_lengths_and_derivatives() {
        let c = |name| conversion(name, None, LengthUnit::Cm).unwrap();
        assert_eq!(c("y").factor, 0.01);
        assert_eq!(c("vy").unit.as_deref(), Some("cm/s"));
        assert_eq!(c("ay").unit.as_deref(), Some("cm/s^2"));
        assert_eq!(c("t").factor, 1.0);
        assert_eq!(c("\u{3b8}").source, UnitSource::Unconverted);
    }

    #[test]
    fn refuses_units_that_do_not_fit_the_column() {
        assert!(conversion("y", Some("s"), LengthUnit::M).is_none());
        assert!(conversion("t", Some("px"), LengthUnit::M).is_none());
    }

    #[test]
    fn keeps_unknown_units_on_unknown_columns() {
        let c = conversion("\u{3b8}", Some("\u{b0}"), LengthUnit::Mm).unwrap();
        assert_eq!(
            (c.factor, c.source, c.si_unit),
            (1.0, UnitSource::Unconverted, None)
        );
        let z = conversion("z", Some("cm"), LengthUnit::M).unwrap();
        assert_eq!((z.quantity, z.factor), (Quantity::Length, 0.01));
    }
}
