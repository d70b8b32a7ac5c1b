//! Engine benchmarks with divan: the `quartercar bench` cases, run as `cargo bench --bench engine`.

use divan::counter::ItemsCount;
use quartercar::bench::{harmonic_spec, sweep_params};
use quartercar::model::batch::simulate_batch;
use quartercar::model::discrete::Discrete;
use quartercar::model::linear::simulate_all;
use quartercar::model::params::Params;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

/// Table 1, harmonic 0.01 m at 2.9 Hz, 10 s at 1 kHz and at 100 kHz.
#[divan::bench(args = [1_000.0, 100_000.0])]
fn linear_single(bencher: divan::Bencher, sample_rate_hz: f64) {
    let spec = harmonic_spec(sample_rate_hz);
    bencher
        .counter(ItemsCount::new(spec.n_samples))
        .bench(|| simulate_all(divan::black_box(&spec)));
}

/// 1 000 parameter sets, 10 s at 1 kHz each, summaries only, on all cores.
#[divan::bench]
fn linear_sweep_1000(bencher: divan::Bencher) {
    let spec = harmonic_spec(1000.0);
    let params = sweep_params();
    let z_r = spec.excitation.sample(&spec.grid());
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    bencher
        .counter(ItemsCount::new(params.len() * spec.n_samples))
        .bench(|| simulate_batch(&params, spec.step_s(), [0.0; 4], &z_r, threads));
}

/// Discretising one parameter set (the 6×6 matrix exponential).
#[divan::bench]
fn discretise_one_parameter_set() -> Discrete {
    Discrete::new(divan::black_box(&Params::TABLE1), 1e-3)
}

/// The harmonic run of `linear_single` at 1 kHz with 0.3 N of body friction and tire
/// lift-off, through the adaptive integrator.
#[divan::bench]
fn nonlinear_single_10k(bencher: divan::Bencher) {
    let spec = harmonic_spec(1000.0);
    let terms = quartercar::bench::nonlinear_terms();
    let meter = quartercar::model::budget::Meter::unlimited();
    bencher.counter(ItemsCount::new(spec.n_samples)).bench(|| {
        quartercar::model::nonlinear::simulate(divan::black_box(&spec), &terms, &meter, &mut |_| {
            std::ops::ControlFlow::Continue(())
        })
    });
}
