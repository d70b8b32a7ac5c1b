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
//! - **memory**: bytes one simulation may hold in its sample buffers [B], checked before
//!   they are allocated.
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
    /// Bytes of one simulation's sample buffers.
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
    /// Most bytes one simulation may hold in its sample buffers [B].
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
    /// fits with friction), 512 MiB per simulation (over 10 M samples of every channel).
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
}

impl Meter {
    #[must_use]
    pub fn new(budget: Budget) -> Self {
        Self {
            budget,
            steps: AtomicU64::new(0),
            evaluations: AtomicU64::new(0),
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

    /// Checks that `channels` buffers of `samples` values each fit the memory budget,
    /// before they are allocated.
    ///
    /// # Errors
    /// [`Exceeded`] when they would not.
    pub fn check_buffers(&self, channels: usize, samples: usize) -> Result<(), Exceeded> {
        let bytes = (channels as u64)
            .saturating_mul(samples as u64)
            .saturating_mul(std::mem::size_of::<f64>() as u64);
        if bytes > self.budget.memory_bytes {
            return Err(Exceeded {
                resource: Resource::Memory,
                limit: self.budget.memory_bytes,
                needed: bytes,
            });
        }
        Ok(())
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
    fn buffers_are_checked_in_bytes_without_overflow() {
        let meter = Meter::new(Budget {
            memory_bytes: 8 * 4 * 1000,
            ..Budget::UNLIMITED
        });
        assert!(meter.check_buffers(4, 1000).is_ok());
        let e = meter.check_buffers(4, 1001).unwrap_err();
        assert_eq!((e.resource, e.needed), (Resource::Memory, 8 * 4 * 1001));
        let huge = meter.check_buffers(usize::MAX, usize::MAX).unwrap_err();
        assert_eq!(huge.needed, u64::MAX);
        assert!(huge.to_string().contains("memory budget"), "{huge}");
    }
}
