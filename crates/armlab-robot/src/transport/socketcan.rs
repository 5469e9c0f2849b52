//! Linux SocketCAN through the `socketcan` crate.
//!
//! **Untested here**: this machine's kernel has no CAN support (no `can` or `vcan` module), so
//! this transport is compiled and type-checked but has never sent a frame. On the lab PC:
//! `ip link set can0 up type can bitrate 500000`, then `armlab robot --transport socketcan:can0`.

use super::Transport;
use crate::error::{Result, RobotError};
use crate::protocol::CanFrame;
use socketcan::{CanSocket, EmbeddedFrame, Frame, Socket, StandardId};
use std::io::ErrorKind;
use std::time::Duration;

/// A raw SocketCAN socket bound to one interface.
pub struct SocketCan {
    socket: CanSocket,
    iface: String,
}

impl SocketCan {
    /// Opens interface `iface` (e.g. `can0`).
    pub fn open(iface: &str) -> Result<Self> {
        let socket = CanSocket::open(iface).map_err(|e| RobotError::Io {
            what: format!("opening SocketCAN interface '{iface}'"),
            source: e,
        })?;
        Ok(SocketCan {
            socket,
            iface: iface.to_string(),
        })
    }
}

impl Transport for SocketCan {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        let id = StandardId::new(frame.id())
            .ok_or_else(|| RobotError::InvalidFrame(format!("id 0x{:X}", frame.id())))?;
        let f = socketcan::CanFrame::new(id, frame.data())
            .ok_or_else(|| RobotError::InvalidFrame(format!("{frame}")))?;
        self.socket.write_frame(&f).map_err(|e| RobotError::Io {
            what: format!("writing to {}", self.iface),
            source: e,
        })
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        match self.socket.read_frame_timeout(timeout) {
            Ok(socketcan::CanFrame::Data(f)) => {
                if f.is_extended() {
                    return Err(RobotError::InvalidFrame(format!(
                        "extended identifier 0x{:X} on {} (the Mover6 uses 11-bit ids)",
                        f.raw_id(),
                        self.iface
                    )));
                }
                CanFrame::new(f.raw_id() as u16, f.data()).map(Some)
            }
            Ok(other) => Err(RobotError::InvalidFrame(format!(
                "non-data frame on {}: id 0x{:X}",
                self.iface,
                other.raw_id()
            ))),
            Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => Ok(None),
            Err(e) => Err(RobotError::Io {
                what: format!("reading from {}", self.iface),
                source: e,
            }),
        }
    }

    fn describe(&self) -> String {
        format!("socketcan {}", self.iface)
    }
}
