//! A simulated Mover6: six joint modules that speak the protocol.
//!
//! # The joint module's state machine
//!
//! - **After power-on or `reset error` (01 06)**: errors cleared, motor *not enabled*
//!   (ERR bit 0x04), nothing moves. An unreferenced joint reports ticks relative to where it
//!   was powered on.
//! - **`enable` (01 09)**: the motor holds its position (refused while a fault bit is set:
//!   reset first). **`disable` (01 0A)**: not enabled again.
//! - **`start referencing` (01 0B)**: the joint drives itself, at half its rated speed, to its
//!   reference mark (the model's zero), then reports true positions and DIN bit 7
//!   (referenced). **`set zero` (01 08 00 00)**: the current position becomes zero, referenced.
//! - **`set joint position` (14 ..)**: the new setpoint; the module moves to it over its
//!   estimate of the command period (a moving average of the intervals between position
//!   commands), so it moves at the speed the driver asked for.
//!
//! # Faults (latched until `reset error`; a faulted joint stops where it is)
//!
//! - **0x08 watchdog**: once a position command has armed it, no command for longer than
//!   [`SimConfig::watchdog`] (50 ms). The joint stops at the moment the watchdog expires,
//!   whether or not anyone is connected (time is evaluated lazily but exactly).
//! - **0x10 position lag**: a setpoint further from the current position than the motor can
//!   cover in one protocol cycle (50 ms at its top speed, plus two ticks).
//! - **0x02 velocity lag**: a setpoint that asks for more than the motor's top speed
//!   ([`SimConfig::motor_speed_factor`] times the rated speed) over its command period.
//!
//! Speeds between the rated maximum (lab.md's table) and the motor's top speed are carried
//! out but recorded: [`JointModule::peak_speed_rad_s`] and `overspeed_commands` in the dump,
//! so a test can check that a driver never exceeded a rated limit. Setpoints beyond a joint
//! limit are clamped to it and counted (`limit_clamps`).
//!
//! # Time
//!
//! The sim has no clock of its own: [`SimArm::advance`] moves it to a given time and
//! [`SimArm::handle`] processes a frame at the current time. [`SimLink`] couples it to a
//! [`Clock`](crate::clock::Clock) as a lock-step transport (deterministic on a
//! [`ManualClock`](crate::clock::ManualClock)); [`serve`] runs it in real time behind any
//! transport (the `armlab sim` server).

mod arm;
mod link;

pub use arm::{JointModule, SimArm, SimConfig, SimState};
pub use link::{serve, serve_idle, ServeOutcome, SimLink};
