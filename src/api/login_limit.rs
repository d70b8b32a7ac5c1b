//! Limits on sign-in attempts, per client address and per username, so passwords cannot
//! be guessed at speed from one machine or against one account from many. Each is a
//! token bucket (`governor`): a burst of attempts, then one more per interval.

use governor::clock::{Clock, DefaultClock};
use governor::{DefaultKeyedRateLimiter, Quota, RateLimiter};
use std::net::IpAddr;
use std::num::NonZeroU32;
use std::time::Duration;

/// The two limits.
pub struct LoginLimits {
    by_address: DefaultKeyedRateLimiter<IpAddr>,
    by_username: DefaultKeyedRateLimiter<String>,
    clock: DefaultClock,
}

/// A quota of `burst` attempts, refilled one every `every`.
fn quota(burst: u32, every: Duration) -> Quota {
    let burst = NonZeroU32::new(burst.max(1)).unwrap_or(NonZeroU32::MIN);
    Quota::with_period(every)
        .unwrap_or_else(|| Quota::per_minute(NonZeroU32::MIN))
        .allow_burst(burst)
}

impl Default for LoginLimits {
    /// 20 attempts from one address, then one every 6 s; 10 against one username, then
    /// one every 30 s.
    fn default() -> Self {
        Self::new(
            quota(20, Duration::from_secs(6)),
            quota(10, Duration::from_secs(30)),
        )
    }
}

impl LoginLimits {
    #[must_use]
    pub fn new(by_address: Quota, by_username: Quota) -> Self {
        Self {
            by_address: RateLimiter::hashmap(by_address),
            by_username: RateLimiter::hashmap(by_username),
            clock: DefaultClock::default(),
        }
    }

    /// Counts an attempt from `address` for `username` (case-insensitive, as usernames
    /// are). `Err` holds the whole seconds to wait.
    ///
    /// # Errors
    /// When either limit is spent.
    pub fn check(&self, address: IpAddr, username: &str) -> Result<(), u64> {
        let now = self.clock.now();
        let wait = |e: governor::NotUntil<_>| e.wait_time_from(now).as_secs().max(1);
        self.by_address.check_key(&address).map_err(wait)?;
        self.by_username
            .check_key(&username.to_lowercase())
            .map_err(wait)?;
        // Keys whose buckets are full again are forgotten, so memory stays bounded.
        if self.by_username.len() > 10_000 {
            self.by_username.retain_recent();
        }
        if self.by_address.len() > 10_000 {
            self.by_address.retain_recent();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attempts_beyond_the_burst_wait_for_the_bucket_and_limits_are_separate() {
        let limits = LoginLimits::new(
            quota(3, Duration::from_secs(60)),
            quota(2, Duration::from_secs(120)),
        );
        let (a, b) = (
            "10.0.0.1".parse().expect("ip"),
            "10.0.0.2".parse().expect("ip"),
        );
        assert!(limits.check(a, "ana").is_ok());
        assert!(limits.check(a, "ANA").is_ok());
        // The username's burst of 2 is spent (usernames compare case-insensitively).
        let wait = limits.check(b, "ana").expect_err("limited");
        assert!((100..=120).contains(&wait), "wait {wait} s");
        // Another username from the first address: its third attempt is allowed, the
        // fourth is over the address's burst of 3.
        assert!(limits.check(a, "bia").is_ok());
        assert!(limits.check(a, "caio").is_err());
    }
}
