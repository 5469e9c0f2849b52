//! Coupling the sim to time and to a transport.

use super::SimArm;
use crate::clock::Clock;
use crate::error::{Result, RobotError};
use crate::protocol::CanFrame;
use crate::transport::Transport;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A lock-step transport straight into a [`SimArm`]: a sent frame is handled at the clock's
/// current time and its replies queue up for `recv`; a `recv` that finds nothing lets the
/// timeout pass on the clock. On a [`ManualClock`](crate::clock::ManualClock) a whole move
/// runs deterministically in microseconds.
pub struct SimLink<C: Clock> {
    arm: Arc<Mutex<SimArm>>,
    clock: C,
    queue: VecDeque<CanFrame>,
    sent: Arc<Mutex<Vec<CanFrame>>>,
}

impl<C: Clock> SimLink<C> {
    /// A link to `arm`, timed by `clock`.
    pub fn new(arm: SimArm, clock: C) -> Self {
        SimLink {
            arm: Arc::new(Mutex::new(arm)),
            clock,
            queue: VecDeque::new(),
            sent: Arc::default(),
        }
    }

    /// The arm, shared (inspect it while a driver owns the link).
    pub fn arm(&self) -> Arc<Mutex<SimArm>> {
        self.arm.clone()
    }

    /// Every frame sent into the link so far, shared.
    pub fn sent_log(&self) -> Arc<Mutex<Vec<CanFrame>>> {
        self.sent.clone()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, SimArm> {
        self.arm.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl<C: Clock> Transport for SimLink<C> {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        self.sent
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(*frame);
        let now = self.clock.now();
        let replies = {
            let mut arm = self.lock();
            arm.advance(now);
            arm.handle(frame)
        };
        self.queue.extend(replies);
        Ok(())
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        if let Some(f) = self.queue.pop_front() {
            return Ok(Some(f));
        }
        let t = self.clock.now() + timeout;
        self.clock.sleep_until(t);
        let now = self.clock.now();
        self.lock().advance(now);
        Ok(None)
    }

    fn describe(&self) -> String {
        "in-process simulated Mover6".into()
    }
}

/// Why [`serve`] returned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServeOutcome {
    /// The peer closed the transport.
    Closed(String),
    /// The stop flag was set.
    Stopped,
}

/// Runs `arm` in real time behind `transport` until the peer goes away or `stop` is set:
/// every frame received is handled at `clock`'s time and its replies are sent back.
/// Malformed frames or elements are recorded in the arm's dump and skipped; only a closed or
/// failed transport ends the loop.
pub fn serve<T: Transport, C: Clock>(
    arm: &Mutex<SimArm>,
    transport: &mut T,
    clock: &C,
    stop: &AtomicBool,
) -> Result<ServeOutcome> {
    loop {
        if stop.load(Ordering::Relaxed) {
            return Ok(ServeOutcome::Stopped);
        }
        match transport.recv(Duration::from_millis(5)) {
            Ok(Some(frame)) => {
                let replies = {
                    let mut a = arm.lock().unwrap_or_else(|e| e.into_inner());
                    a.advance(clock.now());
                    a.handle(&frame)
                };
                for r in replies {
                    match transport.send(&r) {
                        Ok(()) => {}
                        Err(RobotError::Closed(m)) => return Ok(ServeOutcome::Closed(m)),
                        Err(e) => return Err(e),
                    }
                }
            }
            Ok(None) => {
                arm.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .advance(clock.now());
            }
            Err(RobotError::Closed(m)) => return Ok(ServeOutcome::Closed(m)),
            Err(
                e @ (RobotError::Socketcand(_)
                | RobotError::Malformed { .. }
                | RobotError::InvalidFrame(_)),
            ) => {
                arm.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .note_rejection(e.to_string());
            }
            Err(e) => return Err(e),
        }
    }
}
