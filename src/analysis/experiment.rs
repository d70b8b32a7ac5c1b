//! An experiment as its uploader describes it: the run's name and tags, which test it is
//! (a free release or a cam-driven forced test), the cam and load, the bench's measured
//! parameters, and how to read the file (frame rate, length unit, which track is which).
//! Units: `rpm` in rev/min, `load_kg` in kg, `fps` in frames per second, parameters in SI.

use super::{AnalysisContext, TestKind};
use crate::ingest::{LengthUnit, Limits, ParseOptions, TrackSelection};
use crate::model::params::Params;
use crate::model::spec::RunMeta;
use serde::Serialize;

/// A validated upload's metadata.
#[derive(Debug, Clone, PartialEq)]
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

impl ExperimentSpec {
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
