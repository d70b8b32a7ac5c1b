//! What the caller can tune: size limits, the length unit of unit-less columns, a frame
//! rate that overrides the file's time column, and which track is which mass.

use super::error::IngestError;

/// Smallest number of usable data rows accepted.
pub const MIN_ROWS: usize = 8;

/// Largest magnitude accepted for any value after conversion to SI units.
pub const MAX_ABS_VALUE: f64 = 1e6;

/// Upper bounds checked while the upload is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Size of the raw upload in bytes.
    pub max_bytes: usize,
    /// Data rows (non-blank lines below the headers).
    pub max_rows: usize,
    /// Named columns in the column-name row, the time column included.
    pub max_columns: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_bytes: 10 * 1024 * 1024,
            max_rows: 200_000,
            max_columns: 64,
        }
    }
}

/// Length unit of columns whose header carries no unit (Tracker never writes units;
/// the lengths are in whatever unit the calibration used).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    #[default]
    M,
    Cm,
    Mm,
}

impl LengthUnit {
    /// Factor that turns a value in this unit into metres.
    pub fn to_metres(self) -> f64 {
        match self {
            Self::M => 1.0,
            Self::Cm => 0.01,
            Self::Mm => 0.001,
        }
    }

    /// The unit's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::M => "m",
            Self::Cm => "cm",
            Self::Mm => "mm",
        }
    }
}

/// Which Tracker track holds the sprung and which the unsprung mass.
///
/// `None` means "decide from the track names" (see the `tracks` module); a name is
/// compared ignoring case, surrounding spaces, and the difference between `_` and a space
/// (Tracker's table copy writes `mass_A` for `mass A`).
#[derive(
    Debug, Clone, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(deny_unknown_fields)]
pub struct TrackSelection {
    pub sprung: Option<String>,
    pub unsprung: Option<String>,
}

/// Everything [`parse_tracker`](super::parse_tracker) can be told besides the bytes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParseOptions {
    pub limits: Limits,
    pub default_length_unit: LengthUnit,
    /// Whether the uploader chose `default_length_unit` (rather than it being the
    /// default); a stated unit is never questioned.
    pub length_unit_stated: bool,
    /// Frame rate in frames per second. When given, the time of each kept row is
    /// `(row index − index of the first kept row) / fps`, so `t` starts at 0.
    pub fps: Option<f64>,
    pub tracks: TrackSelection,
}

impl ParseOptions {
    /// Rejects option values that cannot work whatever the file holds.
    pub(super) fn validate(&self) -> Result<(), IngestError> {
        if let Some(fps) = self.fps
            && !(fps.is_finite() && fps > 0.0 && fps <= 100_000.0)
        {
            return Err(IngestError::InvalidOptions {
                reason: "the frame rate must be a positive number of frames per second",
            });
        }
        let same = |a: &str, b: &str| super::tracks::same_track_name(a, b);
        if let (Some(s), Some(u)) = (&self.tracks.sprung, &self.tracks.unsprung)
            && same(s, u)
        {
            return Err(IngestError::InvalidOptions {
                reason: "the sprung and the unsprung track must be different tracks",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_limits_match_the_documented_values() {
        let l = Limits::default();
        assert_eq!(
            (l.max_bytes, l.max_rows, l.max_columns),
            (10_485_760, 200_000, 64)
        );
    }

    #[test]
    fn rejects_zero_negative_and_nan_frame_rates() {
        for fps in [0.0, -60.0, f64::NAN, f64::INFINITY] {
            let o = ParseOptions {
                fps: Some(fps),
                ..Default::default()
            };
            assert_eq!(o.validate().unwrap_err().code(), "invalid_options", "{fps}");
        }
    }

    #[test]
    fn rejects_the_same_track_for_both_masses() {
        let o = ParseOptions {
            tracks: TrackSelection {
                sprung: Some("mass A".into()),
                unsprung: Some("MASS_A".into()),
            },
            ..Default::default()
        };
        assert_eq!(o.validate().unwrap_err().code(), "invalid_options");
    }
}
