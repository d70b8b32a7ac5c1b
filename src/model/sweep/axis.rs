//! How one parameter is varied: a list of values in its own SI unit, or a range
//! `{"from", "to", "steps", "scale"}` with both ends included, spaced linearly or
//! logarithmically.

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Spacing of a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    Linear,
    Log,
}

/// The values of one varied parameter: an array of values, or an object for a range.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum Vary {
    List(Vec<f64>),
    Range {
        from: f64,
        to: f64,
        steps: usize,
        #[serde(default)]
        scale: Spacing,
    },
}

/// The fields of a range, read strictly.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeFields {
    from: f64,
    to: f64,
    steps: usize,
    #[serde(default)]
    scale: Spacing,
}

/// Reads an array as a list and an object as a range, so that each reports its own
/// mistake (an untagged enum would only say that nothing matched) and a range is never
/// read from an array by position.
impl<'de> Deserialize<'de> for Vary {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct VaryVisitor;

        impl<'de> Visitor<'de> for VaryVisitor {
            type Value = Vary;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(r#"an array of values or a range {"from", "to", "steps", "scale"}"#)
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vary, A::Error> {
                let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(Vary::List(values))
            }

            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Vary, A::Error> {
                let r = RangeFields::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(Vary::Range {
                    from: r.from,
                    to: r.to,
                    steps: r.steps,
                    scale: r.scale,
                })
            }
        }

        deserializer.deserialize_any(VaryVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn arrays_are_lists_and_objects_are_ranges() {
        let list: Vary = serde_json::from_value(json!([1, 2.5])).unwrap();
        assert_eq!(list, Vary::List(vec![1.0, 2.5]));
        let range: Vary =
            serde_json::from_value(json!({"from": 1, "to": 10, "steps": 3, "scale": "log"}))
                .unwrap();
        assert_eq!(
            range,
            Vary::Range {
                from: 1.0,
                to: 10.0,
                steps: 3,
                scale: Spacing::Log
            }
        );
        // Serialised as it is read.
        assert_eq!(serde_json::to_value(&list).unwrap(), json!([1.0, 2.5]));
    }

    #[test]
    fn a_range_is_never_read_by_position_and_names_its_mistake() {
        let err = serde_json::from_value::<Vary>(json!([1, 10, 3, "log"])).unwrap_err();
        assert!(err.to_string().contains("expected f64"), "{err}");
        let err = serde_json::from_value::<Vary>(json!({"from": 1, "to": 10})).unwrap_err();
        assert!(err.to_string().contains("missing field `steps`"), "{err}");
        let err = serde_json::from_value::<Vary>(json!({"from": 1, "to": 2, "steps": 2, "n": 1}))
            .unwrap_err();
        assert!(err.to_string().contains("unknown field `n`"), "{err}");
    }
}
