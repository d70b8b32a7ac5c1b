//! `quartercar modal PARAMS.json`: the modal table of a parameter set (or of the body of
//! `POST /api/v1/modal`) and the peak of its frequency response.

use super::output::read_json;
use crate::model::params::ParamSet;
use crate::service::model::modal;
use crate::wire::model::ModalRequest;
use std::path::PathBuf;

pub(super) fn run(path: &PathBuf) -> anyhow::Result<()> {
    let request: ModalRequest = match read_json(path) {
        Ok(r) => r,
        Err(first) => match read_json::<ParamSet>(path) {
            Ok(params) => ModalRequest {
                params,
                f_min_hz: None,
                f_max_hz: None,
                points: None,
            },
            Err(_) => return Err(first),
        },
    };
    let (params, grid) =
        <_>::try_from(&request).map_err(|e: crate::model::validation::ValidationError| {
            anyhow::anyhow!("{}: {e}", path.display())
        })?;
    let response = modal(&params, &grid);
    let m = &response.modal;
    println!("mode       f_undamped_hz  f_natural_hz  f_damped_hz  damping_ratio");
    for (name, mode) in [("body", m.body), ("wheel_hop", m.wheel_hop)] {
        println!(
            "{name:<10} {:>13.4} {:>13.4} {:>12.4} {:>14.4}",
            mode.f_undamped_hz, mode.f_natural_hz, mode.f_damped_hz, mode.damping_ratio
        );
    }
    let peak = response.frequency_response.z_s_peak;
    println!("peak |z_s/z_r| = {:.4} at {:.4} Hz", peak.mag, peak.f_hz);
    Ok(())
}
