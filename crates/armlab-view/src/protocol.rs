//! The page's WebSocket messages: what a client may send ([`Request`]) and the checks every
//! number goes through, and the JSON the server sends back. `docs/view.md` is the reference;
//! this module is its implementation.
//!
//! Every text message is one JSON object with a `"type"` and an optional `"id"` (an integer in
//! `0..=2^53`) that the direct reply echoes, so a program can match replies to requests.
//! Units: radians and metres, poses in the robot's base frame, quaternions `[w, x, y, z]`.

use crate::error::ViewError;
use serde::Deserialize;

/// Protocol version in the `welcome` message.
pub const PROTOCOL_VERSION: u32 = 1;
/// Largest text message accepted, bytes. Larger ones get a `too_large` error and are dropped.
pub const MAX_MESSAGE_BYTES: usize = 16 * 1024;
/// Largest WebSocket message the transport reads at all; beyond it the connection is closed
/// (status 1009). Between [`MAX_MESSAGE_BYTES`] and this, the message is read and refused.
pub const MAX_TRANSPORT_BYTES: usize = 1024 * 1024;
/// Sustained messages per second a page may send (a token bucket, see [`RateLimiter`]).
pub const MAX_MESSAGES_PER_SECOND: f64 = 240.0;
/// Burst size of the token bucket.
pub const RATE_BURST: f64 = 240.0;
/// Largest distance of a dragged marker from the base, metres.
pub const MAX_TARGET_DISTANCE: f64 = 100.0;
/// Largest pose weight (`SolverPoseWeights` entries lie in `0..=MAX_WEIGHT`).
pub const MAX_WEIGHT: f64 = 1.0e3;
/// Most stored configurations.
pub const MAX_STORED: usize = 1000;
/// `store_export`'s `seconds_per_step` lies in `(0, MAX_STEP_SECONDS]`.
pub const MAX_STEP_SECONDS: f64 = 3600.0;
/// Longest backend jog, seconds.
pub const MAX_JOG_SECONDS: f64 = 10.0;

/// A request from the page (or any client), tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Request {
    /// Set the configuration `q` (radians or metres, one per moving joint, within limits).
    SetConfig {
        /// Joint values in `welcome.joints` order.
        q: Vec<f64>,
    },
    /// Read a body's pose at the current configuration (default: the marker body).
    GetPose {
        /// Body name (or the base's).
        #[serde(default)]
        body: Option<String>,
    },
    /// Put the marker on another body (MATLAB's `MarkerBodyName`).
    SetMarkerBody {
        /// Body name.
        body: String,
    },
    /// Set the IK weights (MATLAB's `SolverPoseWeights`, `[rx ry rz x y z]`).
    SetWeights {
        /// Six weights in `0..=MAX_WEIGHT`, not all zero.
        weights: Vec<f64>,
    },
    /// Drag the marker to a pose: IK warm-started at the current configuration.
    Drag {
        /// Position, metres, base frame (`|p| <= MAX_TARGET_DISTANCE`).
        position: Vec<f64>,
        /// Orientation `[w, x, y, z]` (normalised by the server; norm in `1e-3..=1e3`).
        quaternion: Vec<f64>,
    },
    /// Take one of the closed-form branches of the last `state`.
    ChooseBranch {
        /// Index into `state.branches`.
        index: usize,
    },
    /// Store the current configuration (MATLAB's `addConfiguration`).
    StoreAdd,
    /// Remove a stored configuration.
    StoreRemove {
        /// Index into `state.stored`.
        index: usize,
    },
    /// Go to a stored configuration.
    StoreGoto {
        /// Index into `state.stored`.
        index: usize,
    },
    /// Remove every stored configuration.
    StoreClear,
    /// Export the stored configurations as an `armlab robot follow` trajectory.
    StoreExport {
        /// Seconds between consecutive configurations (default 2, in `(0, 3600]`).
        #[serde(default)]
        seconds_per_step: Option<f64>,
    },
    /// Move the arm to `q` (needs `--backend` and `--allow-motion`).
    BackendMove {
        /// Joint values, radians, within limits.
        q: Vec<f64>,
    },
    /// Jog the arm (needs `--backend` and `--allow-motion`).
    BackendJog {
        /// Joint velocities, rad/s (the driver checks them against the rated speeds).
        velocity: Vec<f64>,
        /// Seconds, in `(0, MAX_JOG_SECONDS]`.
        duration_s: f64,
    },
    /// Stop the arm's motion (always allowed).
    BackendStop,
    /// Take the arm's measured joints as the viewer's configuration.
    BackendAdopt,
    /// Answered by `pong`.
    Ping,
}

/// A request with its optional `id`.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// The client's id, echoed in the direct reply.
    pub id: Option<u64>,
    /// The request.
    pub request: Request,
}

/// Largest id (JavaScript's exact integers).
const MAX_ID: u64 = 1 << 53;

/// Parses one text message. Errors are one line saying what was wrong.
pub fn parse(text: &str) -> Result<Envelope, ViewError> {
    if text.len() > MAX_MESSAGE_BYTES {
        return Err(ViewError::TooLarge {
            bytes: text.len(),
            max: MAX_MESSAGE_BYTES,
        });
    }
    let mut v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| ViewError::Malformed {
            why: one_line(&format!("not JSON: {e}")),
        })?;
    let obj = v.as_object_mut().ok_or_else(|| ViewError::Malformed {
        why: "a message is a JSON object with a \"type\"".into(),
    })?;
    let id = match obj.remove("id") {
        None | Some(serde_json::Value::Null) => None,
        Some(serde_json::Value::Number(n)) => match n.as_u64() {
            Some(i) if i <= MAX_ID => Some(i),
            _ => {
                return Err(ViewError::Malformed {
                    why: format!("\"id\" {n} is not an integer in 0..=2^53"),
                })
            }
        },
        Some(other) => {
            return Err(ViewError::Malformed {
                why: one_line(&format!("\"id\" must be an integer, not {other}")),
            })
        }
    };
    let ty = obj
        .get("type")
        .and_then(|t| t.as_str())
        .unwrap_or("")
        .to_string();
    let request = Request::deserialize(v).map_err(|e| ViewError::Malformed {
        // serde's message quotes the unknown "type" as given: keep it on one line and short.
        why: one_line(&if ty.is_empty() {
            format!("no \"type\": {e}")
        } else {
            format!("'{ty}': {e}")
        }),
    })?;
    Ok(Envelope { id, request })
}

/// Longest text of a message echoed in an error, in characters.
pub const MAX_ECHO_CHARS: usize = 240;

/// `text` as one line: control characters (a newline in a JSON string) escaped as `\n`,
/// `\u{1b}`, ..., and cut after [`MAX_ECHO_CHARS`] characters with `...`.
pub fn one_line(text: &str) -> String {
    let mut out = String::new();
    for (k, c) in text.chars().enumerate() {
        if k == MAX_ECHO_CHARS {
            out.push_str("...");
            break;
        }
        push_escaped(c, &mut out);
    }
    out
}

/// `text` with its control characters escaped as in [`one_line`], not cut: what every
/// `error` message to the page goes through, whatever part of the request (a body name, say)
/// its error echoes.
pub fn escape_controls(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        push_escaped(c, &mut out);
    }
    out
}

fn push_escaped(c: char, out: &mut String) {
    if c.is_control() {
        out.extend(c.escape_default());
    } else {
        out.push(c);
    }
}

/// Checks that every entry of `values` (named `what`) is finite.
pub fn check_finite(what: &str, values: &[f64]) -> Result<(), ViewError> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ViewError::OutOfRange {
            what: format!("{what}[{i}]"),
            why: format!("{} is not a finite number", armlab::error::Short(values[i])),
        }),
        None => Ok(()),
    }
}

/// Checks a length.
pub fn check_len(what: &str, values: &[f64], n: usize) -> Result<(), ViewError> {
    if values.len() != n {
        return Err(ViewError::OutOfRange {
            what: what.to_string(),
            why: format!("has {} entries, expected {n}", values.len()),
        });
    }
    Ok(())
}

/// A token bucket: `rate` messages per second sustained, `burst` at once.
#[derive(Debug, Clone)]
pub struct RateLimiter {
    rate: f64,
    burst: f64,
    tokens: f64,
    last: std::time::Instant,
}

impl RateLimiter {
    /// A full bucket.
    pub fn new(rate: f64, burst: f64) -> Self {
        RateLimiter {
            rate,
            burst,
            tokens: burst,
            last: std::time::Instant::now(),
        }
    }

    /// Takes one token at `now`; `false` if the bucket is empty.
    pub fn allow(&mut self, now: std::time::Instant) -> bool {
        let dt = now.saturating_duration_since(self.last).as_secs_f64();
        self.last = now;
        self.tokens = (self.tokens + dt * self.rate).min(self.burst);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    #[test]
    fn refusals_echo_the_message_on_one_short_line() {
        // Found by the view_message fuzz target: a newline inside the "type" string reached the
        // error through serde's "unknown variant" text.
        let e = parse("{\"type\": \"set_co\\n\\nfig\"}")
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains("set_co\\n\\nfig"), "{e}");
        let long = format!("{{\"type\": \"{}\"}}", "x".repeat(10_000));
        let e = parse(&long).unwrap_err().to_string();
        assert!(
            e.chars().count() < 2 * MAX_ECHO_CHARS,
            "{} chars",
            e.chars().count()
        );
        assert!(e.ends_with("..."), "{e}");
        let e = parse("{\"type\": \"ping\", \"id\": \"a\\u0007b\"}")
            .unwrap_err()
            .to_string();
        assert!(!e.chars().any(|c| c.is_control()), "{e}");
    }

    #[test]
    fn parses_requests_and_ids() {
        let e = parse(r#"{"type":"set_config","q":[0.1,0.2],"id":7}"#).unwrap();
        assert_eq!(e.id, Some(7));
        assert_eq!(e.request, Request::SetConfig { q: vec![0.1, 0.2] });
        let e = parse(r#"{"type":"store_add"}"#).unwrap();
        assert_eq!((e.id, e.request), (None, Request::StoreAdd));
        let e = parse(r#"{"type":"get_pose","body":"link6"}"#).unwrap();
        assert_eq!(
            e.request,
            Request::GetPose {
                body: Some("link6".into())
            }
        );
    }

    #[test]
    fn malformed_messages_say_why() {
        let msg = |t: &str| parse(t).unwrap_err().to_string();
        assert!(msg("{").contains("not JSON"));
        assert!(msg("[1]").contains("JSON object"));
        assert!(msg(r#"{"q":[1]}"#).contains("no \"type\""));
        assert!(msg(r#"{"type":"fly"}"#).contains("'fly'"));
        assert!(msg(r#"{"type":"set_config","q":"x"}"#).contains("'set_config'"));
        assert!(msg(r#"{"type":"ping","id":-1}"#).contains("\"id\""));
        // JSON has no NaN: the literal is malformed.
        assert!(msg(r#"{"type":"set_config","q":[NaN]}"#).contains("not JSON"));
        let big = format!(
            r#"{{"type":"ping","pad":"{}"}}"#,
            "x".repeat(MAX_MESSAGE_BYTES)
        );
        assert!(msg(&big).contains("exceeds"));
    }

    #[test]
    fn finite_and_length_checks_name_the_entry() {
        let e = check_finite("q", &[0.0, f64::NAN]).unwrap_err().to_string();
        assert!(e.contains("q[1]"), "{e}");
        assert!(check_len("q", &[0.0], 6)
            .unwrap_err()
            .to_string()
            .contains("expected 6"));
    }

    #[test]
    fn rate_limiter_refills_at_its_rate() {
        let mut r = RateLimiter::new(10.0, 2.0);
        let t0 = Instant::now();
        assert!(r.allow(t0) && r.allow(t0));
        assert!(!r.allow(t0));
        // 0.1 s at 10/s gives exactly one token back.
        assert!(r.allow(t0 + Duration::from_millis(100)));
        assert!(!r.allow(t0 + Duration::from_millis(100)));
    }
}
