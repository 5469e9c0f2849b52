//! An in-process CAN bus.

use super::Transport;
use crate::error::{Result, RobotError};
use crate::protocol::CanFrame;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

type Members = Arc<Mutex<Vec<(usize, Sender<CanFrame>)>>>;

/// An in-process CAN bus: every frame an endpoint sends is delivered to every *other*
/// endpoint, in order, like a real bus (no acknowledgement, no arbitration delay).
///
/// ```
/// use armlab_robot::{protocol::CanFrame, transport::{Transport, VirtualBus}};
/// use std::time::Duration;
/// let bus = VirtualBus::new();
/// let (mut a, mut b) = (bus.endpoint(), bus.endpoint());
/// a.send(&CanFrame::new(0x10, &[0x01, 0xCC]).unwrap()).unwrap();
/// let got = b.recv(Duration::from_millis(10)).unwrap().unwrap();
/// assert_eq!(got.data(), &[0x01, 0xCC]);
/// assert!(a.recv(Duration::ZERO).unwrap().is_none()); // a sender does not hear itself
/// ```
#[derive(Debug, Clone, Default)]
pub struct VirtualBus {
    members: Members,
    next: Arc<Mutex<usize>>,
}

impl VirtualBus {
    /// An empty bus.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new endpoint on the bus (it receives frames sent after it joined).
    pub fn endpoint(&self) -> BusEndpoint {
        let (tx, rx) = mpsc::channel();
        let id = {
            let mut n = self.next.lock().unwrap_or_else(|e| e.into_inner());
            *n += 1;
            *n
        };
        self.members
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((id, tx));
        BusEndpoint {
            id,
            members: self.members.clone(),
            rx,
        }
    }
}

/// One node's connection to a [`VirtualBus`]; leaves the bus when dropped.
#[derive(Debug)]
pub struct BusEndpoint {
    id: usize,
    members: Members,
    rx: Receiver<CanFrame>,
}

impl Transport for BusEndpoint {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        let members = self.members.lock().unwrap_or_else(|e| e.into_inner());
        for (id, tx) in members.iter() {
            if *id != self.id {
                // A member that went away without leaving is simply not listening.
                let _ = tx.send(*frame);
            }
        }
        Ok(())
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        match self.rx.recv_timeout(timeout) {
            Ok(f) => Ok(Some(f)),
            Err(RecvTimeoutError::Timeout) => Ok(None),
            Err(RecvTimeoutError::Disconnected) => {
                Err(RobotError::Closed("virtual bus dropped".into()))
            }
        }
    }

    fn describe(&self) -> String {
        format!("virtual bus (endpoint {})", self.id)
    }
}

impl Drop for BusEndpoint {
    fn drop(&mut self) {
        let mut m = self.members.lock().unwrap_or_else(|e| e.into_inner());
        m.retain(|(id, _)| *id != self.id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_other_endpoint_hears_every_frame_in_order() {
        let bus = VirtualBus::new();
        let mut a = bus.endpoint();
        let mut b = bus.endpoint();
        let mut c = bus.endpoint();
        for i in 0..3u8 {
            a.send(&CanFrame::new(0x10, &[i]).unwrap()).unwrap();
        }
        for ep in [&mut b, &mut c] {
            for i in 0..3u8 {
                assert_eq!(ep.recv(Duration::ZERO).unwrap().unwrap().data(), &[i]);
            }
            assert!(ep.recv(Duration::ZERO).unwrap().is_none());
        }
        drop(c);
        b.send(&CanFrame::new(0x11, &[9]).unwrap()).unwrap();
        assert_eq!(a.recv(Duration::ZERO).unwrap().unwrap().id(), 0x11);
    }
}
