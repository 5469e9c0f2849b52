//! The motion check between two configurations (what a planner calls for an edge).
//!
//! The segment `q(t) = q0 + t (q1 - q0)`, `t` in `[0, 1]`, is checked at `n + 1` evenly spaced
//! configurations, `n = ceil(max_k |q1_k - q0_k| / resolution)` (at least 1), so consecutive
//! samples differ by at most `resolution` in every joint (rad or m).
//!
//! **The guarantee (`certified`, the default).** Between two consecutive samples, no point of
//! frame `f`'s geometry travels farther than
//!
//! `D_f = sum_j |dq_j| rho_jf` (revolute `j` on `f`'s path to the base) `+ sum_j |dq_j|`
//! (prismatic `j`),
//!
//! where `dq` is the step and `rho_jf` bounds the distance from joint `j`'s axis to any point
//! of `f`'s geometry in every configuration of the segment: the lengths of the fixed offsets
//! from joint `j` down to `f` (each frame's `ChildToJoint` and the `JointToParent` of the frames
//! below `j`), the largest travel of the prismatic joints between, and the reach of `f`'s
//! geometry from its frame origin (a point at distance `rho` from an axis turning by `dq`
//! moves along an arc of length at most `rho |dq|`). Each sample is then checked with frame
//! `f`'s margin `D_f / 2`: a world pair collides at a sample if it is closer than `D_f / 2`, a
//! self pair `(a, b)` if closer than `(D_a + D_b) / 2`. If every sample passes, no pair
//! touches anywhere on the segment: at any `t` between samples `s_k` and `s_k+1`, a point's
//! travel from `s_k` plus its travel to `s_k+1` is at most `D`, so one of the two is at most
//! `D / 2`, less than the clearance there. The check is conservative: it can report a
//! collision for a motion that passes closer than `D / 2` without touching (a finer
//! `resolution` shrinks `D`). With `certified` off, the samples are checked without margins
//! and nothing is claimed between them.

use crate::data::GeometryData;
use crate::error::{CollisionError, Result};
use crate::model::GeometryModel;
use crate::query::{CollisionOptions, CollisionStatus};
use crate::world::World;
use armlab::JointType;

/// The largest number of samples one motion check takes: 1,000,000 (a bound on its work; a
/// segment needing more is an error naming the count).
pub const MAX_MOTION_SAMPLES: usize = 1_000_000;

/// Options of [`GeometryModel::check_motion`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionOptions {
    /// The largest joint step between samples (rad for revolute, m for prismatic joints; in
    /// `(0, inf)`, default 0.01).
    pub resolution: f64,
    /// Check each sample with the travel margins that make the result hold for the whole
    /// segment (default `true`; see the module docs).
    pub certified: bool,
    /// Check only against the world.
    pub ignore_self: bool,
}

impl Default for MotionOptions {
    fn default() -> Self {
        MotionOptions {
            resolution: 0.01,
            certified: true,
            ignore_self: false,
        }
    }
}

/// What a motion check found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionResult {
    /// No collision found: with `certified`, none anywhere on the segment.
    pub free: bool,
    /// The first sample that failed, as the segment parameter `t` in `[0, 1]`, and what it
    /// found there.
    pub first_collision: Option<(f64, CollisionStatus)>,
    /// Samples checked.
    pub samples: usize,
    /// Samples in the segment (`n + 1`).
    pub total_samples: usize,
    /// The largest per-step travel bound `max_f D_f` (m): how far any point of the robot can
    /// move between two consecutive samples.
    pub max_travel: f64,
}

impl GeometryModel {
    /// Per-frame travel bounds `D_f` for the step `dq` along the segment from `q0` to `q1`
    /// (written into `gd.travel`).
    fn travel_bounds(&self, gd: &mut GeometryData, q0: &[f64], q1: &[f64], n: usize) {
        let m = &self.model;
        let value = |q: &[f64], f: armlab::FrameId| -> f64 {
            if let Some(k) = m.q_index(f) {
                q[k]
            } else if let Some((k, mul, off)) = m.mimic_of(f) {
                mul * q[k] + off
            } else {
                0.0
            }
        };
        let ids = &self.ids;
        #[allow(clippy::needless_range_loop)]
        for f in 0..self.nframes {
            gd.travel[f] = 0.0;
            if self.frame_geoms[f].is_empty() || f == 0 {
                continue;
            }
            // Walk from f to the base: `lever` is the bound on the distance from the current
            // frame's joint origin to any point of f's geometry.
            let mut lever = self.reach[f];
            let mut cur = ids[f];
            let mut d = 0.0;
            loop {
                let ctj = m.child_to_joint(cur).translation.vector.norm();
                lever += ctj;
                let (v0, v1) = (value(q0, cur), value(q1, cur));
                let step = (v1 - v0).abs() / n as f64;
                match m.joint_type(cur) {
                    JointType::Revolute => d += step * lever,
                    JointType::Prismatic => {
                        d += step;
                        lever += v0.abs().max(v1.abs());
                    }
                    JointType::Fixed => {}
                }
                lever += m.joint_to_parent(cur).translation.vector.norm();
                match m.parent(cur) {
                    Some(p) if p.index() != 0 => cur = p,
                    _ => break,
                }
            }
            gd.travel[f] = d;
        }
    }

    /// Checks the straight joint-space motion from `q0` to `q1` against self and world
    /// collisions (see the module docs for the sampling and what a `free` result
    /// guarantees). Stops at the first failing sample, scanning from `q0`.
    pub fn check_motion(
        &self,
        gd: &mut GeometryData,
        q0: &[f64],
        q1: &[f64],
        world: &World,
        opts: &MotionOptions,
    ) -> Result<MotionResult> {
        self.check_q(q0)?;
        self.check_q(q1)?;
        if !(opts.resolution.is_finite() && opts.resolution > 0.0) {
            return Err(CollisionError::BadArgument {
                what: "resolution",
                value: opts.resolution,
                reason: "must be finite and positive",
            });
        }
        let span = q0
            .iter()
            .zip(q1)
            .map(|(a, b)| (b - a).abs())
            .fold(0.0, f64::max);
        let n = (span / opts.resolution).ceil().max(1.0);
        if n.is_nan() || n >= MAX_MOTION_SAMPLES as f64 {
            return Err(CollisionError::BadArgument {
                what: "resolution",
                value: opts.resolution,
                reason: "makes more samples than MAX_MOTION_SAMPLES (1,000,000) for this segment",
            });
        }
        let n = n as usize;
        self.travel_bounds(gd, q0, q1, n);
        let max_travel = gd.travel.iter().copied().fold(0.0, f64::max);
        for f in 0..self.nframes {
            gd.margin[f] = if opts.certified {
                gd.travel[f] / 2.0
            } else {
                0.0
            };
        }
        let copts = CollisionOptions {
            ignore_self: opts.ignore_self,
            exhaustive: false,
            margin: 0.0,
        };
        let mut q = std::mem::take(&mut gd.q);
        let mut result = MotionResult {
            free: true,
            first_collision: None,
            samples: 0,
            total_samples: n + 1,
            max_travel,
        };
        for s in 0..=n {
            let t = s as f64 / n as f64;
            for k in 0..q.len() {
                q[k] = q0[k] + t * (q1[k] - q0[k]);
            }
            result.samples += 1;
            let r = self
                .update(gd, &q)
                .and_then(|_| self.collides_placed(gd, world, &copts, true));
            match r {
                Ok(st) if st.any() => {
                    result.free = false;
                    result.first_collision = Some((t, st));
                    break;
                }
                Ok(_) => {}
                Err(e) => {
                    gd.q = q;
                    gd.margin.iter_mut().for_each(|m| *m = 0.0);
                    return Err(e);
                }
            }
        }
        gd.q = q;
        gd.margin.iter_mut().for_each(|m| *m = 0.0);
        Ok(result)
    }
}
