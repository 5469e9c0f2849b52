//! The fuzz targets' checks as plain functions, so that the same code runs under libFuzzer
//! (`fuzz_targets/*.rs`, `cargo fuzz run TARGET`) and as an ordinary test that replays the
//! seed corpora (`tests/replay.rs`, what `scripts/fuzz-smoke.sh` runs in CI). Each function
//! panics on a finding and returns normally otherwise.

pub mod import {
    //! Fuzz target: the URDF importer must never panic or hang on any input. When an input imports
    //! and compiles, its export must import and compile again with the same joint variables.
    use armlab_urdf::{import_str, to_urdf_string, ImportOptions};

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        let opts = ImportOptions::default();
        let Ok(imp) = import_str(text, &opts) else {
            return;
        };
        // Display of warnings must not panic either.
        for w in &imp.warnings {
            let _ = w.to_string();
        }
        let Ok(model) = imp.tree.compile() else {
            return;
        };
        let mut ws = model.workspace();
        let q = model.home_configuration();
        let _ = model
            .forward_kinematics(&mut ws, &q)
            .expect("home is a valid configuration");
        let ex = to_urdf_string(&imp.tree, "fuzz");
        let back = import_str(&ex.urdf, &opts)
            .unwrap_or_else(|e| panic!("export does not re-import: {e}\n{}", ex.urdf));
        let model2 = back.tree.compile().expect("re-imported export compiles");
        assert_eq!(model.config_joint_names(), model2.config_joint_names());
    }
}

pub mod xacro {
    //! Fuzz target: the xacro expander must never panic, hang or run away on any input (no file is
    //! readable: the search path is empty and the base directory does not exist). When an input
    //! expands, the output must be well-formed XML whose every line maps back to a source place,
    //! and importing it must not panic.
    use armlab_urdf::xacro::{expand_str, Limits, XacroOptions};
    use armlab_urdf::{import_str, ImportOptions, SearchPath};

    /// The search path (no readable file: the base directory does not exist) and the options
    /// (limits smaller than the defaults, so that each run stays fast) of the xacro targets.
    pub fn setup() -> (SearchPath, XacroOptions) {
        let mut search = SearchPath::new();
        search.base_dir = Some("/nonexistent-armlab-fuzz".into());
        let opts = XacroOptions {
            args: Default::default(),
            limits: Limits {
                max_steps: 200_000,
                max_elements: 20_000,
                max_output_bytes: 1 << 20,
                ..Limits::default()
            },
        };
        (search, opts)
    }

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        let (search, opts) = setup();
        let exp = match expand_str(text, "fuzz.xacro", &search, &opts) {
            Ok(e) => e,
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.contains('\n'), "multi-line error: {msg}");
                return;
            }
        };
        roxmltree::Document::parse(&exp.urdf)
            .unwrap_or_else(|e| panic!("expanded output is not XML: {e}\n{}", exp.urdf));
        for k in 1..=exp.urdf.lines().count() as u32 {
            assert!(exp.source_of(k).is_some(), "line {k} has no source");
        }
        let _ = import_str(&exp.urdf, &ImportOptions::default()).map(|imp| imp.tree.compile());
    }
}

pub mod xacro_expr {
    //! Fuzz target: the expression language. Byte 0 chooses where the rest (UTF-8, XML-escaped)
    //! goes: `${TEXT}` in an attribute (0), the value of a lazy property used in an attribute
    //! (1), or `$(eval TEXT)` (2). The expansion runs from a thread with a 64 KiB stack, so a
    //! recursion that depends on the caller's stack is found with short inputs (84 nested
    //! brackets, or a 100-term `1+1+..`, overflowed such a stack before the expansion ran on a
    //! stack of its own and bounded every walk). No panic; an error is one line of at most
    //! 4,000 bytes.
    use armlab_urdf::xacro::expand_str;

    /// Stack of the calling thread (smaller than Python's or a default Rust thread's).
    pub const CALLER_STACK: usize = 64 << 10;

    /// The input as xacro text, or `None` when it is not UTF-8 or holds characters XML does
    /// not allow.
    pub fn document(data: &[u8]) -> Option<String> {
        let (&mode, rest) = data.split_first()?;
        let text = std::str::from_utf8(rest).ok()?;
        let mut esc = String::with_capacity(text.len());
        for c in text.chars() {
            match c {
                '&' => esc.push_str("&amp;"),
                '<' => esc.push_str("&lt;"),
                '"' => esc.push_str("&quot;"),
                '\t' | '\n' | '\r' => esc.push(c),
                c if (c as u32) < 0x20 || c == '\u{fffe}' || c == '\u{ffff}' => return None,
                c => esc.push(c),
            }
        }
        let head = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">"#;
        Some(match mode % 3 {
            0 => format!("{head}<link name=\"${{{esc}}}\"/></robot>"),
            1 => format!(
                "{head}<xacro:property name=\"p\" value=\"${{{esc}}}\"/><link name=\"${{p}}\"/></robot>"
            ),
            _ => format!("{head}<link name=\"$(eval {esc})\"/></robot>"),
        })
    }

    /// Runs the check on one input. With `ARMLAB_FUZZ_LAST_INPUT=FILE` set, the input is
    /// written to FILE first: a stack overflow on the calling thread kills the process before
    /// libFuzzer's signal handler can save it (the thread has no alternate signal stack), so
    /// FILE then holds the reproducer.
    pub fn check(data: &[u8]) {
        if let Some(f) = std::env::var_os("ARMLAB_FUZZ_LAST_INPUT") {
            let _ = std::fs::write(f, data);
        }
        let Some(doc) = document(data) else {
            return;
        };
        let r = std::thread::Builder::new()
            .stack_size(CALLER_STACK)
            .spawn(move || {
                let (search, opts) = super::xacro::setup();
                expand_str(&doc, "fuzz.xacro", &search, &opts)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            })
            .expect("a thread")
            .join()
            .expect("no panic");
        if let Err(msg) = r {
            assert!(!msg.contains('\n'), "multi-line error: {msg}");
            assert!(msg.len() <= 4_000, "a {}-byte error: {msg}", msg.len());
        }
    }
}

pub mod yaml {
    //! Fuzz target: the YAML reader of `load_yaml` (`xacro::yaml_to_python_str`): no panic,
    //! stack overflow, hang or runaway; an error is one line; a value read prints in at most
    //! 16 MiB. Runs from a thread with a 64 KiB stack (the reader keeps its own stack of open
    //! collections).
    use armlab_urdf::xacro::yaml_to_python_str;

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        let text = text.to_string();
        let r = std::thread::Builder::new()
            .stack_size(super::xacro_expr::CALLER_STACK)
            .spawn(move || yaml_to_python_str(&text))
            .expect("a thread")
            .join()
            .expect("no panic");
        match r {
            Ok(v) => assert!(v.len() <= 16 << 20),
            Err(msg) => assert!(!msg.contains('\n'), "multi-line error: {msg}"),
        }
    }
}

pub mod socketcand {
    //! Fuzz target: the socketcand framing (`ElementSplitter`) and the element parsers
    //! (`parse_send`, `parse_frame`) must never panic on any byte stream in any chunking, must
    //! keep their buffer bounded, and a frame they accept must format and parse back to itself.
    //!
    //! Input: byte 0 picks the chunk size (1..=64); the rest is the stream.
    use armlab_robot::transport::socketcand::{
        format_frame, format_send, parse_frame, parse_send, ElementSplitter, MAX_ELEMENT,
    };
    use std::time::Duration;

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Some((&c, stream)) = data.split_first() else {
            return;
        };
        let chunk = usize::from(c % 64) + 1;
        let mut split = ElementSplitter::new();
        let mut elements = 0usize;
        for part in stream.chunks(chunk) {
            split.push(part);
            while let Some(r) = split.take() {
                elements += 1;
                // Bounded work: every element or error consumes at least one byte.
                assert!(elements <= stream.len(), "more elements than bytes");
                let Ok(el) = r else {
                    continue;
                };
                if let Ok(f) = parse_send(&el) {
                    let back = parse_send(&format_send(&f)).expect("a formatted send parses");
                    assert_eq!(back, f);
                }
                if let Ok(f) = parse_frame(&el) {
                    let text = format_frame(&f, Duration::from_micros(1_500_000));
                    assert_eq!(parse_frame(&text).expect("a formatted frame parses"), f);
                }
            }
            assert!(
                split.buffered() <= MAX_ELEMENT + 1 + chunk,
                "buffer grew to {} bytes",
                split.buffered()
            );
        }
    }
}

pub mod can_reply {
    //! Fuzz target: the CAN decoders must never panic on any identifier and payload: the reply
    //! decoder (`Reply::from_frame`, what the driver reads) and the command decoder
    //! (`Command::decode`, what the simulated arm reads), and an accepted reply must encode back
    //! to the same frame.
    //!
    //! Input: bytes 0-1 the identifier (big-endian, masked to 11 bits), the rest (at most 8
    //! bytes) the payload.
    use armlab_robot::protocol::{CanFrame, Reply};
    use armlab_robot::sim::SimArm;

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        if data.len() < 2 {
            return;
        }
        let id = u16::from_be_bytes([data[0], data[1]]) & 0x7FF;
        let payload = &data[2..];
        let Ok(frame) = CanFrame::new(id, payload) else {
            assert!(payload.len() > 8, "a short frame was refused");
            return;
        };
        let _ = armlab_robot::protocol::Command::decode(&frame).map(|c| format!("{c:?}"));
        if let Ok((joint, reply)) = Reply::from_frame(&frame) {
            assert!((1..=6).contains(&joint), "joint {joint} out of 1..6");
            assert_eq!(reply.to_frame(joint), frame, "reply does not encode back");
        }
        // The simulated arm handles any frame without panicking and answers with a bounded
        // number of frames.
        let mut arm = SimArm::referenced_at([0.0; 6]);
        let replies = arm.handle(&frame);
        assert!(replies.len() <= 6, "{} replies to one frame", replies.len());
    }
}

#[cfg(feature = "ros")]
pub mod ros1 {
    //! Fuzz target: the ROS 1 (TCPROS) message decoders must never panic, nor allocate more than
    //! the input justifies, on any payload; a payload that decodes must re-encode to bytes that
    //! decode and re-encode identically, and convert to the node's messages without panicking.
    //!
    //! Input: byte 0 picks the message type, the rest is the payload.
    use armlab_ros::msgs;
    use armlab_ros::ros1::wire::{
        JointJog, JointState, JointTrajectory, PoseStamped, RobotCommandRequest, RobotState,
        StringMsg, TfMessage, TriggerResponse,
    };
    use rosrust::RosMsg;

    fn roundtrip<T: RosMsg>(payload: &[u8]) -> Option<T> {
        let m = T::decode(payload).ok()?;
        let mut a = Vec::new();
        m.encode(&mut a).expect("encoding to a Vec");
        assert!(
            a.len() <= payload.len(),
            "re-encoding is longer than the input"
        );
        let m2 = T::decode(&a[..]).expect("a re-encoded message decodes");
        let mut b = Vec::new();
        m2.encode(&mut b).expect("encoding to a Vec");
        assert_eq!(a, b, "re-encoding is not stable");
        Some(m)
    }

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Some((&k, p)) = data.split_first() else {
            return;
        };
        match k % 9 {
            0 => {
                if let Some(m) = roundtrip::<JointJog>(p) {
                    let _ = msgs::JointJog::from(&m);
                }
            }
            1 => {
                if let Some(m) = roundtrip::<JointTrajectory>(p) {
                    let _ = msgs::JointTrajectory::from(&m);
                }
            }
            2 => {
                if let Some(m) = roundtrip::<PoseStamped>(p) {
                    let _ = msgs::PoseGoal::from(&m);
                }
            }
            3 => {
                roundtrip::<RobotCommandRequest>(p);
            }
            4 => {
                roundtrip::<StringMsg>(p);
            }
            5 => {
                roundtrip::<JointState>(p);
            }
            6 => {
                roundtrip::<RobotState>(p);
            }
            7 => {
                roundtrip::<TfMessage>(p);
            }
            _ => {
                roundtrip::<TriggerResponse>(p);
            }
        }
    }
}

#[cfg(feature = "ros")]
pub mod ros2 {
    //! Fuzz target: the ROS 2 (CDR, little-endian as RustDDS reads it) message decoders must
    //! never panic, nor allocate more than the input justifies, on any payload; a payload that
    //! decodes must re-encode to bytes that decode and re-encode identically, and convert to the
    //! node's messages without panicking.
    //!
    //! Input: byte 0 picks the message type, the rest is the payload.
    use armlab_ros::msgs;
    use armlab_ros::ros2::wire::{
        JointJog, JointState, JointTrajectory, PoseStamped, RobotCommandRequest, RobotState,
        StringMsg, TfMessage, TriggerRequest,
    };
    use cdr_encoding::{from_bytes, to_vec};
    use serde::{de::DeserializeOwned, Serialize};

    type Le = byteorder::LittleEndian;

    fn roundtrip<T: DeserializeOwned + Serialize>(payload: &[u8]) -> Option<T> {
        let (m, _) = from_bytes::<T, Le>(payload).ok()?;
        let a = to_vec::<T, Le>(&m).expect("encoding a decoded message");
        let (m2, _) = from_bytes::<T, Le>(&a).expect("a re-encoded message decodes");
        let b = to_vec::<T, Le>(&m2).expect("encoding a decoded message");
        assert_eq!(a, b, "re-encoding is not stable");
        Some(m)
    }

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Some((&k, p)) = data.split_first() else {
            return;
        };
        match k % 9 {
            0 => {
                if let Some(m) = roundtrip::<JointJog>(p) {
                    let _ = msgs::JointJog::from(&m);
                }
            }
            1 => {
                if let Some(m) = roundtrip::<JointTrajectory>(p) {
                    let _ = msgs::JointTrajectory::from(&m);
                }
            }
            2 => {
                if let Some(m) = roundtrip::<PoseStamped>(p) {
                    let _ = msgs::PoseGoal::from(&m);
                }
            }
            3 => {
                roundtrip::<RobotCommandRequest>(p);
            }
            4 => {
                roundtrip::<StringMsg>(p);
            }
            5 => {
                roundtrip::<JointState>(p);
            }
            6 => {
                roundtrip::<RobotState>(p);
            }
            7 => {
                roundtrip::<TfMessage>(p);
            }
            _ => {
                roundtrip::<TriggerRequest>(p);
            }
        }
    }
}

#[cfg(feature = "view")]
pub mod view_message {
    //! Fuzz target: the viewer's WebSocket message decoder (`armlab_view::protocol::parse`) must
    //! never panic on any text, refuse oversize messages, and answer every refusal with a
    //! one-line error.
    use armlab_view::protocol::{parse, MAX_MESSAGE_BYTES};

    /// Runs the check on one input.
    pub fn check(data: &[u8]) {
        let Ok(text) = std::str::from_utf8(data) else {
            return;
        };
        match parse(text) {
            Ok(env) => {
                assert!(text.len() <= MAX_MESSAGE_BYTES);
                let _ = format!("{env:?}");
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.contains('\n'), "multi-line error: {msg}");
            }
        }
    }
}
