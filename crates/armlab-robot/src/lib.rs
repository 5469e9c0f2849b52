//! # armlab-robot
//!
//! Drive the CPR Mover6 over CAN, safely, and test it all against a simulated arm.
//!
//! ## Layout
//!
//! - [`protocol`]: the wire format as typed frames: [`protocol::Command`] (driver -> joint),
//!   [`protocol::Reply`] (joint -> driver), [`protocol::ErrorBits`], the per-joint
//!   radian <-> tick scaling [`protocol::JointScaling`] and the `/robot_state` status word
//!   ([`protocol::status`]). Strict decoding with named errors. The joints' names, limits and
//!   speeds are the built-in robot's ([`armlab::robots::mover6`]).
//! - [`transport`]: one trait, [`transport::Transport`] (send a frame, receive with a timeout),
//!   and its implementations: Linux SocketCAN ([`transport::socketcan`], compiled, untested
//!   here: this machine's kernel has no CAN), an in-process bus ([`transport::VirtualBus`]),
//!   and the socketcand CAN-over-TCP protocol ([`transport::socketcand`]: client and server)
//!   so that driver and arm can run in separate processes.
//! - [`sim`]: a simulated Mover6 ([`sim::SimArm`]): six joint modules with the state machine
//!   (after reset not enabled; enable; reference; zero), the ~50 ms watchdog, velocity and
//!   joint limits, the error bits, and a readable state dump. Time is injected: the sim
//!   advances to whatever time it is told, so tests run on a virtual clock.
//! - [`driver`]: [`driver::Driver`]: connect, reset, enable, reference, jog, move to a
//!   configuration within the velocity limits, follow a timed trajectory, stop, disable, read
//!   status. It refuses out-of-limit and too-fast commands before sending anything, and its
//!   loop feeds the watchdog.
//! - [`spec`]: the transport spec (`sim`, `socketcand:HOST:PORT`, `socketcan:IFACE`) as
//!   [`spec::TransportSpec`], parsed once for every caller, and opening a transport or a driver
//!   from it in one call.
//! - [`flange`]: [`flange::FlangeIk`], IK of the flange within the driver's limits through the
//!   one IK interface, checked by FK: the one piece of IK glue the CLI and the ROS nodes share.
//! - [`linear`]: [`linear::LinearPlanner`], straight-line moves of the flange (`transformtraj`,
//!   then IK at every control cycle from the previous answer), planned in full and refused
//!   before the first frame when the line crosses a singularity, leaves the limits, needs a
//!   branch change, fails IK or is too fast.
//! - [`clock`]: the [`clock::Clock`] trait, the real clock and a manual (virtual) one.
//!
//! ## Example: a move on the simulated arm, on a virtual clock
//!
//! ```
//! use armlab_robot::{clock::ManualClock, driver::{Driver, DriverConfig}, sim::{SimArm, SimLink}};
//! let clock = ManualClock::new();
//! let link = SimLink::new(SimArm::referenced_at([0.0; 6]), clock.clone());
//! let mut d = Driver::connect(link, clock, DriverConfig::mover6()).unwrap();
//! d.reset_and_enable().unwrap();
//! let target = [0.2, -0.1, 0.3, 0.0, 0.1, -0.2];
//! let report = d.move_to(&target, &mut |_| {}).unwrap();
//! for (q, t) in report.final_position.iter().zip(target) {
//!     assert!((q - t).abs() < 0.01);
//! }
//! ```

// Joint-indexed parallel arrays (limits, speeds, scaling) read best with an index.
#![allow(clippy::needless_range_loop)]

pub mod clock;
pub mod driver;
mod error;
pub mod flange;
pub mod linear;
pub mod protocol;
pub mod sim;
pub mod spec;
pub mod transport;

pub use error::{Result, RobotError};
