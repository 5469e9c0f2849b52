//! Command frames (driver -> joint, on `joint << 4`).

use super::frame::{ids, CanFrame, Channel};
use crate::error::Result;

/// A command to one joint module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Command {
    /// `14 00 P3 P2 P1 P0 CNT DOUT`: go to `ticks` (int32 big-endian, the joint's offset
    /// included); `counter` wraps at 255; `dout` holds the digital-output bits.
    SetPosition {
        /// Target position, encoder ticks, offset included.
        ticks: i32,
        /// Message counter, incremented (wrapping) per command.
        counter: u8,
        /// Digital output bits.
        dout: u8,
    },
    /// `01 06`: clear the error bits; the motor is then not enabled.
    ResetError,
    /// `01 09`: enable the motor (CPR's driver sends it twice, 20 ms apart, after a reset).
    Enable,
    /// `01 0A`: disable the motor.
    Disable,
    /// `01 0B`: start referencing (sent twice).
    StartReferencing,
    /// `01 08 00 00`: set the current position as zero (sent twice).
    SetZero,
    /// `01 CC`: ping (later sources).
    Ping,
    /// `25 VH VL CNT`: velocity command (later sources): int16 big-endian, counter.
    Velocity {
        /// Velocity, signed 16 bit; the sources give no unit.
        velocity: i16,
        /// Message counter.
        counter: u8,
    },
    /// `01 2c SS` with `2c = 0x20 + channel` (later sources): set a digital output.
    DigitalOutput {
        /// Output channel 0..15.
        channel: u8,
        /// On (`01`) or off (`00`).
        on: bool,
    },
}

impl Command {
    /// The data bytes of this command.
    ///
    /// ```
    /// use armlab_robot::protocol::Command;
    /// let c = Command::SetPosition { ticks: -2, counter: 7, dout: 0 };
    /// assert_eq!(c.encode(), vec![0x14, 0x00, 0xFF, 0xFF, 0xFF, 0xFE, 0x07, 0x00]);
    /// ```
    pub fn encode(&self) -> Vec<u8> {
        match *self {
            Command::SetPosition {
                ticks,
                counter,
                dout,
            } => {
                let p = ticks.to_be_bytes();
                vec![0x14, 0x00, p[0], p[1], p[2], p[3], counter, dout]
            }
            Command::ResetError => vec![0x01, 0x06],
            Command::Enable => vec![0x01, 0x09],
            Command::Disable => vec![0x01, 0x0A],
            Command::StartReferencing => vec![0x01, 0x0B],
            Command::SetZero => vec![0x01, 0x08, 0x00, 0x00],
            Command::Ping => vec![0x01, 0xCC],
            Command::Velocity { velocity, counter } => {
                let v = velocity.to_be_bytes();
                vec![0x25, v[0], v[1], counter]
            }
            Command::DigitalOutput { channel, on } => {
                vec![0x01, 0x20 + (channel & 0x0F), u8::from(on)]
            }
        }
    }

    /// The frame that sends this command to joint `joint` (1..6).
    pub fn to_frame(&self, joint: usize) -> CanFrame {
        CanFrame::new(ids::command(joint), &self.encode())
            .expect("joint ids and command lengths are in range")
    }

    /// Decodes a command frame: the joint (1..6) and the command.
    pub fn from_frame(frame: &CanFrame) -> Result<(usize, Command)> {
        match ids::classify(frame.id()) {
            Some((joint, Channel::Command)) => Ok((joint, Self::decode(frame)?)),
            _ => Err(frame.malformed("not a Mover6 command identifier (0x10, 0x20 .. 0x60)")),
        }
    }

    /// Decodes the data bytes of a command frame (exact lengths; errors name the frame).
    pub fn decode(frame: &CanFrame) -> Result<Command> {
        let d = frame.data();
        let need = |n: usize, what: &str| -> Result<()> {
            if d.len() == n {
                Ok(())
            } else {
                Err(frame.malformed(format!("{what} has {n} bytes, this frame has {}", d.len())))
            }
        };
        let Some(&first) = d.first() else {
            return Err(frame.malformed("empty command frame"));
        };
        match first {
            0x14 => {
                need(8, "set joint position (14 00 P3 P2 P1 P0 CNT DOUT)")?;
                if d[1] != 0 {
                    return Err(frame.malformed(format!(
                        "set joint position: second byte must be 00, is {:02X}",
                        d[1]
                    )));
                }
                Ok(Command::SetPosition {
                    ticks: i32::from_be_bytes([d[2], d[3], d[4], d[5]]),
                    counter: d[6],
                    dout: d[7],
                })
            }
            0x25 => {
                need(4, "velocity (25 VH VL CNT)")?;
                Ok(Command::Velocity {
                    velocity: i16::from_be_bytes([d[1], d[2]]),
                    counter: d[3],
                })
            }
            0x01 => {
                let Some(&sub) = d.get(1) else {
                    return Err(frame.malformed("truncated control command: 01 without a code"));
                };
                match sub {
                    0x06 => need(2, "reset error (01 06)").map(|_| Command::ResetError),
                    0x09 => need(2, "enable (01 09)").map(|_| Command::Enable),
                    0x0A => need(2, "disable (01 0A)").map(|_| Command::Disable),
                    0x0B => need(2, "start referencing (01 0B)").map(|_| Command::StartReferencing),
                    0xCC => need(2, "ping (01 CC)").map(|_| Command::Ping),
                    0x08 => {
                        need(4, "set zero (01 08 00 00)")?;
                        if d[2] != 0 || d[3] != 0 {
                            return Err(frame.malformed("set zero: bytes 3-4 must be 00 00"));
                        }
                        Ok(Command::SetZero)
                    }
                    0x20..=0x2F => {
                        need(3, "digital output (01 2c SS)")?;
                        if d[2] > 1 {
                            return Err(frame.malformed(format!(
                                "digital output: state must be 00 or 01, is {:02X}",
                                d[2]
                            )));
                        }
                        Ok(Command::DigitalOutput {
                            channel: sub - 0x20,
                            on: d[2] == 1,
                        })
                    }
                    other => Err(frame.malformed(format!("unknown control code 01 {other:02X}"))),
                }
            }
            other => Err(frame.malformed(format!("unknown command byte {other:02X}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u16, d: &[u8]) -> CanFrame {
        CanFrame::new(id, d).unwrap()
    }

    /// Every command against its row of the protocol table, both ways.
    #[test]
    fn every_command_matches_the_table() {
        let rows: Vec<(Command, Vec<u8>)> = vec![
            // 190152 = 0x0002E6C8 (a quarter turn of joint 1: 528.2 * 1440 / 4).
            (
                Command::SetPosition {
                    ticks: 190152,
                    counter: 0x2A,
                    dout: 0x03,
                },
                vec![0x14, 0x00, 0x00, 0x02, 0xE6, 0xC8, 0x2A, 0x03],
            ),
            // -190152 = 2^32 - 0x2E6C8 = 0xFFFD1938 (two's complement).
            (
                Command::SetPosition {
                    ticks: -190152,
                    counter: 0xFF,
                    dout: 0,
                },
                vec![0x14, 0x00, 0xFF, 0xFD, 0x19, 0x38, 0xFF, 0x00],
            ),
            (Command::ResetError, vec![0x01, 0x06]),
            (Command::Enable, vec![0x01, 0x09]),
            (Command::Disable, vec![0x01, 0x0A]),
            (Command::StartReferencing, vec![0x01, 0x0B]),
            (Command::SetZero, vec![0x01, 0x08, 0x00, 0x00]),
            (Command::Ping, vec![0x01, 0xCC]),
            // -300 = 0xFED4.
            (
                Command::Velocity {
                    velocity: -300,
                    counter: 5,
                },
                vec![0x25, 0xFE, 0xD4, 0x05],
            ),
            (
                Command::DigitalOutput {
                    channel: 2,
                    on: true,
                },
                vec![0x01, 0x22, 0x01],
            ),
            (
                Command::DigitalOutput {
                    channel: 0,
                    on: false,
                },
                vec![0x01, 0x20, 0x00],
            ),
        ];
        for (cmd, bytes) in rows {
            assert_eq!(cmd.encode(), bytes, "{cmd:?}");
            let frame = cmd.to_frame(3);
            assert_eq!(frame.id(), 0x30);
            assert_eq!(frame.data(), &bytes[..]);
            assert_eq!(Command::from_frame(&f(0x30, &bytes)).unwrap(), (3, cmd));
        }
    }

    #[test]
    fn malformed_commands_are_named_errors() {
        let cases: Vec<(u16, Vec<u8>, &str)> = vec![
            (0x10, vec![], "empty"),
            (0x10, vec![0x14, 0x00, 0x00, 0x02], "set joint position"),
            (0x10, vec![0x14, 0x01, 0, 0, 0, 0, 0, 0], "second byte"),
            (0x10, vec![0x01], "truncated"),
            (0x10, vec![0x01, 0x08, 0x00], "set zero"),
            (0x10, vec![0x01, 0x09, 0x00], "enable"),
            (0x10, vec![0x01, 0x77], "unknown control code 01 77"),
            (0x10, vec![0x99, 0x00], "unknown command byte 99"),
            (0x10, vec![0x25, 0x00], "velocity"),
            (0x10, vec![0x01, 0x21, 0x05], "state must be"),
            (0x11, vec![0x01, 0x09], "not a Mover6 command"),
            (0x70, vec![0x01, 0x09], "not a Mover6 command"),
        ];
        for (id, bytes, expect) in cases {
            let err = Command::from_frame(&f(id, &bytes)).unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(expect), "{msg} should mention '{expect}'");
            assert!(msg.contains(&format!("0x{id:03X}")), "{msg} names the id");
        }
    }
}
