//! Reading an excitation from a JSON object: the `kind` tag picks the variant, whose
//! fields are then read strictly (unknown fields refused), with errors pointing at the
//! offending field under the given pointer.

use crate::model::excitation::{Excitation, ProfileSummary};
use crate::model::validation::ValidationError;
use crate::store::StoredExcitation;
use serde::Deserialize;
use serde::de::DeserializeOwned;
use serde_json::{Value, json};

/// An excitation as a list shows it: kinds of a few numbers whole, a `profile` as its
/// size (`points`) and span (`duration_s` [s]) with `summary: true`, never its samples.
#[must_use]
pub fn excitation_summary(excitation: &StoredExcitation) -> Value {
    let profile = |s: ProfileSummary| json!({"kind": "profile", "summary": true, "points": s.points, "duration_s": s.duration_s});
    match excitation {
        StoredExcitation::Whole(Excitation::Profile(p)) => profile(p.summary()),
        StoredExcitation::Profile(summary) => profile(*summary),
        StoredExcitation::Whole(other) => {
            serde_json::to_value(other).unwrap_or_else(|_| json!({"kind": other.kind()}))
        }
    }
}

fn parse_variant<T: DeserializeOwned>(
    value: serde_json::Value,
    pointer: &str,
) -> Result<T, ValidationError> {
    serde_path_to_error::deserialize(super::Objects(value)).map_err(|e| {
        let inner = super::pointer_of(e.path());
        ValidationError::single(format!("{pointer}{inner}"), e.into_inner().to_string())
    })
}

/// Reads an excitation object, reporting errors with pointers under `pointer`.
///
/// # Errors
/// Unknown `kind`, unknown or mistyped fields.
pub fn excitation_from_json(
    value: serde_json::Value,
    pointer: &str,
) -> Result<Excitation, ValidationError> {
    let serde_json::Value::Object(mut map) = value else {
        return Err(ValidationError::single(
            pointer,
            "must be an object with a `kind`",
        ));
    };
    let kind = match map.remove("kind") {
        Some(serde_json::Value::String(kind)) => kind,
        Some(_) => {
            return Err(ValidationError::single(
                format!("{pointer}/kind"),
                "must be a string",
            ));
        }
        None => {
            return Err(ValidationError::single(
                format!("{pointer}/kind"),
                format!("is required, one of: {}", Excitation::KINDS.join(", ")),
            ));
        }
    };
    let rest = serde_json::Value::Object(map);
    Ok(match kind.as_str() {
        "none" => {
            let _: Empty = parse_variant(rest, pointer)?;
            Excitation::None
        }
        "release" => Excitation::Release(parse_variant(rest, pointer)?),
        "step" => Excitation::Step(parse_variant(rest, pointer)?),
        "harmonic" => Excitation::Harmonic(parse_variant(rest, pointer)?),
        "cam" => Excitation::Cam(parse_variant(rest, pointer)?),
        "chirp" => Excitation::Chirp(parse_variant(rest, pointer)?),
        "bump" => Excitation::Bump(parse_variant(rest, pointer)?),
        "road" => Excitation::Road(parse_variant(rest, pointer)?),
        "profile" => Excitation::Profile(parse_variant(rest, pointer)?),
        other => {
            return Err(ValidationError::single(
                format!("{pointer}/kind"),
                format!(
                    "unknown kind `{other}`, expected one of: {}",
                    Excitation::KINDS.join(", ")
                ),
            ));
        }
    })
}

/// An object that must carry no fields (the `none` kind).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Empty {}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn unknown_field_inside_excitation_points_at_it() {
        let err = excitation_from_json(
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.0, "freq": 3}),
            "/excitation",
        )
        .unwrap_err();
        assert!(err.errors[0].message.contains("freq"), "{err}");
        assert_eq!(err.pointer(), "/excitation/freq");
    }

    #[test]
    fn mistyped_field_inside_excitation_points_at_the_field() {
        let err = excitation_from_json(
            json!({"kind": "harmonic", "amplitude_m": "big", "frequency_hz": 2.0}),
            "/excitation",
        )
        .unwrap_err();
        assert_eq!(err.pointer(), "/excitation/amplitude_m");
    }

    #[test]
    fn unknown_kind_is_rejected_at_kind() {
        let err = excitation_from_json(json!({"kind": "earthquake"}), "/excitation").unwrap_err();
        assert_eq!(err.pointer(), "/excitation/kind");
    }
}
