//! Many parameter sets at once: the throughput engine behind sweeps.
//!
//! Independent parameter sets have no dependency between them, so they are advanced
//! together in blocks of [`LANES`] systems laid out as structure of arrays: each matrix
//! entry of Φ, Γ0 and Γ1 is an array over the block, and the inner loop over lanes is
//! plain arithmetic the compiler turns into SIMD. Every system sees the same road samples
//! and starts from the same state; only per-run summaries are kept, never the samples.
//!
//! Besides displacement, travel and acceleration statistics, each lane runs the ISO 2631-1
//! W_k filter ([`super::iso2631::WkFilter`], coefficients shared by the block) on its
//! sprung acceleration, and accumulates the dynamic tire force and the samples at which
//! the (linear) tire would pull on the road, i.e. would lift off. [`RunSummary::of_series`]
//! computes the same summary from a stored series; it is the kernel's reference and the
//! summary of nonlinear runs.

use super::STATES;
use super::channels::{Channel, SimulatedSeries};
use super::discrete::Discrete;
use super::iso2631::WkFilter;
use super::params::Params;
use serde::Serialize;

/// Systems advanced together in one block.
pub const LANES: usize = 8;

/// Summary metrics of one run of a batch, over all its samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct RunSummary {
    /// RMS sprung displacement [m].
    pub z_s_rms: f64,
    /// Largest |z_s| [m].
    pub z_s_max_abs: f64,
    /// RMS suspension travel z_s − z_u [m].
    pub travel_rms: f64,
    /// Largest |z_s − z_u| [m].
    pub travel_max_abs: f64,
    /// RMS sprung acceleration [m/s²].
    pub a_s_rms: f64,
    /// RMS of the W_k-weighted sprung acceleration [m/s²].
    pub a_s_wk_rms: f64,
    /// RMS dynamic tire force over the static tire load (m_s + m_u)·g [-].
    pub tire_load_rms_ratio: f64,
    /// Fraction of samples at which the tire force is not a push: lift-off for a
    /// nonlinear run, "would lift off" for a linear one [-].
    pub lift_off_fraction: f64,
}

impl RunSummary {
    /// The summary of a stored series, weighting `a_s` with `wk`.
    #[must_use]
    pub fn of_series(series: &SimulatedSeries, wk: &WkFilter) -> Self {
        let n = series.len().max(1) as f64;
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let travel = series.channel(Channel::Travel);
        let a_s = series.channel(Channel::AS);
        let tire = series.channel(Channel::TireForce);
        let weight = series.params.static_tire_load_n();
        let lifted = if series.terms.lift_off {
            let contact = series.channel(Channel::Contact);
            contact.iter().filter(|c| **c == 0.0).count()
        } else {
            tire.iter().filter(|f| **f < -weight).count()
        };
        Self {
            z_s_rms: rms(&series.z_s),
            z_s_max_abs: max_abs(&series.z_s),
            travel_rms: rms(&travel),
            travel_max_abs: max_abs(&travel),
            a_s_rms: rms(&a_s),
            a_s_wk_rms: rms(&wk.apply(&a_s)),
            tire_load_rms_ratio: rms(&tire) / weight,
            lift_off_fraction: lifted as f64 / n,
        }
    }
}

type Lane = [f64; LANES];

/// Per-block coefficients, one array per scalar of the single-run update.
struct Block {
    phi: [[Lane; STATES]; STATES],
    gamma0: [Lane; STATES],
    gamma1: [Lane; STATES],
    k_over_m: Lane,
    c_over_m: Lane,
    k_t: Lane,
    c_t: Lane,
    /// Minus the static tire load −(m_s + m_u)·g [N].
    neg_weight: Lane,
    wk: WkFilter,
}

impl Block {
    fn new(params: &[Params], step_s: f64, wk: &WkFilter) -> Self {
        let mut b = Self {
            phi: [[[0.0; LANES]; STATES]; STATES],
            gamma0: [[0.0; LANES]; STATES],
            gamma1: [[0.0; LANES]; STATES],
            k_over_m: [0.0; LANES],
            c_over_m: [0.0; LANES],
            k_t: [0.0; LANES],
            c_t: [0.0; LANES],
            neg_weight: [0.0; LANES],
            wk: *wk,
        };
        for lane in 0..LANES {
            // A short last block repeats its last system; those lanes are discarded.
            let p = &params[lane.min(params.len() - 1)];
            let d = Discrete::new(p, step_s);
            for i in 0..STATES {
                for j in 0..STATES {
                    b.phi[i][j][lane] = d.phi[(i, j)];
                }
                b.gamma0[i][lane] = d.gamma0[i];
                b.gamma1[i][lane] = d.gamma1[i];
            }
            b.k_over_m[lane] = p.k_s / p.m_s;
            b.c_over_m[lane] = p.c_s / p.m_s;
            b.k_t[lane] = p.k_t;
            b.c_t[lane] = p.c_t;
            b.neg_weight[lane] = -p.static_tire_load_n();
        }
        b
    }

    /// Always inlined, so that the wide-vector entry points below compile it with their
    /// target features.
    #[inline(always)]
    fn run(&self, q0: [f64; STATES], z_r: &[f64], step_s: f64) -> [RunSummary; LANES] {
        let mut x: [Lane; STATES] = q0.map(|v| [v; LANES]);
        let mut acc = Accumulators::default();
        let p = &self.phi;
        let (g0, g1) = (&self.gamma0, &self.gamma1);
        let fs = 1.0 / step_s;
        let mut slope = 0.0;
        for w in z_r.windows(2) {
            let (u0, u1) = (w[0], w[1]);
            slope = (u1 - u0) * fs;
            acc.add(self, &x, u0, slope);
            let mut y = [[0.0; LANES]; STATES];
            for (i, yi) in y.iter_mut().enumerate() {
                for l in 0..LANES {
                    yi[l] = (p[i][0][l] * x[0][l] + p[i][1][l] * x[1][l])
                        + (p[i][2][l] * x[2][l] + p[i][3][l] * x[3][l])
                        + (g0[i][l] * u0 + g1[i][l] * u1);
                }
            }
            x = y;
        }
        // The last sample keeps the slope of the last step, as the stored channels do.
        acc.add(self, &x, z_r.last().copied().unwrap_or(0.0), slope);
        let n = z_r.len().max(1) as f64;
        std::array::from_fn(|l| RunSummary {
            z_s_rms: (acc.sum_zs[l] / n).sqrt(),
            z_s_max_abs: acc.max_zs[l],
            travel_rms: (acc.sum_tr[l] / n).sqrt(),
            travel_max_abs: acc.max_tr[l],
            a_s_rms: (acc.sum_as[l] / n).sqrt(),
            a_s_wk_rms: (acc.sum_wk[l] / n).sqrt(),
            tire_load_rms_ratio: (acc.sum_tire[l] / n).sqrt() / -self.neg_weight[l],
            lift_off_fraction: acc.lifted[l] / n,
        })
    }
}

/// Running sums and maxima of a block's metrics, per lane.
#[derive(Default)]
struct Accumulators {
    sum_zs: Lane,
    max_zs: Lane,
    sum_tr: Lane,
    max_tr: Lane,
    sum_as: Lane,
    sum_wk: Lane,
    sum_tire: Lane,
    lifted: Lane,
    /// W_k cascade state: section, delay, lane.
    wk_state: [[Lane; 2]; 4],
}

impl Accumulators {
    /// Adds one sample of every lane. A method (not a closure) so that it can be forced
    /// inline into the wide-vector entry points; each stage is one loop over lanes so that
    /// every loop vectorises.
    #[inline(always)]
    fn add(&mut self, block: &Block, x: &[Lane; STATES], u: f64, u_dot: f64) {
        let mut v: Lane = [0.0; LANES];
        for l in 0..LANES {
            let zs = x[2][l];
            let tr = zs - x[0][l];
            let a_s = block.k_over_m[l] * (x[0][l] - zs) + block.c_over_m[l] * (x[1][l] - x[3][l]);
            self.sum_zs[l] += zs * zs;
            self.sum_tr[l] += tr * tr;
            self.sum_as[l] += a_s * a_s;
            let (azs, atr) = (zs.abs(), tr.abs());
            self.max_zs[l] = if azs > self.max_zs[l] {
                azs
            } else {
                self.max_zs[l]
            };
            self.max_tr[l] = if atr > self.max_tr[l] {
                atr
            } else {
                self.max_tr[l]
            };
            let tire = block.k_t[l] * (u - x[0][l]) + block.c_t[l] * (u_dot - x[1][l]);
            self.sum_tire[l] += tire * tire;
            self.lifted[l] += if tire < block.neg_weight[l] { 1.0 } else { 0.0 };
            v[l] = a_s;
        }
        // W_k cascade, transposed direct form II, section by section.
        for (sec, st) in block.wk.sections.iter().zip(self.wk_state.iter_mut()) {
            for l in 0..LANES {
                let y = sec.b[0] * v[l] + st[0][l];
                st[0][l] = sec.b[1] * v[l] - sec.a[0] * y + st[1][l];
                st[1][l] = sec.b[2] * v[l] - sec.a[1] * y;
                v[l] = y;
            }
        }
        for (sum, y) in self.sum_wk.iter_mut().zip(v) {
            *sum += y * y;
        }
    }
}

/// [`Block::run`] compiled for AVX-512 (eight f64 lanes per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn run_avx512(block: &Block, q0: [f64; STATES], z_r: &[f64], h: f64) -> [RunSummary; LANES] {
    block.run(q0, z_r, h)
}

/// [`Block::run`] compiled for AVX2 (four f64 lanes per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2(block: &Block, q0: [f64; STATES], z_r: &[f64], h: f64) -> [RunSummary; LANES] {
    block.run(q0, z_r, h)
}

/// Runs a block with the widest vectors this CPU has. Every path does the same arithmetic
/// in the same order (no fused multiply-add), so the results are identical bit for bit.
#[allow(unsafe_code)]
fn run_block(block: &Block, q0: [f64; STATES], z_r: &[f64], h: f64) -> [RunSummary; LANES] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F, checked on the line above.
            return unsafe { run_avx512(block, q0, z_r, h) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked on the line above.
            return unsafe { run_avx2(block, q0, z_r, h) };
        }
    }
    block.run(q0, z_r, h)
}

/// Simulates every parameter set on the same road samples from the same initial state
/// `q0 = [z_u, v_u, z_s, v_s]`, on `threads` threads, and returns one summary per set,
/// with W_k at the bench's own frequencies.
#[must_use]
pub fn simulate_batch(
    params: &[Params],
    step_s: f64,
    q0: [f64; STATES],
    z_r: &[f64],
    threads: usize,
) -> Vec<RunSummary> {
    simulate_batch_weighted(
        params,
        step_s,
        q0,
        z_r,
        threads,
        &WkFilter::new(step_s, 1.0),
    )
}

/// [`simulate_batch`] with the W_k filter `wk` (e.g. at full-car frequencies).
#[must_use]
pub fn simulate_batch_weighted(
    params: &[Params],
    step_s: f64,
    q0: [f64; STATES],
    z_r: &[f64],
    threads: usize,
    wk: &WkFilter,
) -> Vec<RunSummary> {
    let blocks: Vec<&[Params]> = params.chunks(LANES).collect();
    let threads = threads.clamp(1, blocks.len().max(1));
    let per_thread = blocks.len().div_ceil(threads);
    let mut out = Vec::with_capacity(params.len());
    std::thread::scope(|scope| {
        let handles: Vec<_> = blocks
            .chunks(per_thread.max(1))
            .map(|group| {
                scope.spawn(move || {
                    group
                        .iter()
                        .flat_map(|chunk| {
                            let block = Block::new(chunk, step_s, wk);
                            let summaries = run_block(&block, q0, z_r, step_s);
                            summaries.into_iter().take(chunk.len())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            match h.join() {
                Ok(part) => out.extend(part),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::excitation::{Excitation, Harmonic};
    use crate::model::linear::simulate_all;
    use crate::model::spec::{SimSpec, sample_count};

    fn rms(v: &[f64]) -> f64 {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    #[test]
    fn batch_summaries_equal_single_runs_including_a_short_last_block() {
        let params: Vec<Params> = (0..19)
            .map(|i| Params {
                k_s: 100.0 + 50.0 * f64::from(i),
                c_s: 2.0 + f64::from(i),
                ..Params::TABLE1
            })
            .collect();
        // 4 cm at 2.9 Hz: enough for the tire to pull at times (it would lift off).
        let excitation = Excitation::Harmonic(Harmonic {
            amplitude_m: 0.04,
            frequency_hz: 2.9,
            phase_deg: 0.0,
        });
        let rate = 500.0;
        let n = sample_count(4.0, rate).unwrap();
        let q0 = [0.001, 0.0, 0.002, 0.0];
        let grid = crate::model::grid::Grid {
            n_samples: n,
            sample_rate_hz: rate,
        };
        let z_r = excitation.sample(&grid);
        let batch = simulate_batch(&params, 1.0 / rate, q0, &z_r, 2);
        assert_eq!(batch.len(), params.len());
        for (p, summary) in params.iter().zip(&batch) {
            let single = simulate_all(&SimSpec {
                params: *p,
                excitation: excitation.clone(),
                initial: q0,
                duration_s: 4.0,
                sample_rate_hz: rate,
                n_samples: n,
            });
            let travel: Vec<f64> = single
                .channel(crate::model::channels::Channel::Travel)
                .into_owned();
            let a_s: Vec<f64> = single
                .channel(crate::model::channels::Channel::AS)
                .into_owned();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
            assert!(close(summary.z_s_rms, rms(&single.z_s)));
            assert!(close(summary.z_s_max_abs, max_abs(&single.z_s)));
            assert!(close(summary.travel_rms, rms(&travel)));
            assert!(close(summary.travel_max_abs, max_abs(&travel)));
            assert!(
                close(summary.a_s_rms, rms(&a_s)),
                "{} vs {}",
                summary.a_s_rms,
                rms(&a_s)
            );
            let reference = RunSummary::of_series(&single, &WkFilter::new(1.0 / rate, 1.0));
            for (a, b) in [
                (summary.a_s_wk_rms, reference.a_s_wk_rms),
                (summary.tire_load_rms_ratio, reference.tire_load_rms_ratio),
            ] {
                assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} vs {b}");
            }
            assert_eq!(summary.lift_off_fraction, reference.lift_off_fraction);
        }
        assert!(batch.iter().any(|s| s.lift_off_fraction > 0.0));
    }
}
