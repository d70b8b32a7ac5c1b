//! `quartercar modal PARAMS.json`: the modal table of a parameter set (or of the body of
//! `POST /api/v1/modal`) and its frequency response: the table with the response's peak,
//! or the whole response as CSV, or the API's answer as JSON.

use super::output::{columns, parse_file, read_file, write_output};
use crate::model::params::ParamSet;
use crate::model::validation::ValidationError;
use crate::service::model::modal;
use crate::wire::model::{ModalRequest, ModalResponse};
use clap::ValueEnum;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// What `modal` prints.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ModalFormat {
    /// The modes and the peak of |z_s/z_r|.
    Table,
    /// The frequency response, one row per frequency: f_hz, then the magnitude and phase
    /// of z_s/z_r, z_u/z_r and travel/z_r.
    Csv,
    /// The answer of POST /api/v1/modal: parameters, modes, frequency response.
    Json,
}

/// Whether a spec file is a request body (it has `params`) or a bare parameter set.
#[derive(Deserialize)]
struct Shape {
    params: Option<serde::de::IgnoredAny>,
}

/// The request in `path`: a body with `params`, or a bare parameter set (read as one, so
/// that its own mistakes are the ones reported).
fn read_request(path: &Path) -> anyhow::Result<ModalRequest> {
    let bytes = read_file(path)?;
    let is_body = parse_file::<Shape>(path, &bytes).is_ok_and(|s| s.params.is_some());
    if is_body {
        return parse_file(path, &bytes);
    }
    Ok(ModalRequest {
        params: parse_file::<ParamSet>(path, &bytes)?,
        f_min_hz: None,
        f_max_hz: None,
        points: None,
    })
}

pub(super) fn run(path: &Path, format: ModalFormat, out: Option<&PathBuf>) -> anyhow::Result<()> {
    let request = read_request(path)?;
    let (params, grid) = <_>::try_from(&request)
        .map_err(|e: ValidationError| anyhow::anyhow!("{}: {e}", path.display()))?;
    let response = modal(&params, &grid);
    let text = match format {
        ModalFormat::Table => table(&response),
        ModalFormat::Csv => {
            let r = &response.frequency_response;
            columns(
                super::OutputFormat::Csv,
                &[
                    ("f_hz", &r.f_hz),
                    ("z_s_mag", &r.z_s.mag),
                    ("z_s_phase_deg", &r.z_s.phase_deg),
                    ("z_u_mag", &r.z_u.mag),
                    ("z_u_phase_deg", &r.z_u.phase_deg),
                    ("travel_mag", &r.travel.mag),
                    ("travel_phase_deg", &r.travel.phase_deg),
                ],
            )
        }
        ModalFormat::Json => serde_json::to_string(&response)? + "\n",
    };
    write_output(out, &text)
}

fn table(response: &ModalResponse) -> String {
    let m = &response.modal;
    let mut text =
        String::from("mode       f_undamped_hz  f_natural_hz  f_damped_hz  damping_ratio\n");
    for (name, mode) in [("body", m.body), ("wheel_hop", m.wheel_hop)] {
        text.push_str(&format!(
            "{name:<10} {:>13.4} {:>13.4} {:>12.4} {:>14.4}\n",
            mode.f_undamped_hz, mode.f_natural_hz, mode.f_damped_hz, mode.damping_ratio
        ));
    }
    let peak = response.frequency_response.z_s_peak;
    text.push_str(&format!(
        "peak |z_s/z_r| = {:.4} at {:.4} Hz\n",
        peak.mag, peak.f_hz
    ));
    text
}
