//! Transports: how frames get between the driver and the arm, behind one trait.
//!
//! | transport | what | tested here |
//! |---|---|---|
//! | [`socketcan::SocketCan`] | Linux SocketCAN raw socket (`can0`, a PEAK PCAN-USB at 500 kbit/s in the lab) | compiled only: this kernel has no CAN (no vcan) |
//! | [`VirtualBus`] | an in-process bus: every frame one endpoint sends, every other endpoint receives | yes |
//! | [`socketcand`] | the socketcand CAN-over-TCP protocol, client and server | yes, and against python-can's socketcand client |
//!
//! The simulated arm's lock-step link [`SimLink`](crate::sim::SimLink) is a transport too.

mod virtual_bus;

#[cfg(target_os = "linux")]
pub mod socketcan;
pub mod socketcand;

pub use virtual_bus::{BusEndpoint, VirtualBus};

use crate::error::Result;
use crate::protocol::CanFrame;
use std::time::Duration;

/// A CAN bus as the driver (or the simulated arm) sees it.
///
/// `recv` returns `Ok(None)` when nothing arrived within `timeout`, and
/// `Err(RobotError::Malformed | RobotError::Socketcand)` for one bad frame or line: the
/// transport stays usable and the caller decides (the driver and the sim count and skip
/// them). `Err(RobotError::Closed)` means the peer is gone.
pub trait Transport: Send {
    /// Sends one frame.
    fn send(&mut self, frame: &CanFrame) -> Result<()>;
    /// Receives one frame, waiting at most `timeout`.
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>>;
    /// A short description for messages ("socketcand 127.0.0.1:29536 can0").
    fn describe(&self) -> String;
}

impl<T: Transport + ?Sized> Transport for Box<T> {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        (**self).send(frame)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        (**self).recv(timeout)
    }
    fn describe(&self) -> String {
        (**self).describe()
    }
}
