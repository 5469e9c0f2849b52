//! The viewer's state (configuration, marker body and weights, stored configurations, the
//! last closed-form branches) and what each request does to it. Synchronous and free of I/O:
//! the WebSocket session ([`crate::session`]) feeds it requests and sends its replies.

use crate::backend::{Backend, Command};
use crate::drag::{BranchConfig, DragSolver};
use crate::error::{Result, ViewError};
use crate::protocol::{self as p, Request};
use armlab::error::{Fixed, Short};
use armlab::ik::{check_target, Weights};
use armlab::spatial::Pose;
use armlab::{Model, Workspace};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use serde_json::{json, Value};
use std::sync::Arc;
use std::time::Instant;

/// How far (rad or m) a requested joint value may lie outside its limits and still be taken
/// (clamped): rounding of values converted from degrees.
pub const LIMIT_SLACK: f64 = 1e-9;
/// Default seconds between stored configurations in an export.
pub const DEFAULT_STEP_SECONDS: f64 = 2.0;

/// Everything the page shows, kept on the server (so a reloaded page finds it again).
#[derive(Debug)]
pub struct ViewState {
    model: Arc<Model>,
    label: String,
    ws: Workspace,
    q: Vec<f64>,
    drag: DragSolver,
    weights: Weights,
    stored: Vec<Vec<f64>>,
    cursor: Option<usize>,
    branches: Vec<BranchConfig>,
}

/// Column-major 4x4 (WebGL's order) of a pose.
fn mat16(p: &Pose) -> Vec<f64> {
    p.to_homogeneous().as_slice().to_vec()
}

/// `{position, quaternion [w x y z], matrix (row-major 4x4)}` of a pose.
pub fn pose_json(p: &Pose) -> Value {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    let t = p.translation.vector;
    let h = p.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| h[(r, c)]).collect())
        .collect();
    json!({
        "position": [t.x, t.y, t.z],
        "quaternion": [q.w, q.i, q.j, q.k],
        "matrix": rows,
    })
}

impl ViewState {
    /// The state at the home configuration, marker on `marker` (default: the tool end,
    /// [`Model::tool_body`]: the last body of the longest chain, never a fixed base frame).
    pub fn new(model: Arc<Model>, label: String, marker: Option<&str>) -> Result<Self> {
        let body = match marker {
            Some(b) => model.body_frame(b, "it cannot carry the marker")?,
            None => model
                .tool_body()
                .ok_or_else(|| ViewError::Unavailable("the robot has no bodies".into()))?,
        };
        let q = model.home_configuration();
        let drag = DragSolver::new(model.clone(), body)?;
        let mut s = ViewState {
            ws: model.workspace(),
            model,
            label,
            q,
            drag,
            weights: Weights::ONES,
            stored: Vec::new(),
            cursor: None,
            branches: Vec::new(),
        };
        s.refresh_branches()?;
        Ok(s)
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The current configuration.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The `welcome` message: the robot's structure, joints and limits, and the server's limits.
    pub fn welcome(&self, backend: Option<&Backend>) -> Value {
        let m = &self.model;
        let frames: Vec<Value> = (0..m.num_frames())
            .filter_map(|i| crate::frame_at(m, i))
            .map(|f| {
                json!({
                    "name": m.frame_name(f),
                    "parent": m.parent(f).map(|p| p.index()),
                })
            })
            .collect();
        let joints: Vec<Value> = (0..m.nq())
            .map(|k| {
                let lim = |x: f64| if x.is_finite() { Some(x) } else { None };
                json!({
                    "name": m.config_joint_names()[k],
                    "frame": m.q_frame(k).index(),
                    "kind": m.q_joint_type(k).name(),
                    "lower": lim(m.lower_limits()[k]),
                    "upper": lim(m.upper_limits()[k]),
                    "home": m.home_configuration()[k],
                })
            })
            .collect();
        json!({
            "type": "welcome",
            "protocol": p::PROTOCOL_VERSION,
            "robot": self.label,
            "frames": frames,
            "joints": joints,
            "marker_body": m.frame_name(self.drag.body()),
            "weights": self.weights.0,
            "closed_form": self.drag.has_closed_form(),
            "backend": backend.map(|b| {
                let s = b.status();
                json!({"description": s.description, "motion_allowed": s.motion_allowed})
            }),
            "limits": {
                "max_message_bytes": p::MAX_MESSAGE_BYTES,
                "max_messages_per_second": p::MAX_MESSAGES_PER_SECOND,
                "max_target_distance": p::MAX_TARGET_DISTANCE,
                "max_weight": p::MAX_WEIGHT,
                "max_stored": p::MAX_STORED,
                "max_jog_seconds": p::MAX_JOG_SECONDS,
            },
        })
    }

    fn poses(&mut self, q: &[f64]) -> Result<Vec<Pose>> {
        let kin = self.model.forward_kinematics(&mut self.ws, q)?;
        Ok(kin.poses().to_vec())
    }

    fn marker_pose(&mut self) -> Result<Pose> {
        let b = self.drag.body();
        Ok(*self
            .model
            .forward_kinematics(&mut self.ws, &self.q)?
            .pose(b))
    }

    fn refresh_branches(&mut self) -> Result<()> {
        self.branches = if self.drag.has_closed_form() {
            let t = self.marker_pose()?;
            self.drag.branches(&t, &self.q.clone())?
        } else {
            Vec::new()
        };
        Ok(())
    }

    /// The `state` message: configuration, every frame's pose, the marker, the branches and
    /// the stored configurations; `ik` is the drag outcome when the state follows a drag.
    pub fn state(&mut self, ik: Option<Value>) -> Result<Value> {
        let q = self.q.clone();
        let frames: Vec<Vec<f64>> = self.poses(&q)?.iter().map(mat16).collect();
        let marker = self.marker_pose()?;
        let mut branches = Vec::with_capacity(self.branches.len());
        for b in self.branches.clone() {
            // Ghost poses in single precision: they are only drawn.
            let ghost: Vec<Vec<f32>> = self
                .poses(&b.q)?
                .iter()
                .map(|p| mat16(p).iter().map(|&x| x as f32).collect())
                .collect();
            branches.push(json!({
                "q": b.q, "label": b.label, "within_limits": b.within_limits, "frames": ghost,
            }));
        }
        let mut m = pose_json(&marker);
        m["body"] = json!(self.model.frame_name(self.drag.body()));
        Ok(json!({
            "type": "state",
            "q": q,
            "frames": frames,
            "marker": m,
            "weights": self.weights.0,
            "branches": branches,
            "stored": self.stored,
            "stored_cursor": self.cursor,
            "ik": ik,
        }))
    }

    /// Checks a configuration: length, finite, within limits (to [`LIMIT_SLACK`], for values
    /// converted from degrees in the page), and returns it clamped into the limits.
    pub fn check_q(&self, what: &str, q: &[f64]) -> Result<Vec<f64>> {
        p::check_len(what, q, self.model.nq())?;
        p::check_finite(what, q)?;
        self.model
            .check_config(q)
            .map_err(|e| ViewError::OutOfRange {
                what: what.into(),
                why: e.to_string(),
            })?;
        let (lo, hi) = (self.model.lower_limits(), self.model.upper_limits());
        if let Some(v) = self
            .model
            .limit_violations(q)
            .into_iter()
            .find(|v| v.value < v.lower - LIMIT_SLACK || v.value > v.upper + LIMIT_SLACK)
        {
            return Err(ViewError::OutOfRange {
                what: what.into(),
                why: format!(
                    "{} = {} is outside its limits [{}, {}]",
                    v.joint,
                    Short(v.value),
                    Short(v.lower),
                    Short(v.upper)
                ),
            });
        }
        Ok(q.iter()
            .enumerate()
            .map(|(k, x)| x.clamp(lo[k], hi[k]))
            .collect())
    }

    fn set_q(&mut self, q: Vec<f64>) -> Result<()> {
        self.q = q;
        self.refresh_branches()
    }

    /// Handles one request; the returned messages are the replies (the direct reply first).
    pub fn handle(&mut self, req: Request, backend: Option<&Backend>) -> Result<Vec<Value>> {
        let state = |s: &mut Self| Ok(vec![s.state(None)?]);
        match req {
            Request::Ping => Ok(vec![json!({"type": "pong"})]),
            Request::SetConfig { q } => {
                let q = self.check_q("q", &q)?;
                self.set_q(q)?;
                state(self)
            }
            Request::GetPose { body } => {
                let f = match &body {
                    Some(b) => self.model.frame(b)?,
                    None => self.drag.body(),
                };
                let q = self.q.clone();
                let pose = *self.model.forward_kinematics(&mut self.ws, &q)?.pose(f);
                let mut v = pose_json(&pose);
                v["type"] = json!("pose");
                v["body"] = json!(self.model.frame_name(f));
                v["q"] = json!(q);
                Ok(vec![v])
            }
            Request::SetMarkerBody { body } => {
                let f = self.model.body_frame(&body, "it cannot carry the marker")?;
                self.drag = DragSolver::new(self.model.clone(), f)?;
                self.refresh_branches()?;
                state(self)
            }
            Request::SetWeights { weights } => {
                p::check_len("weights", &weights, 6)?;
                p::check_finite("weights", &weights)?;
                if let Some(w) = weights.iter().find(|w| !(0.0..=p::MAX_WEIGHT).contains(*w)) {
                    return Err(ViewError::OutOfRange {
                        what: "weights".into(),
                        why: format!("{} is outside 0..={}", Short(*w), Short(p::MAX_WEIGHT)),
                    });
                }
                let w: [f64; 6] = std::array::from_fn(|i| weights[i]);
                self.weights = Weights::new(w)?;
                state(self)
            }
            Request::Drag {
                position,
                quaternion,
            } => {
                let target = drag_target(&position, &quaternion)?;
                let t0 = Instant::now();
                let q0 = self.q.clone();
                let o = self.drag.solve(&target, &self.weights, &q0)?;
                let solve_us = t0.elapsed().as_secs_f64() * 1e6;
                self.set_q(o.q)?;
                let message = (!o.reached).then(|| {
                    format!(
                        "marker out of reach: showing the best available pose ({} mm, {} deg off)",
                        Fixed(o.position_error * 1e3, 1),
                        Fixed(o.orientation_error.to_degrees(), 2)
                    )
                });
                let ik = json!({
                    "reached": o.reached,
                    "status": o.status,
                    "algorithm": o.algorithm,
                    "position_error": o.position_error,
                    "orientation_error": o.orientation_error,
                    "solve_us": solve_us,
                    "target": pose_json(&target),
                    "message": message,
                });
                Ok(vec![self.state(Some(ik))?])
            }
            Request::ChooseBranch { index } => {
                let Some(b) = self.branches.get(index) else {
                    return Err(ViewError::OutOfRange {
                        what: "index".into(),
                        why: format!("no branch {index} (there are {})", self.branches.len()),
                    });
                };
                if !b.within_limits {
                    return Err(ViewError::Unavailable(format!(
                        "branch {index} ({}) is outside the joint limits",
                        b.label
                    )));
                }
                let q = b.q.clone();
                self.set_q(q)?;
                state(self)
            }
            Request::StoreAdd => {
                if self.stored.len() >= p::MAX_STORED {
                    return Err(ViewError::Unavailable(format!(
                        "at most {} stored configurations",
                        p::MAX_STORED
                    )));
                }
                self.stored.push(self.q.clone());
                self.cursor = Some(self.stored.len() - 1);
                state(self)
            }
            Request::StoreRemove { index } => {
                self.stored_index(index)?;
                self.stored.remove(index);
                self.cursor = match self.stored.len() {
                    0 => None,
                    n => Some(index.min(n - 1)),
                };
                state(self)
            }
            Request::StoreGoto { index } => {
                self.stored_index(index)?;
                self.cursor = Some(index);
                let q = self.stored[index].clone();
                self.set_q(q)?;
                state(self)
            }
            Request::StoreClear => {
                self.stored.clear();
                self.cursor = None;
                state(self)
            }
            Request::StoreExport { seconds_per_step } => {
                let dt = seconds_per_step.unwrap_or(DEFAULT_STEP_SECONDS);
                if !(dt.is_finite() && dt > 0.0 && dt <= p::MAX_STEP_SECONDS) {
                    return Err(ViewError::OutOfRange {
                        what: "seconds_per_step".into(),
                        why: format!(
                            "{} is outside (0, {}]",
                            Short(dt),
                            Short(p::MAX_STEP_SECONDS)
                        ),
                    });
                }
                if self.stored.is_empty() {
                    return Err(ViewError::Unavailable(
                        "no stored configurations to export".into(),
                    ));
                }
                let traj: Vec<Value> = self
                    .stored
                    .iter()
                    .enumerate()
                    .map(|(k, q)| json!({"time_s": dt * (k + 1) as f64, "q": q}))
                    .collect();
                // Playable: what `armlab robot follow` accepts, six joints and at most the
                // hour a plan may last (1000 configurations at 3600 s a step are not).
                let duration_s = dt * self.stored.len() as f64;
                let playable = self.model.nq() == armlab::robots::MOVER6_NUM_JOINTS
                    && duration_s <= armlab_robot::driver::Plan::MAX_DURATION_S;
                Ok(vec![json!({
                    "type": "export",
                    "trajectory": traj,
                    "duration_s": duration_s,
                    "playable": playable,
                })])
            }
            Request::BackendMove { q } => {
                let b = motion_backend(backend)?;
                let q = self.check_q("q", &q)?;
                let j = six(&q)?;
                b.command(Command::MoveTo(j))
                    .map_err(ViewError::MotionRefused)?;
                Ok(vec![json!({"type": "accepted", "what": "backend_move"})])
            }
            Request::BackendJog {
                velocity,
                duration_s,
            } => {
                let b = motion_backend(backend)?;
                p::check_len("velocity", &velocity, armlab::robots::MOVER6_NUM_JOINTS)?;
                p::check_finite("velocity", &velocity)?;
                if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= p::MAX_JOG_SECONDS)
                {
                    return Err(ViewError::OutOfRange {
                        what: "duration_s".into(),
                        why: format!(
                            "{} is outside (0, {}]",
                            Short(duration_s),
                            Short(p::MAX_JOG_SECONDS)
                        ),
                    });
                }
                let v = six(&velocity)?;
                let d = armlab::seconds::duration_from_secs(
                    "duration_s",
                    duration_s,
                    0.0..=p::MAX_JOG_SECONDS,
                )
                .map_err(|e| ViewError::OutOfRange {
                    what: "duration_s".into(),
                    why: e.to_string(),
                })?;
                b.command(Command::Jog(v, d))
                    .map_err(ViewError::MotionRefused)?;
                Ok(vec![json!({"type": "accepted", "what": "backend_jog"})])
            }
            Request::BackendStop => {
                let b = backend.ok_or_else(no_backend)?;
                b.stop();
                Ok(vec![json!({"type": "accepted", "what": "backend_stop"})])
            }
            Request::BackendAdopt => {
                let b = backend.ok_or_else(no_backend)?;
                let q = b.status().measured_q.ok_or_else(|| {
                    ViewError::Backend("no measured joints (not connected)".into())
                })?;
                let q = self.check_q("measured joints", &q)?;
                self.set_q(q)?;
                state(self)
            }
        }
    }

    fn stored_index(&self, index: usize) -> Result<()> {
        if index >= self.stored.len() {
            return Err(ViewError::OutOfRange {
                what: "index".into(),
                why: format!(
                    "no stored configuration {index} (there are {})",
                    self.stored.len()
                ),
            });
        }
        Ok(())
    }
}

fn no_backend() -> ViewError {
    ViewError::MotionRefused("no arm: start the viewer with --backend".into())
}

fn motion_backend(b: Option<&Backend>) -> Result<&Backend> {
    let b = b.ok_or_else(no_backend)?;
    if !b.status().motion_allowed {
        return Err(ViewError::MotionRefused(
            "motion needs --allow-motion: nothing was sent to the arm".into(),
        ));
    }
    Ok(b)
}

fn six(v: &[f64]) -> Result<[f64; 6]> {
    p::check_len("joints", v, 6)?;
    Ok(std::array::from_fn(|i| v[i]))
}

/// The drag target from its message fields, checked: position finite and within
/// [`p::MAX_TARGET_DISTANCE`] of the base, quaternion finite with norm in `1e-3..=1e3`.
pub fn drag_target(position: &[f64], quaternion: &[f64]) -> Result<Pose> {
    p::check_len("position", position, 3)?;
    p::check_len("quaternion", quaternion, 4)?;
    p::check_finite("position", position)?;
    p::check_finite("quaternion", quaternion)?;
    let t = Vector3::new(position[0], position[1], position[2]);
    // A coordinate past the bound is refused by itself first: the norm of [1e200, 1e200, 0]
    // overflows to inf.
    if let Some(x) = position.iter().find(|x| x.abs() > p::MAX_TARGET_DISTANCE) {
        return Err(ViewError::OutOfRange {
            what: "position".into(),
            why: format!(
                "a coordinate of {} m is more than {} m from the base",
                Short(*x),
                Short(p::MAX_TARGET_DISTANCE)
            ),
        });
    }
    if t.norm() > p::MAX_TARGET_DISTANCE {
        return Err(ViewError::OutOfRange {
            what: "position".into(),
            why: format!(
                "{} m from the base, more than {} m",
                Fixed(t.norm(), 3),
                Short(p::MAX_TARGET_DISTANCE)
            ),
        });
    }
    let raw = nalgebra::Quaternion::new(quaternion[0], quaternion[1], quaternion[2], quaternion[3]);
    let n = raw.norm();
    if !(1e-3..=1e3).contains(&n) {
        return Err(ViewError::OutOfRange {
            what: "quaternion".into(),
            why: format!("norm {} is outside 1e-3..=1e3", Short(n)),
        });
    }
    let r = UnitQuaternion::from_quaternion(raw).to_rotation_matrix();
    let pose = Pose::from_parts(Translation3::from(t), r);
    check_target(&pose)?;
    Ok(pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> ViewState {
        let m = Arc::new(armlab::robots::mover6().unwrap().compile().unwrap());
        ViewState::new(m, "mover6".into(), None).unwrap()
    }

    #[test]
    fn stored_configurations_export_as_a_follow_trajectory() {
        let mut s = state();
        s.handle(Request::StoreAdd, None).unwrap();
        let q = vec![0.1, 0.2, 0.3, -0.1, 0.2, 0.5];
        s.handle(Request::SetConfig { q: q.clone() }, None).unwrap();
        s.handle(Request::StoreAdd, None).unwrap();
        let r = s
            .handle(
                Request::StoreExport {
                    seconds_per_step: Some(1.5),
                },
                None,
            )
            .unwrap();
        let traj: Vec<armlab_robot::driver::TrajectoryPoint> =
            serde_json::from_value(r[0]["trajectory"].clone()).unwrap();
        assert_eq!(traj.len(), 2);
        assert_eq!((traj[0].time_s, traj[1].time_s), (1.5, 3.0));
        assert_eq!(traj[1].q.to_vec(), q);
        assert_eq!(traj[0].q, [0.0; 6]);
    }

    #[test]
    fn stored_index_errors_name_the_count() {
        let mut s = state();
        let e = s.handle(Request::StoreGoto { index: 3 }, None).unwrap_err();
        assert!(e.to_string().contains("there are 0"), "{e}");
    }

    #[test]
    fn drag_target_rejects_far_and_degenerate_poses() {
        assert!(drag_target(&[0.0; 3], &[1.0, 0.0, 0.0, 0.0]).is_ok());
        let e = drag_target(&[200.0, 0.0, 0.0], &[1.0, 0.0, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("more than"), "{e}");
        let e = drag_target(&[0.0; 3], &[0.0; 4]).unwrap_err();
        assert!(e.to_string().contains("norm"), "{e}");
        let e = drag_target(&[f64::NAN, 0.0, 0.0], &[1.0, 0.0, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("position[0]"), "{e}");
    }

    #[test]
    fn motion_without_backend_is_refused() {
        let mut s = state();
        let e = s
            .handle(Request::BackendMove { q: vec![0.0; 6] }, None)
            .unwrap_err();
        assert_eq!(e.code(), "motion_refused");
    }
}
