//! What an uploader says about a Tracker file: the metadata of `POST /api/v1/experiments`,
//! read from a JSON `metadata` part, plain form fields or query parameters, and validated
//! into an [`ExperimentSpec`] with JSON pointers like a simulation request.
//!
//! Every field is optional. Units: `rpm` in rev/min, `load_kg` in kg, `fps` in frames per
//! second, `params` in SI (kg, N/m, N·s/m). `units` is the length unit of columns whose
//! header carries none (default `m`). The test is `forced` when `test` says so or `rpm` is
//! given, otherwise `free`; a forced test's excitation frequency is `rpm/60·lobes` Hz.

use super::views::{OriginalView, RunView};
use super::{WireError, parse_json};
use crate::analysis::TestKind;
use crate::analysis::experiment::ExperimentSpec;
use crate::ingest::ParsedTrack;
use crate::ingest::{LengthUnit, TrackSelection};
use crate::model::params::ParamSet;
use crate::model::spec::{MAX_NAME_CHARS, RunMeta};
use crate::model::validation::{Checker, ValidationError};
use crate::store::RunId;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;

/// Longest cam speed accepted [rev/min].
pub const MAX_RPM: f64 = 100_000.0;
/// Most cam lobes accepted.
pub const MAX_LOBES: u32 = 64;
/// Heaviest load accepted [kg].
pub const MAX_LOAD_KG: f64 = 1_000.0;
/// Highest frame rate accepted [1/s].
pub const MAX_FPS: f64 = 100_000.0;

/// The metadata of an upload, as sent.
#[derive(Debug, Clone, Default, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ExperimentMetadata {
    /// Run name; defaults to the file name without its extension.
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub notes: Option<String>,
    /// Free-form labels, e.g. `{"group": "3"}`.
    #[serde(default)]
    pub tags: BTreeMap<String, String>,
    /// `free` (released and left to decay) or `forced` (cam-driven); default from `rpm`.
    #[serde(default)]
    pub test: Option<TestKind>,
    /// Cam shaft speed [rev/min]; makes the test `forced`.
    #[serde(default)]
    pub rpm: Option<f64>,
    /// Cam lobes per revolution, default 1.
    #[serde(default)]
    pub lobes: Option<u32>,
    /// Load on the bench [kg] (the paper's 1, 2 and 3 kg).
    #[serde(default)]
    pub load_kg: Option<f64>,
    /// The bench's parameters as the students measured them.
    #[serde(default)]
    pub params: Option<ParamSet>,
    /// Frame rate [1/s]; overrides the file's time column.
    #[serde(default)]
    pub fps: Option<f64>,
    /// Length unit of columns without a unit in their header: `m` (default), `cm`, `mm`.
    #[serde(default)]
    pub units: Option<LengthUnit>,
    /// Which Tracker track is the sprung and which the unsprung mass.
    #[serde(default)]
    pub tracks: Option<TrackSelection>,
    /// Store a new run even when the same bytes were uploaded before.
    #[serde(default)]
    pub copy: bool,
    /// Store even when a position column does not fit the bench in the unit assumed
    /// (no `units` given and none in the header); otherwise that is `implausible_units`.
    #[serde(default)]
    pub force: bool,
    /// File name of a raw upload (multipart uploads carry their own).
    #[serde(default)]
    pub filename: Option<String>,
}

impl ExperimentMetadata {
    /// Validates every field; `default_name` names the run when `name` is absent.
    ///
    /// # Errors
    /// Every invalid field, with its JSON pointer.
    pub fn validate(self, default_name: &str) -> Result<ExperimentSpec, ValidationError> {
        let mut check = Checker::new();
        let meta = RunMeta::checked(self.name, default_name, self.tags, self.notes, &mut check);
        if let Some(p) = &self.params {
            p.check_into("/params", &mut check);
        }
        if let Some(rpm) = self.rpm {
            check.within("/rpm", rpm, f64::MIN_POSITIVE, MAX_RPM);
            if self.test == Some(TestKind::Free) {
                check.push(
                    "/rpm",
                    "a free test has no cam speed: leave rpm out or set test to forced",
                );
            }
        }
        let lobes = self.lobes.unwrap_or(1);
        if !(1..=MAX_LOBES).contains(&lobes) {
            check.push("/lobes", format!("must be 1 to {MAX_LOBES}, got {lobes}"));
        }
        if let Some(load) = self.load_kg {
            check.within("/load_kg", load, 0.0, MAX_LOAD_KG);
        }
        if let Some(fps) = self.fps {
            check.within("/fps", fps, f64::MIN_POSITIVE, MAX_FPS);
        }
        let tracks = self.tracks.unwrap_or_default();
        for (field, name) in [("sprung", &tracks.sprung), ("unsprung", &tracks.unsprung)] {
            if name
                .as_ref()
                .is_some_and(|n| n.trim().is_empty() || n.chars().count() > MAX_NAME_CHARS)
            {
                check.push(
                    format!("/tracks/{field}"),
                    format!("must be 1 to {MAX_NAME_CHARS} characters"),
                );
            }
        }
        if let (Some(s), Some(u)) = (&tracks.sprung, &tracks.unsprung)
            && crate::ingest::same_track_name(s, u)
        {
            check.push(
                "/tracks/unsprung",
                "must name a different track than sprung",
            );
        }
        let params = self.params.and_then(|p| p.validate("/params").ok());
        let test = self.test.unwrap_or(if self.rpm.is_some() {
            TestKind::Forced
        } else {
            TestKind::Free
        });
        check.finish(ExperimentSpec {
            meta,
            test,
            rpm: self.rpm,
            lobes,
            load_kg: self.load_kg,
            params,
            fps: self.fps,
            units: self.units,
            tracks,
            copy: self.copy,
            force: self.force,
        })
    }
}

/// A stored (or found) experiment.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ExperimentResponse {
    #[serde(flatten)]
    pub run: RunView,
    /// Whether the same bytes were stored before and this is that run.
    pub duplicate: bool,
}

/// One column of the file as the preview shows it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PreviewColumn {
    pub track: String,
    pub name: String,
    /// SI unit after conversion, or the header's unit.
    pub unit: Option<String>,
    /// The first rows (`null` where the cell was empty).
    pub head: Vec<Option<f64>>,
}

/// What an upload would store.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct PreviewResponse {
    pub name: String,
    pub tags: std::collections::BTreeMap<String, String>,
    pub notes: Option<String>,
    #[schema(value_type = Object)]
    pub metadata: Value,
    #[schema(value_type = Option<Object>)]
    pub params: Option<Value>,
    pub filename: String,
    pub media_type: String,
    pub size_bytes: usize,
    pub sha256: String,
    /// The run already holding these bytes, if any.
    pub duplicate_of: Option<RunId>,
    /// Channels the run would have: `t`, `z_s` and, with a wheel track, `z_u`.
    pub channels: Vec<&'static str>,
    pub n_samples: usize,
    /// The first rows of `t`, `z_s` and `z_u` [s, m].
    #[schema(value_type = Object)]
    pub head: Value,
    /// Every column of every track, with its first rows.
    pub columns: Vec<PreviewColumn>,
    #[schema(value_type = Object)]
    pub diagnostics: Value,
    #[schema(value_type = Object)]
    pub analysis: Value,
}

/// Rows of each column shown by the preview.
pub const PREVIEW_ROWS: usize = 20;

fn head_of(values: &[f64]) -> &[f64] {
    &values[..values.len().min(PREVIEW_ROWS)]
}

impl PreviewResponse {
    /// What storing `parsed` (read from the file described) under `spec` would give.
    #[must_use]
    pub fn new(
        spec: &ExperimentSpec,
        file: &OriginalView,
        parsed: &ParsedTrack,
        analysis: Value,
        duplicate_of: Option<RunId>,
    ) -> Self {
        let mut head = Map::new();
        head.insert("t".into(), json!(head_of(&parsed.t)));
        head.insert("z_s".into(), json!(head_of(&parsed.z_s)));
        let mut channels = vec!["t", "z_s"];
        if let Some(z_u) = &parsed.z_u {
            head.insert("z_u".into(), json!(head_of(z_u)));
            channels.push("z_u");
        }
        Self {
            name: spec.meta.name.clone(),
            tags: spec.meta.tags.clone(),
            notes: spec.meta.notes.clone(),
            metadata: serde_json::to_value(spec.stored_metadata()).unwrap_or(Value::Null),
            params: spec
                .params
                .and_then(|p| serde_json::to_value(ParamSet::from(p)).ok()),
            filename: file.filename.clone(),
            media_type: file.media_type.clone(),
            size_bytes: usize::try_from(file.size_bytes).unwrap_or(0),
            sha256: file.sha256.clone(),
            duplicate_of,
            channels,
            n_samples: parsed.t.len(),
            head: Value::Object(head),
            columns: parsed
                .columns
                .iter()
                .map(|c| PreviewColumn {
                    track: c.track.clone(),
                    name: c.name.clone(),
                    unit: c.unit.clone(),
                    head: c.values.iter().take(PREVIEW_ROWS).copied().collect(),
                })
                .collect(),
            diagnostics: serde_json::to_value(&parsed.diagnostics).unwrap_or(Value::Null),
            analysis,
        }
    }
}

/// Fields whose text is a number (`lobes` an integer) when given as a form field or query
/// parameter.
const NUMBER_FIELDS: [&str; 4] = ["rpm", "lobes", "load_kg", "fps"];
/// Fields of `params` that may be given flat (`m_s=1.6`).
const PARAM_FIELDS: [&str; 6] = ["m_s", "m_u", "k_s", "c_s", "k_t", "c_t"];
/// Fields given as JSON text in a form field (`tracks={"sprung": "body"}`).
const JSON_FIELDS: [&str; 3] = ["params", "tracks", "tags"];

/// The name of a JSON form field, as a `'static` parameter name.
fn json_field_name(key: &str) -> &'static str {
    JSON_FIELDS
        .iter()
        .find(|k| **k == key)
        .copied()
        .unwrap_or("metadata")
}

/// How a JSON form field is written, or its flat form.
fn json_field_example(key: &str) -> &'static str {
    match key {
        "params" => r#"{"m_s": 1.6, "k_s": 200} (or flat: m_s=1.6&k_s=200)"#,
        "tracks" => r#"{"sprung": "mass A"} (or flat: sprung=mass A)"#,
        _ => r#"{"group": "3"} (or flat: tag=group:3)"#,
    }
}

fn scalar(text: &str) -> Value {
    text.trim()
        .parse::<f64>()
        .ok()
        .and_then(|x| serde_json::Number::from_f64(x).map(Value::Number))
        .map_or_else(
            || Value::String(text.to_string()),
            |n| {
                // Integers stay integers so that `lobes=2` reads as a u32.
                match text.trim().parse::<u64>() {
                    Ok(i) => Value::from(i),
                    Err(_) => n,
                }
            },
        )
}

fn object<'a>(map: &'a mut Map<String, Value>, key: &str) -> &'a mut Map<String, Value> {
    let entry = map
        .entry(key.to_string())
        .or_insert_with(|| Value::Object(Map::new()));
    if !entry.is_object() {
        *entry = Value::Object(Map::new());
    }
    match entry {
        Value::Object(m) => m,
        _ => unreachable!("made an object above"),
    }
}

/// Reads the metadata from name/value pairs: a `metadata` pair holding the JSON document,
/// and plain fields of the same names (which win over the document). Plain fields may
/// also be flat: `tag=KEY:VALUE` (repeatable), `sprung=NAME`, `unsprung=NAME`, `m_s=1.6`.
///
/// # Errors
/// `invalid_json` for a malformed JSON document or field; `invalid_parameters` with a
/// pointer for a wrong type or an unknown field.
pub fn metadata_from_fields(fields: &[(String, String)]) -> Result<ExperimentMetadata, WireError> {
    let mut doc = Map::new();
    if let Some((_, text)) = fields.iter().rev().find(|(k, _)| k == "metadata") {
        match parse_json::<Value>(text.as_bytes())? {
            Value::Object(m) => doc = m,
            _ => {
                return Err(ValidationError::single("", "metadata must be a JSON object").into());
            }
        }
    }
    for (key, value) in fields {
        let key = key.as_str();
        match key {
            "metadata" => {}
            "tag" => {
                let (k, v) = value.split_once(':').ok_or_else(|| {
                    WireError::parameter("tag", "tag must be KEY:VALUE, e.g. group:3")
                })?;
                object(&mut doc, "tags").insert(k.to_string(), Value::String(v.to_string()));
            }
            "sprung" | "unsprung" => {
                object(&mut doc, "tracks").insert(key.to_string(), Value::String(value.clone()));
            }
            "copy" | "force" => {
                let (name, detail) = if key == "copy" {
                    ("copy", "copy must be true or false")
                } else {
                    ("force", "force must be true or false")
                };
                let flag = match value.trim() {
                    "true" | "1" | "on" | "yes" => true,
                    "false" | "0" | "off" | "no" | "" => false,
                    _ => return Err(WireError::parameter(name, detail)),
                };
                doc.insert(key.to_string(), Value::Bool(flag));
            }
            k if PARAM_FIELDS.contains(&k) => {
                object(&mut doc, "params").insert(key.to_string(), scalar(value));
            }
            k if NUMBER_FIELDS.contains(&k) => {
                if !value.trim().is_empty() {
                    doc.insert(key.to_string(), scalar(value));
                }
            }
            k if JSON_FIELDS.contains(&k) => {
                if !value.trim().is_empty() {
                    let parsed = parse_json::<Value>(value.as_bytes())
                        .ok()
                        .filter(Value::is_object)
                        .ok_or_else(|| {
                            WireError::parameter(
                                json_field_name(k),
                                format!(
                                    "{k} must be a JSON object, e.g. {}",
                                    json_field_example(k)
                                ),
                            )
                        })?;
                    doc.insert(key.to_string(), parsed);
                }
            }
            _ => {
                // Text fields; an empty form field means "not given".
                if !value.is_empty() {
                    doc.insert(key.to_string(), Value::String(value.clone()));
                }
            }
        }
    }
    let bytes = Value::Object(doc).to_string();
    Ok(parse_json(bytes.as_bytes())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(list: &[(&str, &str)]) -> Vec<(String, String)> {
        list.iter()
            .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
            .collect()
    }

    #[test]
    fn flat_fields_and_a_json_document_give_the_same_metadata() {
        let flat = metadata_from_fields(&pairs(&[
            ("name", "run 1"),
            ("rpm", "90"),
            ("lobes", "2"),
            ("tag", "group:3"),
            ("sprung", "body"),
            ("m_s", "1.6"),
            ("m_u", "0.6"),
            ("k_s", "200"),
            ("c_s", "8"),
            ("k_t", "10000"),
        ]))
        .unwrap();
        let json = metadata_from_fields(&pairs(&[(
            "metadata",
            r#"{"name": "run 1", "rpm": 90, "lobes": 2, "tags": {"group": "3"},
                "tracks": {"sprung": "body"},
                "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000}}"#,
        )]))
        .unwrap();
        let (a, b) = (flat.validate("x").unwrap(), json.validate("x").unwrap());
        assert_eq!(a, b);
        assert_eq!(a.test, TestKind::Forced);
        assert_eq!(a.excitation_frequency_hz(), Some(3.0));
    }

    #[test]
    fn a_word_where_a_number_belongs_points_at_the_field() {
        let err = metadata_from_fields(&pairs(&[("rpm", "fast")])).unwrap_err();
        assert!(
            matches!(&err, WireError::Json(crate::wire::JsonError::Data { pointer, .. }) if pointer == "/rpm"),
            "{err:?}"
        );
    }

    #[test]
    fn an_unknown_field_is_rejected() {
        let err = metadata_from_fields(&pairs(&[("colour", "red")])).unwrap_err();
        assert!(
            matches!(&err, WireError::Json(crate::wire::JsonError::Data { message, .. }) if message.contains("colour")),
            "{err:?}"
        );
    }

    #[test]
    fn a_free_test_with_a_cam_speed_is_a_contradiction() {
        let m = ExperimentMetadata {
            test: Some(TestKind::Free),
            rpm: Some(60.0),
            ..ExperimentMetadata::default()
        };
        assert_eq!(m.validate("x").unwrap_err().pointer(), "/rpm");
    }

    #[test]
    fn every_bad_field_is_reported_with_its_pointer() {
        let m = metadata_from_fields(&pairs(&[
            ("fps", "-60"),
            ("lobes", "0"),
            ("load_kg", "-1"),
            ("k_s", "-5"),
            ("m_s", "1"),
            ("m_u", "1"),
            ("c_s", "1"),
            ("k_t", "1"),
            ("sprung", "A"),
            ("unsprung", "a"),
        ]))
        .unwrap();
        let err = m.validate("x").unwrap_err();
        let pointers: Vec<&str> = err.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(
            pointers,
            [
                "/params/k_s",
                "/lobes",
                "/load_kg",
                "/fps",
                "/tracks/unsprung"
            ]
        );
    }

    #[test]
    fn the_default_test_is_free_with_the_file_name_as_run_name() {
        let spec = ExperimentMetadata::default().validate("sample").unwrap();
        assert_eq!(
            (spec.test, spec.meta.name.as_str()),
            (TestKind::Free, "sample")
        );
        assert_eq!(spec.units, None);
        assert_eq!(
            spec.parse_options(crate::ingest::Limits::default())
                .default_length_unit,
            LengthUnit::M
        );
    }
}
