//! What analysing a simulated record holds at once, against what a job's memory budget
//! is charged for it ([`ANALYSIS_BUFFERS`] buffers of the analysed record's length), over
//! the excitations and record lengths that cost the analysis most (measured: up to 28.75
//! buffers, a 2.9 Hz forced record at the cap of analysed samples; 8 to 23 elsewhere).

use crate::alloc::peak_held_by;
use quartercar::analysis::{ANALYSIS_BUFFERS, AnalysisContext, analyse_run, analysed_record};
use quartercar::model::excitation::Excitation;
use quartercar::model::linear::simulate_all;
use quartercar::model::modal::modal_table;
use quartercar::model::params::Params;
use quartercar::model::spec::{SimSpec, sample_count};
use serde_json::json;

fn excitation_of(value: serde_json::Value) -> Excitation {
    serde_json::from_value(value).expect("an excitation")
}

#[test]
fn analysing_a_record_holds_no_more_than_its_job_is_charged() {
    let params = Params::TABLE1;
    let wheel_hop_hz = modal_table(&params).wheel_hop.f_natural_hz;
    let harmonic = json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 2.9});
    for (excitation, initial, rate_hz, duration_s) in [
        // Records at the cap, just past a power of two (the most padding of a transform)
        // and short ones.
        (harmonic.clone(), [0.0; 4], 1000.0, 250.0),
        (harmonic.clone(), [0.0; 4], 1000.0, 131.074),
        (harmonic.clone(), [0.0; 4], 1000.0, 65.538),
        (harmonic.clone(), [0.0; 4], 1000.0, 8.2),
        (harmonic, [0.0; 4], 60.0, 20.0),
        (
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 0.5}),
            [0.0; 4],
            1000.0,
            200.0,
        ),
        (
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 1.3}),
            [0.0; 4],
            1000.0,
            200.0,
        ),
        (
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 6.0}),
            [0.0; 4],
            1000.0,
            200.0,
        ),
        (
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 11.0}),
            [0.0; 4],
            1000.0,
            200.0,
        ),
        (
            json!({"kind": "harmonic", "amplitude_m": 0.01, "frequency_hz": 19.0}),
            [0.0; 4],
            10000.0,
            40.0,
        ),
        (
            json!({"kind": "chirp", "amplitude_m": 0.01, "f_start_hz": 0.5, "f_end_hz": 20.0}),
            [0.0; 4],
            500.0,
            400.0,
        ),
        (
            json!({"kind": "none"}),
            [0.0, 0.0, 0.02, 0.0],
            1000.0,
            100.0,
        ),
        (
            json!({"kind": "none"}),
            [0.0, 0.0, 0.02, 0.0],
            1000.0,
            65.538,
        ),
        (
            json!({"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 3, "length_scale": 0.1}),
            [0.0; 4],
            1000.0,
            250.0,
        ),
    ] {
        let excitation = excitation_of(excitation);
        let spec = SimSpec {
            params,
            excitation,
            initial,
            duration_s,
            sample_rate_hz: rate_hz,
            n_samples: sample_count(duration_s, rate_hz).unwrap(),
        };
        let series = simulate_all(&spec);
        let ctx = AnalysisContext::for_excitation(&spec.excitation, &params);
        let fastest = wheel_hop_hz.max(ctx.excitation_frequency_hz.unwrap_or(0.0));
        let record = analysed_record(series.len(), rate_hz, fastest);
        let (_, peak) = peak_held_by(|| {
            let t = record.times(rate_hz);
            let (z_s, z_u) = (record.pick(&series.z_s), record.pick(&series.z_u));
            analyse_run(&t, &z_s, Some(&z_u), &ctx)
        });
        let charged = ANALYSIS_BUFFERS * record.len() * 8;
        assert!(
            peak <= charged,
            "{:?} over {} samples: {peak} B held, {charged} B charged",
            spec.excitation,
            record.len()
        );
    }
}
