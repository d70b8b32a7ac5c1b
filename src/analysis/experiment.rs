//! An experiment as its uploader describes it: the run's name and tags, which test it is
//! (a free release or a cam-driven forced test), the cam and load, the bench's measured
//! parameters, and how to read the file (frame rate, length unit, which track is which).
//! Units: `rpm` in rev/min, `load_kg` in kg, `fps` in frames per second, parameters in SI.
//!
//! **Duplicates.** An upload is a duplicate of a stored one when it has the same bytes,
//! the same [`ReadingOptions`] (everything that changes what is read, analysed and stored
//! as the experiment: test, cam, load, parameters, frame rate, length unit, tracks) and the
//! same owner. [`duplicate_key`] is the SHA-256 of the three, so one indexed column finds
//! a duplicate; a second owner (a team of the class database) gets a key of its own. The
//! run's labels (name, tags, notes) and the file's name are not part of it: the same file
//! read the same way by the same owner is the same experiment, and a second copy of it is
//! asked for explicitly.

use super::{AnalysisContext, TestKind};
use crate::ingest::{LengthUnit, Limits, ParseOptions, TrackSelection, canonical_track_name};
use crate::model::params::{ParamSet, Params};
use crate::model::spec::RunMeta;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// A validated upload's metadata.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentSpec {
    pub meta: RunMeta,
    pub test: TestKind,
    pub rpm: Option<f64>,
    pub lobes: u32,
    pub load_kg: Option<f64>,
    pub params: Option<Params>,
    pub fps: Option<f64>,
    /// The length unit of columns without one, when the uploader stated it (else m).
    pub units: Option<LengthUnit>,
    pub tracks: TrackSelection,
    pub copy: bool,
    /// Store even when a position column does not fit the bench in the unit assumed.
    pub force: bool,
}

/// What is stored as the experiment's metadata document.
#[derive(Debug, Serialize)]
pub struct StoredMetadata<'a> {
    pub test: TestKind,
    pub rpm: Option<f64>,
    pub lobes: u32,
    pub excitation_frequency_hz: Option<f64>,
    pub load_kg: Option<f64>,
    pub fps: Option<f64>,
    pub units: LengthUnit,
    pub tracks: &'a TrackSelection,
}

/// What, besides the bytes and the owner, decides what an upload stores (see the module
/// documentation). Read back from a stored experiment's metadata document and parameters,
/// it gives the same key as at upload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadingOptions {
    pub test: TestKind,
    pub rpm: Option<f64>,
    pub lobes: u32,
    pub load_kg: Option<f64>,
    pub fps: Option<f64>,
    /// The unit used for columns without one (m when none was stated).
    pub units: LengthUnit,
    pub tracks: TrackSelection,
    #[serde(default)]
    pub params: Option<ParamSet>,
}

/// Hex SHA-256 identifying an upload up to its labels: the owner's key, the bytes'
/// SHA-256 and the canonical JSON of `options` (track names in the form they are compared
/// in), each on its own line after a version tag.
#[must_use]
pub fn duplicate_key(owner: &str, sha256: &str, options: &ReadingOptions) -> String {
    let canonical = |name: &Option<String>| name.as_deref().map(canonical_track_name);
    let options = ReadingOptions {
        tracks: TrackSelection {
            sprung: canonical(&options.tracks.sprung),
            unsprung: canonical(&options.tracks.unsprung),
        },
        ..options.clone()
    };
    let json = serde_json::to_string(&options).unwrap_or_default();
    let digest = Sha256::digest(format!("quartercar upload v1\n{owner}\n{sha256}\n{json}"));
    format!("{digest:x}")
}

impl ExperimentSpec {
    /// What decides, with the bytes and the owner, whether this upload is a duplicate.
    #[must_use]
    pub fn reading_options(&self) -> ReadingOptions {
        ReadingOptions {
            test: self.test,
            rpm: self.rpm,
            lobes: self.lobes,
            load_kg: self.load_kg,
            fps: self.fps,
            units: self.units.unwrap_or_default(),
            tracks: self.tracks.clone(),
            params: self.params.map(ParamSet::from),
        }
    }

    /// Excitation frequency of a cam test, `rpm/60·lobes` [Hz].
    #[must_use]
    pub fn excitation_frequency_hz(&self) -> Option<f64> {
        self.rpm.map(|rpm| rpm / 60.0 * f64::from(self.lobes))
    }

    /// How the parser reads the file under `limits`.
    #[must_use]
    pub fn parse_options(&self, limits: Limits) -> ParseOptions {
        ParseOptions {
            limits,
            default_length_unit: self.units.unwrap_or_default(),
            length_unit_stated: self.units.is_some(),
            fps: self.fps,
            tracks: self.tracks.clone(),
        }
    }

    /// What the analysis knows about the test (the cam's road amplitude is not known).
    #[must_use]
    pub fn analysis_context(&self) -> AnalysisContext {
        AnalysisContext {
            test: self.test,
            excitation_frequency_hz: self.excitation_frequency_hz(),
            road_amplitude_m: None,
            params: self.params,
        }
    }

    /// The metadata document stored with the run.
    #[must_use]
    pub fn stored_metadata(&self) -> StoredMetadata<'_> {
        StoredMetadata {
            test: self.test,
            rpm: self.rpm,
            lobes: self.lobes,
            excitation_frequency_hz: self.excitation_frequency_hz(),
            load_kg: self.load_kg,
            fps: self.fps,
            units: self.units.unwrap_or_default(),
            tracks: &self.tracks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> ExperimentSpec {
        ExperimentSpec {
            meta: RunMeta {
                name: "run".into(),
                tags: Default::default(),
                notes: None,
            },
            test: TestKind::Forced,
            rpm: Some(90.0),
            lobes: 2,
            load_kg: Some(1.0),
            params: Some(Params::TABLE1),
            fps: None,
            units: None,
            tracks: TrackSelection {
                sprung: Some("mass_A".into()),
                unsprung: None,
            },
            copy: false,
            force: false,
        }
    }

    fn key(spec: &ExperimentSpec) -> String {
        duplicate_key("local", &"0".repeat(64), &spec.reading_options())
    }

    #[test]
    fn every_reading_option_and_the_owner_change_the_key_and_labels_do_not() {
        let base = key(&spec());
        let changed: [fn(&mut ExperimentSpec); 9] = [
            |s| s.units = Some(LengthUnit::Cm),
            |s| s.fps = Some(59.94),
            |s| s.tracks.sprung = Some("mass B".into()),
            |s| s.tracks.unsprung = Some("mass B".into()),
            |s| s.test = TestKind::Free,
            |s| s.rpm = Some(100.0),
            |s| s.lobes = 1,
            |s| s.load_kg = None,
            |s| s.params = None,
        ];
        for change in changed {
            let mut s = spec();
            change(&mut s);
            assert_ne!(key(&s), base, "{s:?}");
        }
        let options = spec().reading_options();
        assert_ne!(duplicate_key("team:7", &"0".repeat(64), &options), base);
        assert_ne!(duplicate_key("local", &"1".repeat(64), &options), base);
        let mut labelled = spec();
        labelled.meta.name = "other".into();
        labelled.meta.tags.insert("group".into(), "2".into());
        labelled.copy = true;
        labelled.force = true;
        assert_eq!(key(&labelled), base);
        // The default unit stated or not, and a track named as Tracker's copy writes it.
        let mut same = spec();
        same.units = Some(LengthUnit::M);
        same.tracks.sprung = Some(" Mass A".into());
        assert_eq!(key(&same), base);
    }

    #[test]
    fn the_options_read_back_from_storage_give_the_same_key() {
        let s = spec();
        let stored = serde_json::to_value(s.stored_metadata()).unwrap();
        let params: Option<ParamSet> =
            serde_json::from_str(&serde_json::to_string(&s.params.map(ParamSet::from)).unwrap())
                .unwrap();
        // As the service reads it back: the document, then the run's parameters.
        let back = ReadingOptions {
            params,
            ..ReadingOptions::deserialize(&stored).unwrap()
        };
        assert_eq!(back, s.reading_options());
        assert_eq!(
            duplicate_key("local", "ab", &back),
            duplicate_key("local", "ab", &s.reading_options())
        );
    }
}
