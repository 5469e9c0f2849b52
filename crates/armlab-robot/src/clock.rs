//! Time, injectable: the driver and the simulated arm read time through [`Clock`].

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A source of time since some fixed origin, and a way to wait.
pub trait Clock: Send + Sync {
    /// Time since the clock's origin.
    fn now(&self) -> Duration;
    /// Waits until `now() >= t` (returns at once if it already is).
    fn sleep_until(&self, t: Duration);
}

/// Wall-clock time (monotonic), origin at creation.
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
    fn sleep_until(&self, t: Duration) {
        let now = self.now();
        if t > now {
            std::thread::sleep(t - now);
        }
    }
}

/// A virtual clock: time moves only when someone sleeps on it or calls [`ManualClock::advance`].
/// Clones share the same time. With one thread of control (driver plus
/// [`SimLink`](crate::sim::SimLink)) everything is deterministic and runs as fast as the CPU.
#[derive(Debug, Clone, Default)]
pub struct ManualClock {
    t: Arc<Mutex<Duration>>,
}

impl ManualClock {
    /// A clock at time zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Moves time forward by `d`.
    pub fn advance(&self, d: Duration) {
        *self.t.lock().unwrap_or_else(|e| e.into_inner()) += d;
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Duration {
        *self.t.lock().unwrap_or_else(|e| e.into_inner())
    }
    fn sleep_until(&self, t: Duration) {
        let mut g = self.t.lock().unwrap_or_else(|e| e.into_inner());
        if t > *g {
            *g = t;
        }
    }
}

impl<C: Clock + ?Sized> Clock for Arc<C> {
    fn now(&self) -> Duration {
        (**self).now()
    }
    fn sleep_until(&self, t: Duration) {
        (**self).sleep_until(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manual_clock_moves_only_when_told() {
        let c = ManualClock::new();
        let c2 = c.clone();
        assert_eq!(c.now(), Duration::ZERO);
        c.sleep_until(Duration::from_millis(20));
        assert_eq!(c2.now(), Duration::from_millis(20));
        c.sleep_until(Duration::from_millis(5));
        assert_eq!(c.now(), Duration::from_millis(20));
        c2.advance(Duration::from_millis(1));
        assert_eq!(c.now(), Duration::from_millis(21));
    }
}
