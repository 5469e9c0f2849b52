//! Reply frames (joint -> driver): position/error reply, acknowledgement, status.

use super::errors::ErrorBits;
use super::frame::{ids, CanFrame, Channel};
use crate::error::Result;

/// `ERR P3 P2 P1 P0 TS x DIN` on `(joint << 4) + 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct JointReply {
    /// ERR: the error bits.
    pub errors: ErrorBits,
    /// Position, int32 big-endian, the joint's offset included (subtract it for ticks).
    pub position: i32,
    /// TS: changes when the position is a new sample.
    pub timestamp: u8,
    /// Byte 6 (no meaning in the 2020 driver; later sources read bytes 5-6 as motor current).
    pub aux: u8,
    /// DIN: bit 7 referenced, low bits the digital inputs.
    pub din: u8,
}

impl JointReply {
    /// DIN bit 7.
    pub const REFERENCED: u8 = 0x80;

    /// Whether the joint is referenced (DIN bit 7).
    pub fn referenced(&self) -> bool {
        self.din & Self::REFERENCED != 0
    }

    /// The digital inputs (DIN bits 0..6).
    pub fn inputs(&self) -> u8 {
        self.din & !Self::REFERENCED
    }

    /// Bytes 5-6 as an unsigned big-endian number: the later sources' motor current reading.
    pub fn current_raw(&self) -> u16 {
        u16::from_be_bytes([self.timestamp, self.aux])
    }

    /// The 8 data bytes.
    pub fn encode(&self) -> [u8; 8] {
        let p = self.position.to_be_bytes();
        [
            self.errors.0,
            p[0],
            p[1],
            p[2],
            p[3],
            self.timestamp,
            self.aux,
            self.din,
        ]
    }
}

/// `12 00 MH ML MT BT` on `(joint << 4) + 3` (later sources): supply voltage in millivolts
/// (uint16 big-endian), motor and board temperatures (degrees Celsius, one byte each; the
/// sources give the order, not the widths, and armlab reads one byte each).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StatusFrame {
    /// Supply voltage, mV.
    pub supply_mv: u16,
    /// Motor temperature, deg C.
    pub motor_temp_c: u8,
    /// Board temperature, deg C.
    pub board_temp_c: u8,
}

impl StatusFrame {
    /// The 6 data bytes.
    pub fn encode(&self) -> [u8; 6] {
        let v = self.supply_mv.to_be_bytes();
        [0x12, 0x00, v[0], v[1], self.motor_temp_c, self.board_temp_c]
    }
}

/// Any frame a joint sends.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Reply {
    /// The position/error reply.
    Joint(JointReply),
    /// An acknowledgement: the bytes of the acknowledged command, echoed (armlab's reading of
    /// the later sources, which give the identifier but not the layout).
    Ack(Vec<u8>),
    /// A status frame.
    Status(StatusFrame),
}

impl Reply {
    /// The frame joint `joint` (1..6) sends for this reply.
    pub fn to_frame(&self, joint: usize) -> CanFrame {
        match self {
            Reply::Joint(r) => CanFrame::new(ids::reply(joint), &r.encode()),
            Reply::Ack(bytes) => CanFrame::new(ids::ack(joint), bytes),
            Reply::Status(s) => CanFrame::new(ids::status(joint), &s.encode()),
        }
        .expect("reply ids and lengths are in range")
    }

    /// Decodes a frame from a joint: the joint (1..6) and the reply. Exact lengths.
    pub fn from_frame(frame: &CanFrame) -> Result<(usize, Reply)> {
        let d = frame.data();
        match ids::classify(frame.id()) {
            Some((joint, Channel::Reply)) => {
                if d.len() != 8 {
                    return Err(frame.malformed(format!(
                        "a joint reply (ERR P3 P2 P1 P0 TS x DIN) has 8 bytes, this one has {}",
                        d.len()
                    )));
                }
                Ok((
                    joint,
                    Reply::Joint(JointReply {
                        errors: ErrorBits(d[0]),
                        position: i32::from_be_bytes([d[1], d[2], d[3], d[4]]),
                        timestamp: d[5],
                        aux: d[6],
                        din: d[7],
                    }),
                ))
            }
            Some((joint, Channel::Ack)) => {
                if d.is_empty() {
                    return Err(frame.malformed("empty acknowledgement"));
                }
                Ok((joint, Reply::Ack(d.to_vec())))
            }
            Some((joint, Channel::Status)) => {
                if d.len() != 6 || d[0] != 0x12 || d[1] != 0x00 {
                    return Err(frame.malformed(
                        "a status frame is 6 bytes starting 12 00 (12 00 MH ML MT BT)",
                    ));
                }
                Ok((
                    joint,
                    Reply::Status(StatusFrame {
                        supply_mv: u16::from_be_bytes([d[2], d[3]]),
                        motor_temp_c: d[4],
                        board_temp_c: d[5],
                    }),
                ))
            }
            _ => {
                Err(frame.malformed("not a Mover6 reply identifier ((joint << 4) + 1, + 2 or + 3)"))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u16, d: &[u8]) -> CanFrame {
        CanFrame::new(id, d).unwrap()
    }

    #[test]
    fn joint_reply_matches_the_table() {
        // ERR 0x14 (position lag + not enabled), position 756 = 0x000002F4 (joint 5 at 90 deg:
        // 1024 / 4 + 500), TS 0x3C, x 0x01, DIN 0x85 = referenced + inputs 0b101.
        let bytes = [0x14, 0x00, 0x00, 0x02, 0xF4, 0x3C, 0x01, 0x85];
        let (joint, r) = Reply::from_frame(&f(0x51, &bytes)).unwrap();
        assert_eq!(joint, 5);
        let Reply::Joint(j) = r.clone() else {
            panic!("not a joint reply")
        };
        assert_eq!(j.errors, ErrorBits(0x14));
        assert_eq!(j.position, 756);
        assert_eq!(j.timestamp, 0x3C);
        assert!(j.referenced());
        assert_eq!(j.inputs(), 0b101);
        assert_eq!(j.current_raw(), 0x3C01);
        assert_eq!(r.to_frame(5), f(0x51, &bytes));
        // A negative position: -3 = FF FF FF FD (joint 6 at -180 deg: -512 + 509).
        let bytes = [0x00, 0xFF, 0xFF, 0xFF, 0xFD, 0x00, 0x00, 0x00];
        let (_, r) = Reply::from_frame(&f(0x61, &bytes)).unwrap();
        assert!(matches!(
            r,
            Reply::Joint(JointReply {
                position: -3,
                din: 0,
                ..
            })
        ));
    }

    #[test]
    fn status_and_ack_match_the_table() {
        // 24000 mV = 0x5DC0, motor 41 C = 0x29, board 35 C = 0x23.
        let bytes = [0x12, 0x00, 0x5D, 0xC0, 0x29, 0x23];
        let (joint, r) = Reply::from_frame(&f(0x23, &bytes)).unwrap();
        assert_eq!(joint, 2);
        assert_eq!(
            r,
            Reply::Status(StatusFrame {
                supply_mv: 24000,
                motor_temp_c: 41,
                board_temp_c: 35
            })
        );
        assert_eq!(r.to_frame(2).data(), &bytes);
        let (joint, r) = Reply::from_frame(&f(0x12, &[0x01, 0x09])).unwrap();
        assert_eq!((joint, r), (1, Reply::Ack(vec![0x01, 0x09])));
    }

    #[test]
    fn truncated_replies_are_named_errors() {
        for (id, bytes, expect) in [
            (
                0x11u16,
                &[0x00, 0x00, 0x00][..],
                "has 8 bytes, this one has 3",
            ),
            (0x11, &[0u8; 7][..], "this one has 7"),
            (0x13, &[0x12, 0x00, 0x5D][..], "status frame"),
            (0x13, &[0x13, 0x00, 0, 0, 0, 0][..], "status frame"),
            (0x12, &[][..], "empty acknowledgement"),
            (0x10, &[0u8; 8][..], "not a Mover6 reply"),
            (0x7F1, &[0u8; 8][..], "not a Mover6 reply"),
        ] {
            let msg = Reply::from_frame(&f(id, bytes)).unwrap_err().to_string();
            assert!(msg.contains(expect), "{msg} should say '{expect}'");
        }
    }
}
