//! Adaptive Dormand–Prince 5(4) integration with dense output onto a uniform sample grid.
//!
//! The method is the classic DOPRI5 pair (Dormand & Prince 1980; Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.5): seven stages with the last one reused as the first of the
//! next step (FSAL), the 5th-order solution propagated, the embedded 4th-order one used
//! for the error estimate, and Hairer's 4th-order continuous extension (`contd5`) to fill
//! output samples that fall inside a step.
//!
//! Step-size control is the standard elementary controller on the RMS norm of the error
//! scaled by `atol + rtol·max(|y|, |y_new|)` per component, with a safety factor 0.9 and a
//! change limited to ×0.2…×5 per step (no growth right after a rejection). It needs no
//! event location: at a kink of the right-hand side (a tire leaving the road, a bump stop
//! engaging) the error estimate grows, the step is rejected and shrunk until the kink is
//! crossed within tolerance. Known discontinuities of the *input* are handled by the caller:
//! [`Dopri5::advance_to`] integrates one smooth segment and never steps past its end, and
//! the next segment starts with a fresh derivative, or reuses the last stage when the
//! caller says the right-hand side itself is continuous there (only its slope jumps).

use std::ops::ControlFlow;

/// Error tolerances of the integrator. Units are those of the state (m and m/s here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance per step [-].
    pub rtol: f64,
    /// Absolute tolerance per step, in state units.
    pub atol: f64,
}

impl Default for Tolerances {
    /// rtol 1e-8, atol 1e-8 (m and m/s): below the 1e-7 m at which a nonlinear run must
    /// agree with the exact linear engine (its test holds), and far below a video track's
    /// ~1e-4 m noise; rtol 1e-9 halved the speed of friction fits for nothing measurable.
    /// A smaller atol makes a body stuck by friction (velocity ~1e-5 m/s under the stiff
    /// tanh law) take very small steps.
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-8,
        }
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DopriError {
    /// The step fell below round-off of the time: the problem is too stiff or singular.
    #[error("step size underflow at t = {t_s} s: the system is too stiff for the integrator")]
    StepUnderflow { t_s: f64 },
    /// The step budget ran out.
    #[error("more than {steps} integration steps: the system is too stiff for the integrator")]
    TooManySteps { steps: u64 },
    /// The state stopped being finite.
    #[error("the state became non-finite at t = {t_s} s")]
    NonFinite { t_s: f64 },
    /// The sample callback asked to stop.
    #[error("stopped by the caller")]
    Stopped,
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}

// Butcher tableau of DOPRI5.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// 5th-order weights minus the embedded 4th-order ones.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Where the next output samples are: `t_j = j / sample_rate_hz` for `next ≤ j < n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleCursor {
    pub next: usize,
    pub n: usize,
    pub sample_rate_hz: f64,
}

impl SampleCursor {
    fn time(&self, j: usize) -> f64 {
        j as f64 / self.sample_rate_hz
    }
}

/// A system `y' = f(u(t), y)` whose time dependence enters through an input `u(t)` that
/// does not depend on the state (the road, here). Each step evaluates the inputs of all its
/// stages before the stages themselves, so that work overlaps the stages' dependency chain.
pub trait System<const N: usize> {
    /// What the derivative needs from the time.
    type Input: Copy;
    /// The input at `t`.
    fn input(&self, t: f64) -> Self::Input;
    /// The derivative at state `y` under input `u`.
    fn derivative(&self, u: Self::Input, y: &[f64; N]) -> [f64; N];
}

/// A plain right-hand side `f(t, y)`: the input is the time itself.
impl<const N: usize, F: Fn(f64, &[f64; N]) -> [f64; N]> System<N> for F {
    type Input = f64;

    #[inline(always)]
    fn input(&self, t: f64) -> f64 {
        t
    }

    #[inline(always)]
    fn derivative(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self(t, y)
    }
}

/// The integrator's state between segments: time, state, and the step to try next.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    pub t: f64,
    pub y: [f64; N],
    h: f64,
    tol: Tolerances,
    max_steps: u64,
    pub stats: Stats,
    /// The derivative at `(t, y)` from the last step (FSAL), while it is still valid.
    k_last: Option<[f64; N]>,
}

/// `y + h·Σ c·k` over `terms`, whose last stage is the one just computed: everything but
/// its product is summed first, so the stage waits on one multiply-add, not the whole sum.
#[inline(always)]
fn combine<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let Some(((c_last, k_last), earlier)) = terms.split_last() else {
        return *y;
    };
    let h_last = h * c_last;
    std::array::from_fn(|i| {
        let mut s = 0.0;
        for (c, k) in earlier {
            s += c * k[i];
        }
        (y[i] + h * s) + h_last * k_last[i]
    })
}

impl<const N: usize> Dopri5<N> {
    /// Starts at `(t0, y0)` with first trial step `h0` [s]; at most `max_steps` steps in all.
    #[must_use]
    pub fn new(t0: f64, y0: [f64; N], h0: f64, tol: Tolerances, max_steps: u64) -> Self {
        Self {
            t: t0,
            y: y0,
            h: h0,
            tol,
            max_steps,
            stats: Stats::default(),
            k_last: None,
        }
    }

    /// Integrates `system` from the current time to `t_end`, landing exactly on it,
    /// and calls `emit(j, y(t_j))` for every sample of `cursor` with `t < t_j ≤ t_end`
    /// (dense output inside steps, the step's end when it falls on a sample). The system
    /// must be smooth enough on `(t, t_end)`; discontinuities belong at segment ends. With
    /// `continuous`, it equals the previous segment's right-hand side at the current
    /// point (only its derivatives jump), so the last stage is reused as the first.
    ///
    /// # Errors
    /// [`DopriError`] when the step underflows, the budget runs out, the state is not
    /// finite, or `emit` breaks.
    pub fn advance_to(
        &mut self,
        system: &impl System<N>,
        t_end: f64,
        cursor: &mut SampleCursor,
        continuous: bool,
        emit: &mut impl FnMut(usize, &[f64; N]) -> ControlFlow<()>,
    ) -> Result<(), DopriError> {
        let mut k1 = match self.k_last.take() {
            Some(k) if continuous => k,
            _ => {
                self.stats.evaluations += 1;
                system.derivative(system.input(self.t), &self.y)
            }
        };
        let mut last_rejected = false;
        while self.t < t_end {
            if self.stats.accepted + self.stats.rejected >= self.max_steps {
                return Err(DopriError::TooManySteps {
                    steps: self.max_steps,
                });
            }
            let remaining = t_end - self.t;
            let lands = self.h >= remaining * (1.0 - 1e-12);
            let h = if lands { remaining } else { self.h };
            if h <= 1e-14 * self.t.abs().max(1.0) {
                return Err(DopriError::StepUnderflow { t_s: self.t });
            }
            let (t, y) = (self.t, &self.y);
            let t_new = if lands { t_end } else { t + h };
            let at_end = system.input(t + h);
            let u = [
                system.input(t + C2 * h),
                system.input(t + C3 * h),
                system.input(t + C4 * h),
                system.input(t + C5 * h),
                at_end,
                // The sixth stage and the new point share their time unless a landing step
                // rounded it to the segment end.
                if t_new == t + h {
                    at_end
                } else {
                    system.input(t_new)
                },
            ];
            let f = |u, y: &[f64; N]| system.derivative(u, y);
            let k2 = f(u[0], &combine(y, h, &[(A21, &k1)]));
            let k3 = f(u[1], &combine(y, h, &[(A31, &k1), (A32, &k2)]));
            let k4 = f(u[2], &combine(y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]));
            let k5 = f(
                u[3],
                &combine(y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
            );
            let k6 = f(
                u[4],
                &combine(
                    y,
                    h,
                    &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                ),
            );
            let y_new = combine(
                y,
                h,
                &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
            );
            // The error scales depend on y_new only: their reciprocals are ready before k7.
            let inv_scale: [f64; N] = std::array::from_fn(|i| {
                1.0 / (self.tol.atol + self.tol.rtol * y[i].abs().max(y_new[i].abs()))
            });
            let k7 = f(u[5], &y_new);
            self.stats.evaluations += 6;
            let mut sum = 0.0;
            for i in 0..N {
                let err = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let scaled = err * inv_scale[i];
                sum += scaled * scaled;
            }
            let err = (sum / N as f64).sqrt();
            if !err.is_finite() {
                if h <= 1e-10 * t.abs().max(1.0) {
                    return Err(DopriError::NonFinite { t_s: t });
                }
                // An overflow in a too-large trial step: shrink hard and retry.
                self.h = h * 0.1;
                self.stats.rejected += 1;
                last_rejected = true;
                continue;
            }
            let factor = step_factor(err);
            if err <= 1.0 {
                self.stats.accepted += 1;
                while cursor.next < cursor.n {
                    let tj = cursor.time(cursor.next);
                    if tj > t_new {
                        break;
                    }
                    if tj > t {
                        let yj = if tj == t_new {
                            y_new
                        } else {
                            dense(y, &y_new, h, (tj - t) / h, [&k1, &k3, &k4, &k5, &k6, &k7])
                        };
                        if emit(cursor.next, &yj).is_break() {
                            return Err(DopriError::Stopped);
                        }
                    }
                    cursor.next += 1;
                }
                self.t = t_new;
                self.y = y_new;
                k1 = k7;
                self.k_last = Some(k7);
                // A landing step was cut short: keep the controller's proposal for the
                // full step rather than the clipped one.
                let base = if lands { self.h.max(h) } else { h };
                self.h = if last_rejected {
                    base * factor.min(1.0)
                } else {
                    base * factor
                };
                last_rejected = false;
            } else {
                self.stats.rejected += 1;
                self.h = h * factor.min(1.0);
                last_rejected = true;
            }
        }
        Ok(())
    }
}

/// The elementary controller's step change `0.9·err^(−1/5)`, limited to ×0.2…×5.
///
/// The fifth root is taken by three Newton steps on `y⁻⁵ = err` from a guess read off the
/// exponent bits (7 % off at worst), good to 1e-5 relative: `powf` cost as much as a stage
/// and sits on the path from one step to the next. (Two steps, good to 1e-3, made the
/// friction fit benchmark a third slower.)
#[inline]
fn step_factor(err: f64) -> f64 {
    // 0.9·err^(−1/5) is 5 at err = (0.9/5)⁵ and 0.2 at err = (0.9/0.2)⁵.
    const GROW_LIMIT_ERR: f64 = 1.889_568e-4;
    const SHRINK_LIMIT_ERR: f64 = 1_845.281_25;
    if err <= GROW_LIMIT_ERR {
        return 5.0;
    }
    if err >= SHRINK_LIMIT_ERR {
        return 0.2;
    }
    // bits(x^(−1/5)) ≈ 1.2·bits(1.0) − bits(x)/5 (the exponent field is a log₂).
    const ONE_BITS: f64 = 4_607_182_418_800_017_408.0;
    let guess_bits = 1.2 * ONE_BITS - err.to_bits() as f64 * 0.2;
    let mut y = f64::from_bits(guess_bits as u64);
    for _ in 0..3 {
        let y2 = y * y;
        y *= (6.0 - err * y2 * y2 * y) * 0.2;
    }
    0.9 * y
}

/// Hairer's continuous extension of one DOPRI5 step at `theta = (t − t0)/h ∈ (0, 1)`.
#[inline]
fn dense<const N: usize>(
    y0: &[f64; N],
    y1: &[f64; N],
    h: f64,
    theta: f64,
    [k1, k3, k4, k5, k6, k7]: [&[f64; N]; 6],
) -> [f64; N] {
    let theta1 = 1.0 - theta;
    std::array::from_fn(|i| {
        let ydiff = y1[i] - y0[i];
        let bspl = h * k1[i] - ydiff;
        let r4 = ydiff - h * k7[i] - bspl;
        let r5 = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        y0[i] + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_oscillator(omega: f64, t_end: f64, fs: f64, tol: Tolerances) -> (Vec<[f64; 2]>, Stats) {
        let f = |_t: f64, y: &[f64; 2]| [y[1], -omega * omega * y[0]];
        let n = (t_end * fs).round() as usize + 1;
        let mut out = vec![[0.0; 2]; n];
        out[0] = [1.0, 0.0];
        let mut cursor = SampleCursor {
            next: 1,
            n,
            sample_rate_hz: fs,
        };
        let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-3, tol, 1_000_000);
        d.advance_to(&f, t_end, &mut cursor, false, &mut |j, y| {
            out[j] = *y;
            ControlFlow::Continue(())
        })
        .unwrap();
        (out, d.stats)
    }

    #[test]
    fn step_factor_is_the_controllers_fifth_root_within_its_limits() {
        let mut err: f64 = 1e-6;
        while err < 1e5 {
            let exact = (0.9 * err.powf(-0.2)).clamp(0.2, 5.0);
            let got = step_factor(err);
            assert!((got / exact - 1.0).abs() < 1e-5, "{err}: {got} vs {exact}");
            err *= 1.013;
        }
    }

    #[test]
    fn harmonic_oscillator_matches_cosine_on_every_sample_including_dense_ones() {
        let omega = 2.0 * std::f64::consts::PI * 1.7;
        // 60 Hz output with steps much longer than a frame: most samples are dense output.
        let tight = Tolerances {
            rtol: 1e-9,
            atol: 1e-12,
        };
        let (out, stats) = run_oscillator(omega, 10.0, 60.0, tight);
        let worst = out
            .iter()
            .enumerate()
            .map(|(j, y)| (y[0] - (omega * j as f64 / 60.0).cos()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-8, "{worst}");
        assert!(stats.accepted > 10);
    }

    #[test]
    fn error_falls_with_the_tolerance() {
        let omega = 10.0;
        let err = |rtol: f64| {
            let (out, _) = run_oscillator(
                omega,
                5.0,
                100.0,
                Tolerances {
                    rtol,
                    atol: rtol * 1e-3,
                },
            );
            out.iter()
                .enumerate()
                .map(|(j, y)| (y[0] - (omega * j as f64 / 100.0).cos()).abs())
                .fold(0.0, f64::max)
        };
        let (loose, tight) = (err(1e-5), err(1e-9));
        assert!(tight < loose / 100.0, "{loose} vs {tight}");
    }

    #[test]
    fn lands_exactly_on_the_segment_end() {
        let f = |_t: f64, y: &[f64; 1]| [-y[0]];
        let mut cursor = SampleCursor {
            next: 1,
            n: 11,
            sample_rate_hz: 10.0,
        };
        let tight = Tolerances {
            rtol: 1e-10,
            atol: 1e-12,
        };
        let mut d = Dopri5::new(0.0, [1.0], 0.37, tight, 10_000);
        let mut seen = Vec::new();
        d.advance_to(&f, 0.5, &mut cursor, false, &mut |j, _| {
            seen.push(j);
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(d.t, 0.5);
        assert_eq!(seen, [1, 2, 3, 4, 5]);
        assert!((d.y[0] - (-0.5f64).exp()).abs() < 1e-10);
    }

    #[test]
    fn a_runaway_system_reports_the_step_budget_instead_of_looping() {
        let f = |_t: f64, y: &[f64; 1]| [1e6 * y[0].abs().sqrt() * y[0].signum() + 1e9];
        let mut cursor = SampleCursor {
            next: 1,
            n: 2,
            sample_rate_hz: 1.0,
        };
        let mut d = Dopri5::new(0.0, [1.0], 1e-3, Tolerances::default(), 50);
        let r = d.advance_to(&f, 1.0, &mut cursor, false, &mut |_, _| {
            ControlFlow::Continue(())
        });
        assert!(r.is_err());
    }
}
