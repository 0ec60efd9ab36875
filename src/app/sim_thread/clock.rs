//! The thread's clocks: [`Clock`] (what the thread needs to know about time), the real
//! monotonic [`RealClock`], and [`MockClock`] for tests (feature `test-support`).

use std::time::{Duration, Instant};

/// What the thread needs to know about time.
pub trait Clock: Send + Sync {
    /// Time since some fixed origin.
    fn now(&self) -> Duration;
    /// Sleeps until `deadline` or for at most `max_wait`, whichever comes first (the thread
    /// wakes now and then to look at its commands).
    fn sleep_until(&self, deadline: Duration, max_wait: Duration);
}

/// The real monotonic clock.
#[derive(Debug, Clone, Copy)]
pub struct RealClock {
    origin: Instant,
}

impl RealClock {
    /// A clock whose origin is now.
    pub fn new() -> Self {
        RealClock {
            origin: Instant::now(),
        }
    }
}

impl Default for RealClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for RealClock {
    fn now(&self) -> Duration {
        self.origin.elapsed()
    }

    fn sleep_until(&self, deadline: Duration, max_wait: Duration) {
        let wait = deadline.saturating_sub(self.now()).min(max_wait);
        if !wait.is_zero() {
            std::thread::sleep(wait);
        }
    }
}

/// A clock that only moves when told to ([`MockClock::advance`]), for tests: a sleeping thread
/// wakes when the time it waits for has come. A test fixture (feature `test-support`).
#[cfg(any(test, feature = "test-support"))]
#[derive(Debug, Default)]
pub struct MockClock {
    now: std::sync::Mutex<Duration>,
    moved: std::sync::Condvar,
}

#[cfg(any(test, feature = "test-support"))]
impl MockClock {
    /// A mock clock at time zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Moves the clock forward and wakes sleepers.
    pub fn advance(&self, by: Duration) {
        if let Ok(mut now) = self.now.lock() {
            *now += by;
        }
        self.moved.notify_all();
    }
}

#[cfg(any(test, feature = "test-support"))]
impl Clock for MockClock {
    fn now(&self) -> Duration {
        self.now.lock().map(|n| *n).unwrap_or_default()
    }

    fn sleep_until(&self, deadline: Duration, max_wait: Duration) {
        let Ok(guard) = self.now.lock() else {
            return;
        };
        // `max_wait` is real time here: the mock clock may never reach the deadline.
        let _ = self
            .moved
            .wait_timeout_while(guard, max_wait, |now| *now < deadline);
    }
}
