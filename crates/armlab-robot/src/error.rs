//! The crate's error type.

use std::time::Duration;

/// Everything that can go wrong between armlab and the arm.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A frame could not be decoded (too short, unknown command, bad identifier).
    #[error("malformed frame on id 0x{id:03X} [{data}]: {reason}")]
    Malformed {
        /// The CAN identifier of the frame.
        id: u16,
        /// The frame's bytes as hex.
        data: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A CAN frame cannot be built (identifier over 11 bits, more than 8 bytes).
    #[error("invalid CAN frame: {0}")]
    InvalidFrame(String),
    /// A socketcand line could not be parsed.
    #[error("socketcand: {0}")]
    Socketcand(String),
    /// An I/O error of a transport.
    #[error("transport {what}: {source}")]
    Io {
        /// What the transport was doing.
        what: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The transport is closed (the peer went away).
    #[error("transport closed: {0}")]
    Closed(String),
    /// A joint did not answer in time.
    #[error("joint {joint} did not answer within {timeout:?}")]
    Timeout {
        /// Joint number 1..6.
        joint: usize,
        /// How long the driver waited.
        timeout: Duration,
    },
    /// A command would leave a joint's limits; nothing was sent.
    #[error("refused: joint {joint} to {} deg is outside its limits [{}, {}] deg", armlab::error::Fixed(*.value_deg, 3), armlab::error::Short(*.lower_deg), armlab::error::Short(*.upper_deg))]
    OutOfLimits {
        /// Joint number 1..6.
        joint: usize,
        /// The requested value, degrees.
        value_deg: f64,
        /// Lower limit, degrees.
        lower_deg: f64,
        /// Upper limit, degrees.
        upper_deg: f64,
    },
    /// A command would move a joint faster than its maximum velocity; nothing was sent.
    #[error("refused: joint {joint} at {} deg/s {context} exceeds its maximum {} deg/s", armlab::error::Fixed(*.speed_deg_s, 3), armlab::error::Short(*.max_deg_s))]
    TooFast {
        /// Joint number 1..6.
        joint: usize,
        /// The requested speed, deg/s.
        speed_deg_s: f64,
        /// The joint's maximum, deg/s.
        max_deg_s: f64,
        /// Where (e.g. "between trajectory points 3 and 4").
        context: String,
    },
    /// A request that makes no sense (wrong length, not finite, non-increasing times).
    #[error("invalid request: {0}")]
    InvalidRequest(String),
    /// The arm is not in a state that allows the command.
    #[error("arm not ready: {0}")]
    NotReady(String),
    /// The caller's callback ended an operation early (e.g. referencing; the message says what
    /// the driver did about it).
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// A straight-line move cannot be carried out as asked; nothing was sent.
    #[error("refused: straight line: {0}")]
    Linear(#[from] crate::linear::LinearRefusal),
    /// A joint reported an error during a motion; the driver stopped the arm.
    #[error("joint {joint} reported error bits 0x{bits:02X} ({names}); motion stopped")]
    JointFault {
        /// Joint number 1..6.
        joint: usize,
        /// The ERR byte.
        bits: u8,
        /// The bits by name.
        names: String,
    },
}

/// `Result` with [`RobotError`].
pub type Result<T> = std::result::Result<T, RobotError>;

/// Bytes as space-separated hex (`14 00 01`).
pub(crate) fn hex(data: &[u8]) -> String {
    data.iter()
        .map(|b| format!("{b:02X}"))
        .collect::<Vec<_>>()
        .join(" ")
}
