//! Whether a position column's values fit the bench in the unit they were read in.
//!
//! Tracker writes no units: lengths are in whatever unit the calibration used, and a
//! column read in the wrong one is stored without complaint, 100 times too large (a
//! table copy in cm read as metres: rest at 41.91 "m", swings of ±15 "m").
//!
//! **Implausible**: the markers of a 1:10 bench move within a metre and sit within a
//! couple of metres of any origin a student sets, so a `y` column used as `z_s` or `z_u`
//! is implausible when its values, in metres as read, **span more than 2 m** or **reach
//! beyond ±5 m**. Only columns whose unit was stated neither in their header (`y (cm)`)
//! nor by the uploader are checked: a stated unit is taken at its word. The likely unit is
//! the first of cm and mm in which the same numbers are plausible, if either is (pixels
//! of an uncalibrated video may fit neither).

use serde::Serialize;

use super::options::LengthUnit;

/// Largest span of a plausible position column [m].
pub const MAX_SPAN_M: f64 = 2.0;
/// Largest magnitude of a plausible position value [m].
pub const MAX_ABS_M: f64 = 5.0;

/// A position column whose values do not fit the bench in the unit assumed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImplausibleUnit {
    pub track: String,
    /// Normalised column name (`y`).
    pub column: String,
    /// The unit the numbers were read in, stated nowhere.
    pub assumed_unit: LengthUnit,
    /// Smallest and largest value, in metres as read.
    pub min_m: f64,
    pub max_m: f64,
    /// The unit in which the same numbers fit the bench, if any.
    pub likely_unit: Option<LengthUnit>,
}

impl ImplausibleUnit {
    /// What the preview and the stored diagnostics say about it.
    #[must_use]
    pub fn message(&self) -> String {
        let unit = self.assumed_unit.symbol();
        let scale = self.assumed_unit.to_metres();
        let (lo, hi) = (self.min_m / scale, self.max_m / scale);
        let hint = match self.likely_unit {
            Some(likely) => format!("it looks like {}: choose that unit", likely.symbol()),
            None => "no length unit makes it fit; check the calibration".to_string(),
        };
        format!(
            "column `{}` of track `{}` runs from {lo} to {hi} {unit}, more than a 1:10 bench moves \
             (span over {MAX_SPAN_M} m or beyond ±{MAX_ABS_M} m) and no unit was stated; {hint}",
            self.column, self.track
        )
    }
}

fn plausible(min_m: f64, max_m: f64) -> bool {
    max_m - min_m <= MAX_SPAN_M && min_m.abs().max(max_m.abs()) <= MAX_ABS_M
}

/// Checks a position column of `track` read in `assumed` (values in metres, NaN in
/// gaps); `None` when it is plausible or empty.
pub(super) fn check(
    track: &str,
    column: &str,
    values_m: &[f64],
    assumed: LengthUnit,
) -> Option<ImplausibleUnit> {
    let (min_m, max_m) = values_m
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if !min_m.is_finite() || plausible(min_m, max_m) {
        return None;
    }
    let likely_unit = [LengthUnit::Cm, LengthUnit::Mm]
        .into_iter()
        .filter(|u| u.to_metres() < assumed.to_metres())
        .find(|u| {
            let ratio = u.to_metres() / assumed.to_metres();
            plausible(min_m * ratio, max_m * ratio)
        });
    Some(ImplausibleUnit {
        track: track.to_owned(),
        column: column.to_owned(),
        assumed_unit: assumed,
        min_m,
        max_m,
        likely_unit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn likely(values: &[f64]) -> Option<Option<LengthUnit>> {
        check("massa A", "y", values, LengthUnit::M).map(|i| i.likely_unit)
    }

    #[test]
    fn a_bench_in_metres_is_plausible() {
        assert_eq!(likely(&[0.55, 0.37, 0.41]), None);
        // Both limits are inclusive; Tracker's origin may be far from the bench.
        assert_eq!(likely(&[-5.0, -3.0]), None);
        assert_eq!(likely(&[f64::NAN, 0.4]), None);
        assert_eq!(likely(&[f64::NAN]), None);
    }

    #[test]
    fn centimetres_and_millimetres_read_as_metres_are_caught_with_their_unit() {
        // A table copy in cm: rest 41.91, swings of ±15.
        assert_eq!(likely(&[41.91, 56.9, 26.9]), Some(Some(LengthUnit::Cm)));
        // Small values can still span too much.
        assert_eq!(likely(&[1.0, 3.5]), Some(Some(LengthUnit::Cm)));
        assert_eq!(likely(&[370.0, 550.0]), Some(Some(LengthUnit::Mm)));
        // Pixels of an uncalibrated clip fit no unit.
        assert_eq!(likely(&[120.0, 4800.0]), Some(None));
    }

    #[test]
    fn the_message_names_the_column_the_track_and_the_unit() {
        let i = check("massa A", "y", &[26.9, 56.9], LengthUnit::M).unwrap();
        let text = i.message();
        assert!(text.contains("`y`") && text.contains("`massa A`"), "{text}");
        assert!(
            text.contains("26.9 to 56.9 m") && text.contains("looks like cm"),
            "{text}"
        );
    }
}
