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
    /// No frame arrived for the idle timeout given to [`serve_idle`]: the peer was dropped.
    Idle(Duration),
}

/// Runs `arm` in real time behind `transport` until the peer goes away or `stop` is set:
/// every frame received is handled at `clock`'s time and its replies are sent back.
/// Malformed frames or elements are recorded in the arm's dump and skipped; only a closed or
/// failed transport ends the loop. No idle timeout: see [`serve_idle`] for a server.
pub fn serve<T: Transport, C: Clock>(
    arm: &Mutex<SimArm>,
    transport: &mut T,
    clock: &C,
    stop: &AtomicBool,
) -> Result<ServeOutcome> {
    serve_idle(arm, transport, clock, stop, Duration::MAX)
}

/// [`serve`], and the peer is dropped ([`ServeOutcome::Idle`]) once no frame (a malformed one
/// counts, a socketcand `< echo >` does not) has arrived for `idle` on `clock`: a connected
/// client that stays silent gives its place up instead of holding it for good. A driver
/// sends a frame every control cycle (at most 50 ms apart), so any idle timeout above a few
/// hundred milliseconds never drops a working one.
pub fn serve_idle<T: Transport, C: Clock>(
    arm: &Mutex<SimArm>,
    transport: &mut T,
    clock: &C,
    stop: &AtomicBool,
    idle: Duration,
) -> Result<ServeOutcome> {
    let mut last_heard = clock.now();
    loop {
        if stop.load(Ordering::Relaxed) {
            return Ok(ServeOutcome::Stopped);
        }
        let got = transport.recv(Duration::from_millis(5));
        let now = clock.now();
        if !matches!(got, Ok(None)) {
            last_heard = now;
        } else if now.saturating_sub(last_heard) >= idle {
            return Ok(ServeOutcome::Idle(idle));
        }
        match got {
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
