//! The raw CAN frame and the Mover6's identifier plan.

use crate::error::{hex, Result, RobotError};

/// A classic CAN 2.0 data frame with an 11-bit identifier and 0..8 data bytes.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: u16,
    len: u8,
    data: [u8; 8],
}

impl CanFrame {
    /// A frame; fails if `id` needs more than 11 bits or `data` has more than 8 bytes.
    pub fn new(id: u16, data: &[u8]) -> Result<Self> {
        if id > 0x7FF {
            return Err(RobotError::InvalidFrame(format!(
                "identifier 0x{id:X} does not fit in 11 bits"
            )));
        }
        if data.len() > 8 {
            return Err(RobotError::InvalidFrame(format!(
                "{} data bytes on id 0x{id:03X} (a CAN 2.0 frame has at most 8)",
                data.len()
            )));
        }
        let mut d = [0u8; 8];
        d[..data.len()].copy_from_slice(data);
        Ok(CanFrame {
            id,
            len: data.len() as u8,
            data: d,
        })
    }

    /// The 11-bit identifier.
    pub fn id(&self) -> u16 {
        self.id
    }

    /// The data bytes (length = DLC).
    pub fn data(&self) -> &[u8] {
        &self.data[..self.len as usize]
    }

    /// An error naming this frame.
    pub(crate) fn malformed(&self, reason: impl Into<String>) -> RobotError {
        RobotError::Malformed {
            id: self.id,
            data: hex(self.data()),
            reason: reason.into(),
        }
    }
}

impl std::fmt::Debug for CanFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:03X} [{}]", self.id, hex(self.data()))
    }
}

impl std::fmt::Display for CanFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// What a frame on a joint's identifier range is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `i << 4`: commands to the joint.
    Command,
    /// `(i << 4) + 1`: the joint's position/error reply.
    Reply,
    /// `(i << 4) + 2`: command acknowledgement (later sources).
    Ack,
    /// `(i << 4) + 3`: status frame (later sources).
    Status,
}

/// The identifier plan: joint `i` (1..6) owns `i << 4 .. (i << 4) + 3`.
pub mod ids {
    use super::Channel;
    use crate::protocol::NUM_JOINTS;

    /// The identifier joint `joint` (1..6) listens on: `joint << 4`.
    pub fn command(joint: usize) -> u16 {
        (joint as u16) << 4
    }
    /// The identifier joint `joint` replies on: `(joint << 4) + 1`.
    pub fn reply(joint: usize) -> u16 {
        command(joint) + 1
    }
    /// The identifier of joint `joint`'s acknowledgements: `(joint << 4) + 2`.
    pub fn ack(joint: usize) -> u16 {
        command(joint) + 2
    }
    /// The identifier of joint `joint`'s status frames: `(joint << 4) + 3`.
    pub fn status(joint: usize) -> u16 {
        command(joint) + 3
    }
    /// The joint (1..6) and channel of an identifier, or `None` for identifiers that are not
    /// the Mover6's (other devices may share the bus).
    pub fn classify(id: u16) -> Option<(usize, Channel)> {
        let joint = (id >> 4) as usize;
        if !(1..=NUM_JOINTS).contains(&joint) || id > 0x7F {
            return None;
        }
        let ch = match id & 0x0F {
            0 => Channel::Command,
            1 => Channel::Reply,
            2 => Channel::Ack,
            3 => Channel::Status,
            _ => return None,
        };
        Some((joint, ch))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_bounds() {
        assert!(CanFrame::new(0x7FF, &[0; 8]).is_ok());
        assert!(matches!(
            CanFrame::new(0x800, &[]),
            Err(RobotError::InvalidFrame(_))
        ));
        assert!(matches!(
            CanFrame::new(0x10, &[0; 9]),
            Err(RobotError::InvalidFrame(_))
        ));
        let f = CanFrame::new(0x21, &[1, 2, 3]).unwrap();
        assert_eq!(f.data(), &[1, 2, 3]);
        assert_eq!(format!("{f}"), "021 [01 02 03]");
    }

    #[test]
    fn identifier_plan() {
        // From the tables: joint 1 listens on 0x10, joint 6 on 0x60; replies +1, acks +2, status +3.
        assert_eq!(ids::command(1), 0x10);
        assert_eq!(ids::command(6), 0x60);
        assert_eq!(ids::reply(3), 0x31);
        assert_eq!(ids::ack(4), 0x42);
        assert_eq!(ids::status(5), 0x53);
        assert_eq!(ids::classify(0x61), Some((6, Channel::Reply)));
        assert_eq!(ids::classify(0x10), Some((1, Channel::Command)));
        assert_eq!(ids::classify(0x70), None);
        assert_eq!(ids::classify(0x05), None);
        assert_eq!(ids::classify(0x14), None);
        assert_eq!(ids::classify(0x110), None);
    }
}
