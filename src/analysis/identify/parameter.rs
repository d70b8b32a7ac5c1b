//! The vocabulary of a fit: the parameters it may adjust and where each one lives in the
//! complete model.
//!
//! Physical parameters are in SI (kg, N/m, N·s/m, N); `offset` and `offset_u` are heights
//! in the track's frame [m], `t0` is a time on the track's clock [s] and `z0` a displacement
//! above equilibrium [m]. The wire names (`k_s`, `f_c_s`, `t0`, …) are those of the request
//! and of the reported estimates.

use crate::model::params::Params;
use crate::model::terms::Terms;
use serde::{Deserialize, Serialize};

/// A parameter the fit may adjust.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, utoipa::ToSchema)]
pub enum FitParam {
    #[serde(rename = "m_s")]
    MS,
    #[serde(rename = "m_u")]
    MU,
    #[serde(rename = "k_s")]
    KS,
    #[serde(rename = "c_s")]
    CS,
    #[serde(rename = "k_t")]
    KT,
    #[serde(rename = "c_t")]
    CT,
    #[serde(rename = "f_c_s")]
    FCS,
    #[serde(rename = "f_c_u")]
    FCU,
    /// Equilibrium height of the sprung marker in the track [m].
    #[serde(rename = "offset")]
    Offset,
    /// Equilibrium height of the unsprung marker [m] (fitted whenever z_u is).
    #[serde(rename = "offset_u")]
    OffsetU,
    /// Release time in the track's clock [s].
    #[serde(rename = "t0")]
    T0,
    /// Release displacement above equilibrium [m].
    #[serde(rename = "z0")]
    Z0,
}

impl FitParam {
    /// Every parameter, in the order of the wire names' list.
    pub const ALL: [Self; 12] = [
        Self::MS,
        Self::MU,
        Self::KS,
        Self::CS,
        Self::KT,
        Self::CT,
        Self::FCS,
        Self::FCU,
        Self::Offset,
        Self::OffsetU,
        Self::T0,
        Self::Z0,
    ];

    /// The wire names of [`Self::ALL`].
    pub const NAMES: [&'static str; 12] = [
        "m_s", "m_u", "k_s", "c_s", "k_t", "c_t", "f_c_s", "f_c_u", "offset", "offset_u", "t0",
        "z0",
    ];

    /// The wire name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::MS => "m_s",
            Self::MU => "m_u",
            Self::KS => "k_s",
            Self::CS => "c_s",
            Self::KT => "k_t",
            Self::CT => "c_t",
            Self::FCS => "f_c_s",
            Self::FCU => "f_c_u",
            Self::Offset => "offset",
            Self::OffsetU => "offset_u",
            Self::T0 => "t0",
            Self::Z0 => "z0",
        }
    }

    /// Whether the parameter is a physical one that must stay positive.
    #[must_use]
    pub fn is_positive(self) -> bool {
        !matches!(self, Self::Offset | Self::OffsetU | Self::T0 | Self::Z0)
    }

    pub(super) fn is_friction(self) -> bool {
        matches!(self, Self::FCS | Self::FCU)
    }
}

/// Read from its wire name as a string rather than as an enum, so that where the name is
/// the key of a map (a fit's `bounds`) an error's path records it: the pointer of a bad
/// bound is `/bounds/c_s/0`, where an enum key left only `/bounds/?/0`.
impl<'de> Deserialize<'de> for FitParam {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        Self::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| serde::de::Error::unknown_variant(&name, &Self::NAMES))
    }
}

/// The complete fitted model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FittedModel {
    pub params: Params,
    pub terms: Terms,
    pub offset_m: f64,
    pub offset_u_m: f64,
    pub t0_s: f64,
    pub z0_m: f64,
}

impl FittedModel {
    /// The field that parameter `p` sets.
    pub fn slot(&mut self, p: FitParam) -> &mut f64 {
        match p {
            FitParam::MS => &mut self.params.m_s,
            FitParam::MU => &mut self.params.m_u,
            FitParam::KS => &mut self.params.k_s,
            FitParam::CS => &mut self.params.c_s,
            FitParam::KT => &mut self.params.k_t,
            FitParam::CT => &mut self.params.c_t,
            FitParam::FCS => &mut self.terms.f_c_s,
            FitParam::FCU => &mut self.terms.f_c_u,
            FitParam::Offset => &mut self.offset_m,
            FitParam::OffsetU => &mut self.offset_u_m,
            FitParam::T0 => &mut self.t0_s,
            FitParam::Z0 => &mut self.z0_m,
        }
    }
}

/// The value that parameter `p` has in `m`.
pub(super) fn value_of(m: &FittedModel, p: FitParam) -> f64 {
    let mut m = *m;
    *m.slot(p)
}
