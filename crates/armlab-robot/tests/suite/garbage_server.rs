//! The driver over socketcand against a server that mixes garbage into its replies: the driver
//! names and skips every bad element and frame, and the move completes.

use armlab_robot::clock::RealClock;
use armlab_robot::driver::{Driver, DriverConfig};
use armlab_robot::protocol::CanFrame;
use armlab_robot::sim::{SimArm, SimConfig};
use armlab_robot::transport::socketcand::{format_frame, parse_send, SocketcandClient};
use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::time::Duration;

#[test]
fn driver_survives_a_server_that_sends_garbage() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let server = std::thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        stream.set_nodelay(true).unwrap();
        let mut w = stream.try_clone().unwrap();
        let mut r = BufReader::new(stream);
        w.write_all(b"< hi >").unwrap();
        let mut arm = SimArm::referenced_with(
            [0.0; 6],
            SimConfig {
                watchdog: Duration::from_millis(250),
                ..SimConfig::mover6()
            },
        );
        let clock = std::time::Instant::now();
        let mut buf = Vec::new();
        let mut n = 0u64;
        loop {
            buf.clear();
            // Elements end with '>'.
            if r.read_until(b'>', &mut buf).unwrap() == 0 {
                return n;
            }
            let el = String::from_utf8_lossy(&buf).trim().to_string();
            if el.contains("open") || el.contains("rawmode") {
                w.write_all(b"< ok >").unwrap();
                continue;
            }
            let frame = parse_send(&el).unwrap();
            arm.advance(clock.elapsed());
            for reply in arm.handle(&frame) {
                n += 1;
                let ts = Duration::from_secs(1);
                // Before every real frame: a truncated reply frame, a bad element and junk.
                let d = reply.data();
                let bad = CanFrame::new(reply.id(), &d[..d.len() - 1]).unwrap();
                let mut out = format_frame(&bad, ts);
                out.push_str("< frame 011 notatime 00 >junk ");
                out.push_str(&format_frame(&reply, ts));
                if w.write_all(out.as_bytes()).is_err() {
                    return n;
                }
            }
        }
    });
    let client = SocketcandClient::connect(&addr, "can0", Duration::from_secs(5)).unwrap();
    let mut d = Driver::connect(client, RealClock::new(), DriverConfig::mover6()).unwrap();
    d.reset_and_enable().unwrap();
    let target = [0.05, 0.0, 0.0, 0.0, 0.0, 0.0];
    let r = d.move_to(&target, &mut |_| {}).unwrap();
    assert!((r.final_position[0] - 0.05).abs() < 1e-4);
    let (skipped, why) = d.skipped_frames();
    assert!(skipped > 10, "{skipped}");
    let why = why.unwrap().to_string();
    assert!(
        why.contains("garbage") || why.contains("timestamp") || why.contains("8 bytes"),
        "{why}"
    );
    drop(d);
    assert!(server.join().unwrap() > 0);
}
