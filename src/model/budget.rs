//! Work budgets: how much one job may compute and allocate, counted where the work happens.
//!
//! A [`Meter`] carries a job's [`Budget`] and what it has used so far; the engines charge
//! it before they allocate and as they step, the fit at every model evaluation:
//!
//! - **steps**: integrator steps over all the job's simulations (one per sample of the
//!   exact linear engine, every accepted or rejected step of the adaptive integrator, a
//!   point-sample of a sweep's batch);
//! - **evaluations**: model evaluations of a fit (every simulation the solver asks for,
//!   Jacobian columns included);
//! - **memory**: bytes the job's sample buffers hold at once [B]: each simulation's
//!   buffers are charged before they are allocated and given back when its engine returns
//!   ([`Held`]), so a sweep's simulations running side by side, and the traces it keeps
//!   while it simulates the next, count together.
//!
//! Wall time is the fourth budget; it is read from the clock, so the shell checks it in
//! the progress callback the engines call (see `jobs`). The meter is shared between a
//! sweep's threads: its counters are atomic.

use std::sync::atomic::{AtomicU64, Ordering};

/// One of the limits of a job's budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Resource {
    /// Integrator steps over all simulations.
    Steps,
    /// Model evaluations of a fit.
    Evaluations,
    /// Bytes of the sample buffers the job holds at once.
    Memory,
    /// Seconds of wall time.
    WallTime,
}

impl Resource {
    /// The unit the limit is counted in.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Steps => "integrator steps",
            Self::Evaluations => "model evaluations",
            Self::Memory => "bytes",
            Self::WallTime => "seconds",
        }
    }

    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Steps => "steps",
            Self::Evaluations => "evaluations",
            Self::Memory => "memory",
            Self::WallTime => "wall_time",
        }
    }
}

/// A budget ran out: which one, its limit, and what the work needed (at least).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the job's {} budget is exhausted: it needs at least {needed} {}, the limit is {limit}", .resource.name(), .resource.unit())]
pub struct Exceeded {
    pub resource: Resource,
    pub limit: u64,
    pub needed: u64,
}

/// Why work stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Halted {
    /// Its control said stop.
    Cancelled,
    OverBudget(Exceeded),
}

/// The limits of one job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Most integrator steps over all the job's simulations.
    pub steps: u64,
    /// Most model evaluations of a fit.
    pub evaluations: u64,
    /// Most bytes the job's sample buffers may hold at once [B].
    pub memory_bytes: u64,
}

impl Budget {
    /// No limit at all (tests, benchmarks).
    pub const UNLIMITED: Self = Self {
        steps: u64::MAX,
        evaluations: u64::MAX,
        memory_bytes: u64::MAX,
    };
}

impl Default for Budget {
    /// 4·10⁹ steps (a minute or two of the exact engine), 20 000 evaluations (several
    /// fits with friction), 512 MiB of sample buffers (over 10 M samples of every channel
    /// of one simulation).
    fn default() -> Self {
        Self {
            steps: 4_000_000_000,
            evaluations: 20_000,
            memory_bytes: 512 << 20,
        }
    }
}

/// A job's budget and what it has used.
#[derive(Debug)]
pub struct Meter {
    budget: Budget,
    steps: AtomicU64,
    evaluations: AtomicU64,
    /// Bytes of sample buffers held now.
    held: AtomicU64,
}

/// Sample buffers charged to a job's memory budget: given back when this is dropped.
#[derive(Debug)]
#[must_use = "the buffers are charged only while this lives"]
pub struct Held<'a> {
    meter: &'a Meter,
    bytes: u64,
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        self.meter.held.fetch_sub(self.bytes, Ordering::Relaxed);
    }
}

impl Meter {
    #[must_use]
    pub fn new(budget: Budget) -> Self {
        Self {
            budget,
            steps: AtomicU64::new(0),
            evaluations: AtomicU64::new(0),
            held: AtomicU64::new(0),
        }
    }

    /// A meter without limits.
    #[must_use]
    pub fn unlimited() -> Self {
        Self::new(Budget::UNLIMITED)
    }

    #[must_use]
    pub fn budget(&self) -> Budget {
        self.budget
    }

    /// Adds `used` to a counter unless the total would pass `limit`.
    fn charge(
        counter: &AtomicU64,
        used: u64,
        limit: u64,
        resource: Resource,
    ) -> Result<(), Exceeded> {
        let before = counter.fetch_add(used, Ordering::Relaxed);
        let total = before.saturating_add(used);
        if total > limit {
            return Err(Exceeded {
                resource,
                limit,
                needed: total,
            });
        }
        Ok(())
    }

    /// Charges `n` integrator steps.
    ///
    /// # Errors
    /// [`Exceeded`] when the job's steps would pass the budget.
    pub fn charge_steps(&self, n: u64) -> Result<(), Exceeded> {
        Self::charge(&self.steps, n, self.budget.steps, Resource::Steps)
    }

    /// Steps still allowed (0 when the budget is spent).
    #[must_use]
    pub fn steps_left(&self) -> u64 {
        self.budget
            .steps
            .saturating_sub(self.steps.load(Ordering::Relaxed))
    }

    /// Charges one model evaluation.
    ///
    /// # Errors
    /// [`Exceeded`] when the evaluations would pass the budget.
    pub fn charge_evaluation(&self) -> Result<(), Exceeded> {
        Self::charge(
            &self.evaluations,
            1,
            self.budget.evaluations,
            Resource::Evaluations,
        )
    }

    /// Charges `channels` buffers of `samples` values each to the memory budget, before
    /// they are allocated, for as long as the returned [`Held`] lives.
    ///
    /// # Errors
    /// [`Exceeded`] when they and what the job holds already would pass the budget
    /// (nothing is charged then).
    pub fn hold(&self, channels: usize, samples: usize) -> Result<Held<'_>, Exceeded> {
        let bytes = (channels as u64)
            .saturating_mul(samples as u64)
            .saturating_mul(std::mem::size_of::<f64>() as u64);
        let limit = self.budget.memory_bytes;
        self.held
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |held| {
                held.checked_add(bytes).filter(|total| *total <= limit)
            })
            .map(|_| Held { meter: self, bytes })
            .map_err(|held| Exceeded {
                resource: Resource::Memory,
                limit,
                needed: held.saturating_add(bytes),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_counted_over_charges_and_refused_past_the_limit() {
        let meter = Meter::new(Budget {
            steps: 100,
            ..Budget::UNLIMITED
        });
        assert!(meter.charge_steps(60).is_ok());
        assert_eq!(meter.steps_left(), 40);
        let e = meter.charge_steps(41).unwrap_err();
        assert_eq!(
            e,
            Exceeded {
                resource: Resource::Steps,
                limit: 100,
                needed: 101
            }
        );
        assert_eq!(meter.steps_left(), 0);
    }

    #[test]
    fn evaluations_stop_at_the_limit() {
        let meter = Meter::new(Budget {
            evaluations: 3,
            ..Budget::UNLIMITED
        });
        assert!((0..3).all(|_| meter.charge_evaluation().is_ok()));
        assert_eq!(
            meter.charge_evaluation().unwrap_err().resource,
            Resource::Evaluations
        );
    }

    #[test]
    fn buffers_are_charged_in_bytes_without_overflow() {
        let meter = Meter::new(Budget {
            memory_bytes: 8 * 4 * 1000,
            ..Budget::UNLIMITED
        });
        drop(meter.hold(4, 1000).unwrap());
        let e = meter.hold(4, 1001).unwrap_err();
        assert_eq!((e.resource, e.needed), (Resource::Memory, 8 * 4 * 1001));
        let huge = meter.hold(usize::MAX, usize::MAX).unwrap_err();
        assert_eq!(huge.needed, u64::MAX);
        assert!(huge.to_string().contains("memory budget"), "{huge}");
    }

    #[test]
    fn buffers_held_at_once_count_together_until_they_are_given_back() {
        let meter = Meter::new(Budget {
            memory_bytes: 8 * 1000,
            ..Budget::UNLIMITED
        });
        let first = meter.hold(1, 600).unwrap();
        // 600 + 600 values would pass the 1 000 the budget allows at once.
        let e = meter.hold(1, 600).unwrap_err();
        assert_eq!((e.limit, e.needed), (8000, 8 * 1200));
        // A refusal charged nothing: what is left still fits.
        let second = meter.hold(1, 400).unwrap();
        assert!(meter.hold(1, 1).is_err());
        drop(first);
        let third = meter.hold(1, 600).unwrap();
        drop((second, third));
        drop(meter.hold(1, 1000).unwrap());
        // Charges from several threads add up the same way.
        std::thread::scope(|s| {
            let held: Vec<_> = (0..4)
                .map(|_| s.spawn(|| meter.hold(1, 250).is_ok()))
                .collect();
            assert!(held.into_iter().all(|h| h.join().unwrap()));
        });
        assert!(
            meter.hold(1, 1000).is_ok(),
            "every thread's buffers were given back"
        );
    }
}
