//! The socketcand protocol: CAN over TCP in ASCII, raw mode.
//!
//! socketcand (the open CAN-over-TCP gateway of the linux-can project) exchanges elements
//! `< ... >` over a TCP stream. armlab speaks its raw mode:
//!
//! | direction | element |
//! |---|---|
//! | server, on connect | `< hi >` |
//! | client | `< open CHANNEL >` -> server `< ok >` |
//! | client | `< rawmode >` -> server `< ok >` |
//! | client sends a frame | `< send ID DLC B0 B1 .. >`: ID hex (3 digits for 11-bit ids), DLC hex, bytes hex separated by spaces (one or two digits each) |
//! | server delivers a frame | `< frame ID SECONDS.MICROS DATA >`: ID hex (3 digits), timestamp, all bytes as one hex string |
//! | either | `< echo >` is answered with `< echo >` |
//!
//! [`SocketcandClient`] is what the driver uses (`--transport socketcand:HOST:PORT`);
//! [`SocketcandServer`] is what `armlab sim --listen` serves, so the simulated arm looks like a
//! socketcand gateway with the arm on its bus. The framing is checked against python-can's
//! socketcand client in this crate's tests. A malformed element is reported as a
//! [`RobotError::Socketcand`] naming the element, skipped, and the connection goes on.

use super::Transport;
use crate::error::{Result, RobotError};
use crate::protocol::CanFrame;
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Longest element accepted; longer input without `>` is discarded as garbage.
pub const MAX_ELEMENT: usize = 512;

/// Longest a write may wait for the peer to take the bytes: a peer that stops reading (its
/// receive buffer full) fails the write with [`RobotError::Closed`] after this, instead of
/// blocking the writer (a sim client thread, a driver cycle) for good.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(2);

/// Formats a frame the way a client sends it: `< send 010 2 01 CC >`.
pub fn format_send(frame: &CanFrame) -> String {
    let mut s = format!("< send {:03X} {:X} ", frame.id(), frame.data().len());
    for b in frame.data() {
        s.push_str(&format!("{b:02X} "));
    }
    s.push('>');
    s
}

/// Formats a frame the way a server delivers it: `< frame 011 1.000000 0011 >`.
pub fn format_frame(frame: &CanFrame, timestamp: Duration) -> String {
    let data: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
    format!(
        "< frame {:03X} {}.{:06} {} >",
        frame.id(),
        timestamp.as_secs(),
        timestamp.subsec_micros(),
        data
    )
}

fn bad(element: &str, why: impl std::fmt::Display) -> RobotError {
    RobotError::Socketcand(format!("bad element '{element}': {why}"))
}

fn parse_id(element: &str, s: &str) -> Result<u16> {
    let id = u32::from_str_radix(s, 16).map_err(|_| bad(element, "identifier is not hex"))?;
    if s.len() > 3 || id > 0x7FF {
        return Err(bad(
            element,
            "extended (29-bit) identifiers are not used by the Mover6",
        ));
    }
    Ok(id as u16)
}

/// Parses `< send ID DLC B0 .. >` (what a client sends) into a frame.
pub fn parse_send(element: &str) -> Result<CanFrame> {
    let toks: Vec<&str> = inner(element)?.split_whitespace().collect();
    if toks.first() != Some(&"send") {
        return Err(bad(element, "expected 'send'"));
    }
    if toks.len() < 3 {
        return Err(bad(
            element,
            "truncated: 'send' needs an identifier and a DLC",
        ));
    }
    let id = parse_id(element, toks[1])?;
    let dlc = usize::from_str_radix(toks[2], 16).map_err(|_| bad(element, "DLC is not hex"))?;
    let bytes = toks[3..]
        .iter()
        .map(|t| {
            if t.len() > 2 {
                return Err(bad(
                    element,
                    format!("data byte '{t}' has more than 2 digits"),
                ));
            }
            u8::from_str_radix(t, 16)
                .map_err(|_| bad(element, format!("data byte '{t}' is not hex")))
        })
        .collect::<Result<Vec<u8>>>()?;
    if dlc > 8 {
        return Err(bad(element, format!("DLC {dlc} is over 8")));
    }
    if bytes.len() != dlc {
        return Err(bad(
            element,
            format!("DLC {dlc} but {} data bytes", bytes.len()),
        ));
    }
    CanFrame::new(id, &bytes)
}

/// Parses `< frame ID TIME DATA >` (what a server delivers) into a frame.
pub fn parse_frame(element: &str) -> Result<CanFrame> {
    let toks: Vec<&str> = inner(element)?.split_whitespace().collect();
    if toks.first() != Some(&"frame") {
        return Err(bad(element, "expected 'frame'"));
    }
    if toks.len() < 3 || toks.len() > 4 {
        return Err(bad(element, "expected 'frame ID TIME DATA'"));
    }
    let id = parse_id(element, toks[1])?;
    toks[2]
        .parse::<f64>()
        .map_err(|_| bad(element, "timestamp is not a number"))?;
    let hex = toks.get(3).copied().unwrap_or("");
    if !hex.is_ascii() {
        return Err(bad(element, "data is not hex"));
    }
    if hex.len() % 2 != 0 || hex.len() > 16 {
        return Err(bad(
            element,
            "data must be 0..8 bytes as an even number of hex digits",
        ));
    }
    let bytes = (0..hex.len() / 2)
        .map(|i| {
            u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
                .map_err(|_| bad(element, "data is not hex"))
        })
        .collect::<Result<Vec<u8>>>()?;
    CanFrame::new(id, &bytes)
}

/// The text between `<` and `>`, trimmed.
fn inner(element: &str) -> Result<&str> {
    element
        .strip_prefix('<')
        .and_then(|s| s.strip_suffix('>'))
        .map(str::trim)
        .ok_or_else(|| bad(element, "an element is '< ... >'"))
}

/// Splits a byte stream into `< ... >` elements (the decoder behind both ends of a
/// socketcand connection, public so that it can be fuzzed).
///
/// Bytes go in with [`ElementSplitter::push`] in any chunking; [`ElementSplitter::take`]
/// returns complete elements one at a time. Garbage outside an element, an element cut off
/// by a new `<`, and more than [`MAX_ELEMENT`] bytes without `>` are errors that discard the
/// offending bytes, so the buffer never holds more than `MAX_ELEMENT` bytes plus one pushed
/// chunk and each byte is examined a bounded number of times.
#[derive(Debug, Default)]
pub struct ElementSplitter {
    buf: Vec<u8>,
}

impl ElementSplitter {
    /// An empty splitter.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes held that are not yet a complete element.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// Takes one complete element out of the buffer; garbage before `<` is an error.
    pub fn take(&mut self) -> Option<Result<String>> {
        let start = self.buf.iter().position(|&b| b == b'<');
        match start {
            None if self.buf.iter().all(|b| b.is_ascii_whitespace()) => {
                self.buf.clear();
                None
            }
            None => {
                let junk = String::from_utf8_lossy(&self.buf).into_owned();
                self.buf.clear();
                Some(Err(RobotError::Socketcand(format!(
                    "garbage outside an element: '{}'",
                    junk.trim()
                ))))
            }
            Some(s) if self.buf[..s].iter().any(|b| !b.is_ascii_whitespace()) => {
                let junk = String::from_utf8_lossy(&self.buf[..s]).into_owned();
                self.buf.drain(..s);
                Some(Err(RobotError::Socketcand(format!(
                    "garbage outside an element: '{}'",
                    junk.trim()
                ))))
            }
            Some(s) => match self.buf[s..].iter().position(|&b| b == b'>') {
                Some(e) => {
                    // A second '<' before the '>' means the first element was cut off.
                    if let Some(k) = self.buf[s + 1..s + e].iter().rposition(|&b| b == b'<') {
                        let cut: Vec<u8> = self.buf.drain(..s + 1 + k).skip(s).collect();
                        return Some(Err(RobotError::Socketcand(format!(
                            "truncated element '{}'",
                            String::from_utf8_lossy(&cut).trim()
                        ))));
                    }
                    let el: Vec<u8> = self.buf.drain(..s + e + 1).skip(s).collect();
                    Some(Ok(String::from_utf8_lossy(&el).into_owned()))
                }
                None if self.buf.len() - s > MAX_ELEMENT => {
                    self.buf.clear();
                    Some(Err(RobotError::Socketcand(format!(
                        "element longer than {MAX_ELEMENT} bytes without '>'; discarded"
                    ))))
                }
                None => None,
            },
        }
    }
}

/// A TCP stream split into `< ... >` elements.
#[derive(Debug)]
struct Elements {
    stream: TcpStream,
    split: ElementSplitter,
    peer: String,
}

impl Elements {
    fn new(stream: TcpStream) -> Result<Self> {
        let peer = stream
            .peer_addr()
            .map(|a| a.to_string())
            .unwrap_or_else(|_| "?".into());
        stream
            .set_nodelay(true)
            .map_err(|e| io(&peer, "set_nodelay", e))?;
        stream
            .set_write_timeout(Some(WRITE_TIMEOUT))
            .map_err(|e| io(&peer, "set_write_timeout", e))?;
        Ok(Elements {
            stream,
            split: ElementSplitter::new(),
            peer,
        })
    }

    /// The next element, waiting at most `timeout`.
    fn next(&mut self, timeout: Duration) -> Result<Option<String>> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(r) = self.split.take() {
                return r.map(Some);
            }
            let now = Instant::now();
            let left = deadline.saturating_duration_since(now);
            // A zero read timeout means "block forever" for std; poll with 1 us instead.
            let wait = left.max(Duration::from_micros(1));
            self.stream
                .set_read_timeout(Some(wait))
                .map_err(|e| io(&self.peer, "set_read_timeout", e))?;
            let mut chunk = [0u8; 1024];
            match self.stream.read(&mut chunk) {
                Ok(0) => {
                    return Err(RobotError::Closed(format!(
                        "socketcand peer {} closed the connection",
                        self.peer
                    )))
                }
                Ok(n) => self.split.push(&chunk[..n]),
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                    if Instant::now() >= deadline {
                        return Ok(None);
                    }
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e)
                    if matches!(e.kind(), ErrorKind::ConnectionReset | ErrorKind::BrokenPipe) =>
                {
                    return Err(RobotError::Closed(format!(
                        "socketcand peer {}: {e}",
                        self.peer
                    )))
                }
                Err(e) => return Err(io(&self.peer, "read", e)),
            }
        }
    }

    fn write(&mut self, text: &str) -> Result<()> {
        match self.stream.write_all(text.as_bytes()) {
            Ok(()) => Ok(()),
            Err(e) if matches!(e.kind(), ErrorKind::ConnectionReset | ErrorKind::BrokenPipe) => {
                Err(RobotError::Closed(format!(
                    "socketcand peer {}: {e}",
                    self.peer
                )))
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                Err(RobotError::Closed(format!(
                    "socketcand peer {} took nothing for {WRITE_TIMEOUT:?} (it stopped reading)",
                    self.peer
                )))
            }
            Err(e) => Err(io(&self.peer, "write", e)),
        }
    }

    /// Waits for exactly `want` (e.g. `< ok >`), failing on anything else.
    fn expect(&mut self, want: &str, timeout: Duration) -> Result<()> {
        match self.next(timeout)? {
            Some(e) if normalize(&e) == normalize(want) => Ok(()),
            Some(e) => Err(RobotError::Socketcand(format!(
                "handshake with {}: expected '{want}', got '{e}'",
                self.peer
            ))),
            None => Err(RobotError::Socketcand(format!(
                "handshake with {}: no '{want}' within {timeout:?}",
                self.peer
            ))),
        }
    }
}

fn normalize(e: &str) -> String {
    e.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn io(peer: &str, what: &str, e: std::io::Error) -> RobotError {
    RobotError::Io {
        what: format!("socketcand {peer}: {what}"),
        source: e,
    }
}

/// The client side: connects to a socketcand server and opens a bus in raw mode.
#[derive(Debug)]
pub struct SocketcandClient {
    el: Elements,
    channel: String,
}

impl SocketcandClient {
    /// Connects to `addr` (`HOST:PORT`), waits for `< hi >`, opens `channel` (`can0`) and
    /// switches to raw mode. Each step waits at most `timeout`.
    pub fn connect(addr: &str, channel: &str, timeout: Duration) -> Result<Self> {
        let sa = addr
            .to_socket_addrs()
            .map_err(|e| io(addr, "resolve", e))?
            .next()
            .ok_or_else(|| RobotError::Socketcand(format!("'{addr}' resolves to nothing")))?;
        let stream =
            TcpStream::connect_timeout(&sa, timeout).map_err(|e| io(addr, "connect", e))?;
        let mut el = Elements::new(stream)?;
        el.expect("< hi >", timeout)?;
        el.write(&format!("< open {channel} >"))?;
        el.expect("< ok >", timeout)?;
        el.write("< rawmode >")?;
        el.expect("< ok >", timeout)?;
        Ok(SocketcandClient {
            el,
            channel: channel.to_string(),
        })
    }
}

impl Transport for SocketcandClient {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        self.el.write(&format_send(frame))
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(e) = self.el.next(left)? else {
                return Ok(None);
            };
            if normalize(&e) == "< echo >" || normalize(&e) == "< ok >" {
                continue;
            }
            return parse_frame(&e).map(Some);
        }
    }

    fn describe(&self) -> String {
        format!("socketcand {} {}", self.el.peer, self.channel)
    }
}

/// The server side: a listening socket that accepts socketcand clients.
#[derive(Debug)]
pub struct SocketcandServer {
    listener: TcpListener,
    channel: String,
}

impl SocketcandServer {
    /// Listens on `addr` (`127.0.0.1:0` picks a free port) serving bus `channel`.
    pub fn bind(addr: &str, channel: &str) -> Result<Self> {
        let listener = TcpListener::bind(addr).map_err(|e| io(addr, "bind", e))?;
        Ok(SocketcandServer {
            listener,
            channel: channel.to_string(),
        })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> Result<std::net::SocketAddr> {
        self.listener
            .local_addr()
            .map_err(|e| io("listener", "local_addr", e))
    }

    /// Waits for a client and runs the handshake (`< hi >`, `< open >`, `< rawmode >`).
    /// A client that fails the handshake is an error; the server can accept again.
    /// Both steps in one call: see [`SocketcandServer::accept_pending`] to run the handshake
    /// of each client on its own thread, so that a silent one holds up nobody else.
    pub fn accept(&self, timeout: Duration) -> Result<SocketcandConnection> {
        self.accept_pending()?.handshake(timeout)
    }

    /// Waits for the next TCP client and returns it before any handshake.
    pub fn accept_pending(&self) -> Result<PendingClient> {
        let (stream, _) = self
            .listener
            .accept()
            .map_err(|e| io("listener", "accept", e))?;
        Ok(PendingClient {
            el: Elements::new(stream)?,
            channel: self.channel.clone(),
        })
    }
}

/// A TCP client accepted by [`SocketcandServer::accept_pending`] that has not yet done the
/// socketcand handshake.
#[derive(Debug)]
pub struct PendingClient {
    el: Elements,
    channel: String,
}

impl PendingClient {
    /// The client's address.
    pub fn peer(&self) -> &str {
        &self.el.peer
    }

    /// Refuses the client with `< error MESSAGE >` and closes the connection.
    pub fn refuse(mut self, message: &str) {
        let _ = self.el.write(&format!("< error {message} >"));
    }

    /// Runs the handshake (`< hi >`, `< open CHANNEL >`, `< rawmode >`; `< echo >` is
    /// answered). Fails if the client asks for another bus, sends anything else, or does not
    /// finish within `timeout` in all (a silent client is dropped after `timeout`).
    pub fn handshake(self, timeout: Duration) -> Result<SocketcandConnection> {
        let mut el = self.el;
        let deadline = Instant::now() + timeout;
        // python-can reads the greeting with one recv and compares it exactly.
        el.write("< hi >")?;
        let mut opened = false;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let next = if left.is_zero() { None } else { el.next(left)? };
            let Some(e) = next else {
                return Err(RobotError::Socketcand(format!(
                    "client {} did not finish the handshake within {timeout:?}",
                    el.peer
                )));
            };
            let toks: Vec<&str> = e.trim_matches(['<', '>']).split_whitespace().collect();
            match toks.as_slice() {
                ["open", ch] if *ch == self.channel => {
                    el.write("< ok >")?;
                    opened = true;
                }
                ["open", ch] => {
                    el.write("< error could not open bus >")?;
                    return Err(RobotError::Socketcand(format!(
                        "client {} asked for bus '{ch}'; this server has '{}'",
                        el.peer, self.channel
                    )));
                }
                ["rawmode"] if opened => {
                    el.write("< ok >")?;
                    return Ok(SocketcandConnection { el });
                }
                ["echo"] => el.write("< echo >")?,
                _ => {
                    return Err(RobotError::Socketcand(format!(
                        "client {} sent '{e}' during the handshake",
                        el.peer
                    )))
                }
            }
        }
    }
}

/// One accepted client in raw mode, as a transport for the server's side of the bus.
#[derive(Debug)]
pub struct SocketcandConnection {
    el: Elements,
}

impl SocketcandConnection {
    /// The client's address.
    pub fn peer(&self) -> &str {
        &self.el.peer
    }
}

impl Transport for SocketcandConnection {
    fn send(&mut self, frame: &CanFrame) -> Result<()> {
        let ts = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default();
        self.el.write(&format_frame(frame, ts))
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(e) = self.el.next(left)? else {
                return Ok(None);
            };
            if normalize(&e) == "< echo >" {
                self.el.write("< echo >")?;
                continue;
            }
            return parse_send(&e).map(Some);
        }
    }

    fn describe(&self) -> String {
        format!("socketcand client {}", self.el.peer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(id: u16, d: &[u8]) -> CanFrame {
        CanFrame::new(id, d).unwrap()
    }

    #[test]
    fn send_and_frame_elements_by_hand() {
        assert_eq!(format_send(&f(0x10, &[0x01, 0xCC])), "< send 010 2 01 CC >");
        assert_eq!(format_send(&f(0x7FF, &[])), "< send 7FF 0 >");
        assert_eq!(
            format_frame(
                &f(0x11, &[0x00, 0x11, 0xAB]),
                Duration::from_micros(1_000_042)
            ),
            "< frame 011 1.000042 0011AB >"
        );
        // python-can writes bytes without padding, in lower case: "< send 010 2 1 cc >".
        assert_eq!(
            parse_send("< send 010 2 1 cc >").unwrap(),
            f(0x10, &[1, 0xCC])
        );
        assert_eq!(parse_send("<send 10 0>").unwrap(), f(0x10, &[]));
        assert_eq!(
            parse_frame("< frame 011 23.424242 0011AB >").unwrap(),
            f(0x11, &[0, 0x11, 0xAB])
        );
        assert_eq!(
            parse_frame("< frame 021 1.000000  >").unwrap(),
            f(0x21, &[])
        );
    }

    #[test]
    fn malformed_elements_say_what_is_wrong() {
        for (el, why) in [
            ("< send 010 3 01 CC >", "DLC 3 but 2 data bytes"),
            ("< send 010 9 0 0 0 0 0 0 0 0 0 >", "DLC 9 is over 8"),
            ("< send 010 >", "truncated"),
            ("< send xyz 1 00 >", "identifier is not hex"),
            ("< send 12345678 1 00 >", "extended"),
            ("< send 010 1 100 >", "more than 2 digits"),
            ("< send 010 1 zz >", "not hex"),
            ("< frobnicate >", "expected 'send'"),
            ("send 010 1 00", "'< ... >'"),
        ] {
            let msg = parse_send(el).unwrap_err().to_string();
            assert!(msg.contains(why), "{el}: {msg}");
        }
        for (el, why) in [
            ("< frame 011 x 00 >", "timestamp"),
            ("< frame 011 1.0 0 >", "even number"),
            ("< frame 011 >", "expected 'frame ID TIME DATA'"),
            // 4 bytes, even, but 'é' straddles the first two-digit pair: it used to panic
            // slicing inside the character.
            ("< frame 011 1.0 aéa >", "not hex"),
        ] {
            let msg = parse_frame(el).unwrap_err().to_string();
            assert!(msg.contains(why), "{el}: {msg}");
        }
    }

    #[test]
    fn the_splitter_bounds_its_buffer_in_any_chunking() {
        let stream = b"  < send 010 2 01 CC >junk< frame 011 1.0 00 ><<open> ";
        for chunk in 1..=stream.len() {
            let mut sp = ElementSplitter::new();
            let mut got = Vec::new();
            for part in stream.chunks(chunk) {
                sp.push(part);
                while let Some(r) = sp.take() {
                    got.push(r.map_err(|e| e.to_string()));
                }
            }
            // The same elements whatever the chunking, and at least the two errors: the junk
            // between them (reported in as many pieces as it arrived in) and the '<' cut off
            // by '<open>'.
            let oks: Vec<&String> = got.iter().filter_map(|r| r.as_ref().ok()).collect();
            assert_eq!(
                oks,
                ["< send 010 2 01 CC >", "< frame 011 1.0 00 >", "<open>"],
                "chunk {chunk}"
            );
            assert!(
                got.iter().filter(|r| r.is_err()).count() >= 2,
                "chunk {chunk}"
            );
        }
        // A long element without '>' is discarded once it passes the bound.
        let mut sp = ElementSplitter::new();
        sp.push(b"<");
        sp.push(&[b'x'; MAX_ELEMENT + 1]);
        assert!(sp.take().unwrap().is_err());
        assert_eq!(sp.buffered(), 0);
    }

    #[test]
    fn client_and_server_over_loopback_survive_garbage() {
        let server = SocketcandServer::bind("127.0.0.1:0", "can0").unwrap();
        let addr = server.local_addr().unwrap().to_string();
        let t = std::thread::spawn(move || {
            let mut conn = server.accept(Duration::from_secs(5)).unwrap();
            let mut got = Vec::new();
            let mut errors = Vec::new();
            while got.len() < 2 {
                match conn.recv(Duration::from_secs(5)) {
                    Ok(Some(fr)) => got.push(fr),
                    Ok(None) => break,
                    Err(e) => errors.push(e.to_string()),
                }
            }
            conn.send(&CanFrame::new(0x11, &[0xAA, 0xBB]).unwrap())
                .unwrap();
            (got, errors)
        });
        let mut c = SocketcandClient::connect(&addr, "can0", Duration::from_secs(5)).unwrap();
        c.send(&f(0x10, &[0x01, 0x09])).unwrap();
        // Garbage, a truncated element and a bad DLC between two good frames.
        c.el.write("junk < send 010 8 01 < send 020 5 01 >")
            .unwrap();
        c.send(&f(0x20, &[0x01, 0x0A])).unwrap();
        let back = c.recv(Duration::from_secs(5)).unwrap().unwrap();
        assert_eq!(back, f(0x11, &[0xAA, 0xBB]));
        let (got, errors) = t.join().unwrap();
        assert_eq!(got, vec![f(0x10, &[1, 9]), f(0x20, &[1, 0x0A])]);
        assert_eq!(errors.len(), 3, "{errors:?}");
        assert!(errors[0].contains("garbage"), "{errors:?}");
        assert!(
            errors[1].contains("truncated element '< send 010 8 01'"),
            "{errors:?}"
        );
        assert!(errors[2].contains("DLC 5 but 1 data bytes"), "{errors:?}");
    }

    #[test]
    fn wrong_channel_is_refused() {
        let server = SocketcandServer::bind("127.0.0.1:0", "can0").unwrap();
        let addr = server.local_addr().unwrap().to_string();
        let t = std::thread::spawn(move || server.accept(Duration::from_secs(5)).map(|_| ()));
        let err = SocketcandClient::connect(&addr, "can7", Duration::from_secs(5)).unwrap_err();
        assert!(err.to_string().contains("expected '< ok >'"), "{err}");
        let serr = t.join().unwrap().unwrap_err();
        assert!(serr.to_string().contains("'can7'"), "{serr}");
    }
}
