//! The node cycle both flavours share: pacing at the node rate, advancing the backend, and
//! gathering what the cycle publishes (joint sample, status, TF), with problems logged.
//!
//! A node's loop is: take its queued requests and hand each to
//! [`Bridge::serve`](crate::bridge::Bridge::serve) (publishing the log line, answering service
//! calls), then [`NodeCycle::advance`], publish the [`CycleOutput`] in its own wire types, then
//! [`NodeCycle::wait`].

use crate::backend::{ArmBackend, JointSample, RobotState};
use crate::bridge::Bridge;
use crate::tf::{TfTree, Transform};
use crate::LogLevel;
use std::time::{Duration, Instant};

/// What one cycle publishes.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleOutput {
    /// When the sample was taken (wall clock, for the headers).
    pub stamp: std::time::SystemTime,
    /// The joint sample for `/joint_states` (`None` if the backend has none: nothing is
    /// published, never an empty message).
    pub sample: Option<JointSample>,
    /// The status for `/robot_state`.
    pub status: Option<RobotState>,
    /// `/tf`: each link in its parent at `sample` (empty without a sample).
    pub tf: Vec<Transform>,
}

/// Pacing and per-cycle work of a node.
#[derive(Debug)]
pub struct NodeCycle {
    period: Duration,
    last: Instant,
    next: Instant,
    tf: Option<TfTree>,
    problem: Problem,
}

/// The backend problem last logged, so that a lasting one (the arm not connected, say) is
/// logged once when it starts and once when it ends, not every cycle.
#[derive(Debug, Default)]
struct Problem(Option<String>);

impl Problem {
    /// The line to log, if this cycle's problem (or its absence) differs from the last one's.
    fn change(&mut self, now: Option<String>) -> Option<(LogLevel, String)> {
        if now == self.0 {
            return None;
        }
        let line = match &now {
            Some(p) => (LogLevel::Warn, p.clone()),
            None => (
                LogLevel::Info,
                "backend ok again: joint states flowing".to_string(),
            ),
        };
        self.0 = now;
        Some(line)
    }
}

impl NodeCycle {
    /// A cycle at `rate_hz` publishing the TF tree of `robot` (the node's robot, e.g.
    /// [`NodeOptions::robot`](crate::NodeOptions::robot); if its TF tree cannot be built, the
    /// reason is logged and no TF is published). `rate_hz` is taken within `0.1..=1000` Hz (the
    /// range the CLI checks; a value outside is clamped into it, NaN is 20 Hz), so no rate
    /// makes the period's conversion panic.
    pub fn new(
        rate_hz: f64,
        robot: &armlab::tree::RigidBodyTree,
        log: &mut dyn FnMut(LogLevel, &str),
    ) -> Self {
        let tf = match TfTree::new(robot) {
            Ok(t) => Some(t),
            Err(e) => {
                log(LogLevel::Warn, &format!("no /tf: {e}"));
                None
            }
        };
        let rate_hz = if rate_hz.is_nan() {
            20.0
        } else {
            rate_hz.clamp(0.1, 1000.0)
        };
        let period = armlab::seconds::duration_from_secs("period", 1.0 / rate_hz, 1e-3..=10.0)
            .unwrap_or(Duration::from_millis(50));
        let now = Instant::now();
        NodeCycle {
            period,
            last: now,
            next: now + period,
            tf,
            problem: Problem::default(),
        }
    }

    /// The transforms of fixed joints, for `/tf_static` (none for the built-in Mover6).
    pub fn static_transforms(&mut self) -> Vec<Transform> {
        self.tf.as_mut().map(|t| t.fixed()).unwrap_or_default()
    }

    /// Advance the backend by the time since the last call, then read what this cycle
    /// publishes. Backend problems are logged as warnings when they start or change, and their
    /// end as information.
    pub fn advance<B: ArmBackend>(
        &mut self,
        bridge: &mut Bridge<B>,
        log: &mut dyn FnMut(LogLevel, &str),
    ) -> CycleOutput {
        let now = Instant::now();
        let mut problems = Vec::new();
        if let Err(e) = bridge.tick(now - self.last) {
            problems.push(format!("backend: {e}"));
        }
        self.last = now;
        let stamp = std::time::SystemTime::now();
        let sample = match bridge.joint_state() {
            Ok(s) => Some(s),
            Err(e) => {
                problems.push(format!("no joint state: {e}"));
                None
            }
        };
        let problem = (!problems.is_empty()).then(|| problems.join("; "));
        if let Some((level, line)) = self.problem.change(problem) {
            log(level, &line);
        }
        let tf = match (sample, self.tf.as_mut()) {
            (Some(s), Some(t)) => t.moving(&s.positions),
            _ => Vec::new(),
        };
        CycleOutput {
            stamp,
            sample,
            status: bridge.status().ok(),
            tf,
        }
    }

    /// Sleep until the next cycle is due (a late cycle does not make the next ones shorter).
    pub fn wait(&mut self) {
        let now = Instant::now();
        if self.next > now {
            std::thread::sleep(self.next - now);
            self.next += self.period;
        } else {
            self.next = now + self.period;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::FakeArm;

    #[test]
    fn a_lasting_problem_is_logged_when_it_starts_changes_and_ends() {
        let mut p = Problem::default();
        let down = || Some("no joint state: the arm is not connected".to_string());
        assert_eq!(p.change(None), None);
        assert_eq!(p.change(down()).map(|l| l.0), Some(LogLevel::Warn));
        assert_eq!(p.change(down()), None);
        assert_eq!(p.change(down()), None);
        let other = "backend: bus off".to_string();
        assert_eq!(p.change(Some(other.clone())), Some((LogLevel::Warn, other)));
        assert_eq!(p.change(None).map(|l| l.0), Some(LogLevel::Info));
        assert_eq!(p.change(None), None);
    }

    #[test]
    fn a_cycle_reads_sample_status_and_tf() {
        let mut logs = Vec::new();
        let mut log = |l: LogLevel, s: &str| logs.push((l, s.to_string()));
        let robot = armlab::robots::mover6().unwrap();
        let mut c = NodeCycle::new(50.0, &robot, &mut log);
        let mut b = Bridge::new(FakeArm::new());
        let out = c.advance(&mut b, &mut log);
        // The fake reports a sample even before connect; TF has one transform per link.
        assert_eq!(out.sample.map(|s| s.positions), Some([0.0; 6]));
        assert_eq!(out.tf.len(), 6);
        assert!(out.status.is_some_and(|s| !s.connected));
        assert!(c.static_transforms().is_empty());
        // wait() paces at the rate: three cycles take at least two periods (40 ms).
        let t0 = Instant::now();
        for _ in 0..3 {
            c.wait();
        }
        assert!(
            t0.elapsed() >= Duration::from_millis(39),
            "{:?}",
            t0.elapsed()
        );
    }
}
