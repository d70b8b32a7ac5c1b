//! The metrics a sweep reports per point, with their column names and how each one is read
//! from a run summary or the point's modal table.
//!
//! Units are SI at bench scale (Hz, m, m/s², dimensionless ratios); a scaled sweep adds
//! each metric at full scale as `NAME_full`.

use crate::model::batch::RunSummary;
use crate::model::modal::ModalTable;
use serde::{Deserialize, Serialize};

/// A metric a sweep reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    BodyFHz,
    BodyZeta,
    WheelHopFHz,
    WheelHopZeta,
    ASRmsMS2,
    ASWkRmsMS2,
    TravelMaxM,
    TravelRmsM,
    ZSRmsM,
    ZSMaxM,
    TireLoadRmsRatio,
    LiftOffFraction,
}

impl Metric {
    pub const ALL: [Self; 12] = [
        Self::BodyFHz,
        Self::BodyZeta,
        Self::WheelHopFHz,
        Self::WheelHopZeta,
        Self::ASRmsMS2,
        Self::ASWkRmsMS2,
        Self::TravelMaxM,
        Self::TravelRmsM,
        Self::ZSRmsM,
        Self::ZSMaxM,
        Self::TireLoadRmsRatio,
        Self::LiftOffFraction,
    ];

    /// The column name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::BodyFHz => "body_f_hz",
            Self::BodyZeta => "body_zeta",
            Self::WheelHopFHz => "wheel_hop_f_hz",
            Self::WheelHopZeta => "wheel_hop_zeta",
            Self::ASRmsMS2 => "a_s_rms_m_s2",
            Self::ASWkRmsMS2 => "a_s_wk_rms_m_s2",
            Self::TravelMaxM => "travel_max_m",
            Self::TravelRmsM => "travel_rms_m",
            Self::ZSRmsM => "z_s_rms_m",
            Self::ZSMaxM => "z_s_max_m",
            Self::TireLoadRmsRatio => "tire_load_rms_ratio",
            Self::LiftOffFraction => "lift_off_fraction",
        }
    }

    pub(super) fn is_modal(self) -> bool {
        matches!(
            self,
            Self::BodyFHz | Self::BodyZeta | Self::WheelHopFHz | Self::WheelHopZeta
        )
    }

    pub(super) fn needs_simulation(self) -> bool {
        !self.is_modal()
    }

    pub(super) fn of(self, summary: Option<&RunSummary>, modal: Option<&ModalTable>) -> f64 {
        let s = |f: fn(&RunSummary) -> f64| summary.map_or(f64::NAN, f);
        let m = |f: fn(&ModalTable) -> f64| modal.map_or(f64::NAN, f);
        match self {
            Self::BodyFHz => m(|t| t.body.f_natural_hz),
            Self::BodyZeta => m(|t| t.body.damping_ratio),
            Self::WheelHopFHz => m(|t| t.wheel_hop.f_natural_hz),
            Self::WheelHopZeta => m(|t| t.wheel_hop.damping_ratio),
            Self::ASRmsMS2 => s(|r| r.a_s_rms),
            Self::ASWkRmsMS2 => s(|r| r.a_s_wk_rms),
            Self::TravelMaxM => s(|r| r.travel_max_abs),
            Self::TravelRmsM => s(|r| r.travel_rms),
            Self::ZSRmsM => s(|r| r.z_s_rms),
            Self::ZSMaxM => s(|r| r.z_s_max_abs),
            Self::TireLoadRmsRatio => s(|r| r.tire_load_rms_ratio),
            Self::LiftOffFraction => s(|r| r.lift_off_fraction),
        }
    }
}
