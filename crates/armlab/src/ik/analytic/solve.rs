//! The solver: detection at construction, every solution per pose.

use super::chain::{
    closest_points, line_distance, AnalyticError, Arrangement, Chain, Unsupported, MAX_NQ,
};
use super::subproblems::{rot, rotate, sp1, sp1_sc, sp4_coefficients, trig_roots, Roots};
use crate::model::{FrameId, Model, Workspace};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::TAU;

/// At most this many solutions per pose (2 shoulder x 2 elbow x 2 wrist).
pub const MAX_SOLUTIONS: usize = 8;

/// A solution whose forward kinematics misses the target by more than this (metres, or
/// radians of orientation error) is dropped. It only happens at the edge of the workspace,
/// where a branch exists only in the least-squares sense.
pub const VERIFY_TOLERANCE: f64 = 1e-6;

/// Relative tolerance of the geometric tests at construction (axes parallel, lines meeting).
const GEOM_TOL: f64 = 1e-9;
/// Tolerance below which a wrist is taken as aligned (`|sin(theta5 + beta)|`).
const WRIST_ALIGNED_TOL: f64 = 1e-10;
/// Relative tolerance at which two roots of a position subproblem merge.
const MERGE_TOL: f64 = 1e-12;

/// The shoulder branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Shoulder {
    /// The wrist centre lies in front of axis 1, on the side the arm faces at the zero
    /// configuration (for the Mover6: the arm reaches towards the target).
    #[default]
    Front,
    /// The wrist centre lies behind axis 1: the arm turned half round and leaning back.
    Back,
}

/// The elbow branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Elbow {
    /// The elbow (joint 3's axis) lies above the line from the shoulder (joint 2's axis) to
    /// the wrist centre, "above" meaning along the base frame's +z.
    #[default]
    Up,
    /// The elbow lies below that line.
    Down,
}

/// The wrist branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Wrist {
    /// `theta5 + beta` in `[0, pi]`, where `beta` is the angle from axis 4 to axis 6 about
    /// axis 5 at the zero configuration (0 for the Mover6: not flipped means `q5 >= 0`).
    #[default]
    NotFlipped,
    /// `theta5 + beta` in `(-pi, 0)`: joints 4 and 6 turned half round the other way.
    Flipped,
}

/// The branch of a solution: one of the up to 8 ways a 6R spherical-wrist arm reaches a pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Branch {
    /// Shoulder front or back.
    pub shoulder: Shoulder,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist flipped or not.
    pub wrist: Wrist,
}

impl std::fmt::Display for Branch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = match self.shoulder {
            Shoulder::Front => "shoulder front",
            Shoulder::Back => "shoulder back",
        };
        let e = match self.elbow {
            Elbow::Up => "elbow up",
            Elbow::Down => "elbow down",
        };
        let w = match self.wrist {
            Wrist::NotFlipped => "wrist not flipped",
            Wrist::Flipped => "wrist flipped",
        };
        write!(f, "{s}, {e}, {w}")
    }
}

/// The singularities a solution sits on. A continuum (`wrist_aligned`, `shoulder_on_axis`)
/// means infinitely many configurations reach the pose; the solution is one representative,
/// the one that keeps the free joint at its value in the reference configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Singularities {
    /// Axes 4 and 6 are aligned (`sin(theta5 + beta) = 0`): only `q4 + q6` (or `q4 - q6`, when
    /// the axes point opposite ways) is fixed. Representative: `q4` of the reference.
    pub wrist_aligned: bool,
    /// The wrist centre lies on axis 1: `q1` is free. Representative: `q1` of the reference.
    pub shoulder_on_axis: bool,
    /// The wrist centre lies on the boundary of the shoulder's reach (the two shoulder
    /// branches merge; only arms with a shoulder offset have it).
    pub shoulder_boundary: bool,
    /// The elbow is fully stretched or folded: the two elbow branches merge at the boundary
    /// of the reachable workspace.
    pub elbow_stretched: bool,
}

impl Singularities {
    /// Whether any singularity is present.
    pub fn any(&self) -> bool {
        self.wrist_aligned
            || self.shoulder_on_axis
            || self.shoulder_boundary
            || self.elbow_stretched
    }

    /// Whether the solution is one of a continuum (a free joint).
    pub fn is_continuum(&self) -> bool {
        self.wrist_aligned || self.shoulder_on_axis
    }
}

impl std::fmt::Display for Singularities {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut first = true;
        for (on, name) in [
            (self.wrist_aligned, "wrist aligned (q4 and q6 a continuum)"),
            (
                self.shoulder_on_axis,
                "wrist centre on axis 1 (q1 a continuum)",
            ),
            (self.shoulder_boundary, "shoulder at the edge of its reach"),
            (self.elbow_stretched, "elbow stretched or folded"),
        ] {
            if on {
                if !first {
                    f.write_str(", ")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        if first {
            f.write_str("none")?;
        }
        Ok(())
    }
}

/// One configuration reaching the target.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Solution {
    /// The six chain joints, base first (their configuration indices are
    /// [`AnalyticSolver::q_indices`]). Each value is the `2 pi` equivalent inside the joint's
    /// limits when there is one (the nearest to the reference if several), otherwise the one
    /// nearest the reference.
    pub q: [f64; 6],
    /// Which branch.
    pub branch: Branch,
    /// Whether every joint is inside its limits.
    pub within_limits: bool,
    /// Singularities of this configuration.
    pub singular: Singularities,
    /// `|p_d - p|` by forward kinematics of the model, metres.
    pub position_error: f64,
    /// The rotation angle of `R_d R^T`, radians.
    pub orientation_error: f64,
    /// Euclidean distance in joint space from the reference configuration's chain joints.
    pub distance: f64,
}

impl Solution {
    /// The toolbox's `PoseErrorNorm` with unit weights: `|[theta k; p_d - p]|`.
    pub fn pose_error_norm(&self) -> f64 {
        self.position_error.hypot(self.orientation_error)
    }
}

/// Every solution of one pose, in a fixed-size array: within the limits first, each group
/// sorted by [`Solution::distance`] from the reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Solutions {
    items: [Solution; MAX_SOLUTIONS],
    len: usize,
}

impl Solutions {
    /// All solutions (within the limits first, then by distance).
    pub fn as_slice(&self) -> &[Solution] {
        &self.items[..self.len]
    }

    /// Number of solutions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is none (the pose is out of reach).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The solutions inside the joint limits, nearest first.
    pub fn within_limits(&self) -> impl Iterator<Item = &Solution> {
        self.as_slice().iter().filter(|s| s.within_limits)
    }

    /// The solutions outside the joint limits, nearest first.
    pub fn outside_limits(&self) -> impl Iterator<Item = &Solution> {
        self.as_slice().iter().filter(|s| !s.within_limits)
    }

    /// The nearest solution inside the limits.
    pub fn nearest(&self) -> Option<&Solution> {
        self.within_limits().next()
    }

    /// The nearest solution, inside the limits or not.
    pub fn nearest_any(&self) -> Option<&Solution> {
        self.as_slice()
            .iter()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    fn push(&mut self, s: Solution) {
        if self.len < MAX_SOLUTIONS {
            self.items[self.len] = s;
            self.len += 1;
        }
    }

    fn sort(&mut self) {
        // Insertion sort: at most 8 items, no allocation.
        let key = |s: &Solution| (u8::from(!s.within_limits), s.distance);
        for i in 1..self.len {
            let mut j = i;
            while j > 0 && {
                let (a, b) = (key(&self.items[j - 1]), key(&self.items[j]));
                a.0 > b.0 || (a.0 == b.0 && a.1 > b.1)
            } {
                self.items.swap(j - 1, j);
                j -= 1;
            }
        }
    }
}

impl<'a> IntoIterator for &'a Solutions {
    type Item = &'a Solution;
    type IntoIter = std::slice::Iter<'a, Solution>;
    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}

/// Closed-form IK of one body of one model. Construction checks that the chain from the base
/// to the body belongs to a solved family and explains why not; [`solve`](Self::solve) then
/// returns every solution of a pose without allocating.
#[derive(Debug, Clone)]
pub struct AnalyticSolver<'m> {
    model: &'m Model,
    chain: Chain,
    arrangement: Arrangement,
    /// Wrist centre in the base frame at zero, and in the body frame.
    w0: Vector3<f64>,
    w_body: Vector3<f64>,
    /// `R_M^T`.
    rm_t: Matrix3<f64>,
    /// Two-parallel: `d = h2 . (w - o1)`, the sign of `h3` against `h2`, `a = o3 - o2` and
    /// `b = w - o3` (both perpendicular to `h2`), `|a|^2 + |b|^2`, and the unit "front"
    /// direction (perpendicular to axes 1 and 2, towards the zero configuration's wrist centre).
    d1: f64,
    s3: f64,
    a_perp: Vector3<f64>,
    b_perp: Vector3<f64>,
    ab2: f64,
    front: Vector3<f64>,
    /// Two-intersecting: the common point of axes 1 and 2 (`a = o3 - c`, `b = w - o3` are then
    /// stored in `a_perp`, `b_perp` whole).
    c12: Vector3<f64>,
    /// Wrist: `h5 x h4` and `beta`.
    n54: Vector3<f64>,
    beta: f64,
    sin_cos_beta: (f64, f64),
    scale: f64,
    lower: [f64; 6],
    upper: [f64; 6],
}

impl<'m> AnalyticSolver<'m> {
    /// The solver for body `body` of `model` (the end effector).
    ///
    /// ```
    /// use armlab::ik::analytic::AnalyticSolver;
    /// let model = armlab::robots::mover6().unwrap().compile().unwrap();
    /// let solver = AnalyticSolver::new(&model, "link6").unwrap();
    /// let mut ws = model.workspace();
    /// let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
    /// let target = *model.forward_kinematics(&mut ws, &q).unwrap().pose(model.frame("link6").unwrap());
    /// let sols = solver.solve(&mut ws, &target, &model.home_configuration()).unwrap();
    /// assert_eq!(sols.len(), 8); // every branch reaches this pose
    /// assert!(sols.as_slice().iter().all(|s| s.position_error < 1e-12));
    /// ```
    pub fn new(model: &'m Model, body: &str) -> Result<Self, AnalyticError> {
        let f = model.body_frame(body, "it cannot be an end effector")?;
        Self::for_frame(model, f)
    }

    /// The solver for the body at frame `body`.
    pub fn for_frame(model: &'m Model, body: FrameId) -> Result<Self, AnalyticError> {
        let chain = Chain::extract(model, body)?;
        let bname = model.frame_name(body).to_string();
        let names: [String; 6] = std::array::from_fn(|k| chain.joint_name(model, k).to_string());
        let name = |k: usize| names[k].clone();
        let err = |reason| AnalyticError::Unsupported {
            body: bname.clone(),
            reason,
        };
        let (h, o) = (&chain.h, &chain.o);
        let scale = o
            .iter()
            .map(|p| (p - o[0]).norm())
            .chain(std::iter::once((chain.m.translation.vector - o[0]).norm()))
            .fold(0.0, f64::max)
            .max(1e-3);
        let tol = GEOM_TOL * scale;
        let parallel = |a: &Vector3<f64>, b: &Vector3<f64>| a.cross(b).norm() < GEOM_TOL;

        // Spherical wrist.
        if parallel(&h[3], &h[4]) {
            return Err(err(Unsupported::WristAxesParallel {
                a: name(3),
                b: name(4),
            }));
        }
        if parallel(&h[4], &h[5]) {
            return Err(err(Unsupported::WristAxesParallel {
                a: name(4),
                b: name(5),
            }));
        }
        let (p4, p5) = closest_points(&o[3], &h[3], &o[4], &h[4]);
        let w0 = (p4 + p5) * 0.5;
        let miss = (p4 - p5).norm().max(line_distance(&w0, &o[5], &h[5]));
        if miss > tol {
            return Err(err(Unsupported::NotSphericalWrist {
                j4: name(3),
                j5: name(4),
                j6: name(5),
                miss,
            }));
        }
        for k in [3, 5] {
            let cos = h[4].dot(&h[k]);
            if cos.abs() > GEOM_TOL {
                return Err(err(Unsupported::WristNotOrthogonal {
                    j5: name(4),
                    other: name(k),
                    cos,
                }));
            }
        }
        let n54 = h[4].cross(&h[3]).normalize();
        let beta = h[4].dot(&h[3].cross(&h[5])).atan2(h[3].dot(&h[5]));

        let arrangement_err = |why| {
            err(Unsupported::Arrangement {
                j1: name(0),
                j2: name(1),
                j3: name(2),
                why,
            })
        };
        let mut s = AnalyticSolver {
            model,
            arrangement: Arrangement::TwoParallel,
            w0,
            w_body: chain.m.inverse_transform_point(&w0.into()).coords,
            rm_t: chain.m.rotation.matrix().transpose(),
            d1: 0.0,
            s3: 1.0,
            a_perp: Vector3::zeros(),
            b_perp: Vector3::zeros(),
            ab2: 0.0,
            front: Vector3::zeros(),
            c12: Vector3::zeros(),
            n54,
            beta,
            sin_cos_beta: beta.sin_cos(),
            scale,
            lower: [0.0; 6],
            upper: [0.0; 6],
            chain,
        };
        for k in 0..6 {
            let i = s.chain.q_index[k];
            s.lower[k] = model.lower[i];
            s.upper[k] = model.upper[i];
        }
        let (h, o) = (&s.chain.h, &s.chain.o);
        if parallel(&h[1], &h[2]) {
            if parallel(&h[0], &h[1]) {
                return Err(arrangement_err(
                    "axes 1, 2 and 3 are parallel (the wrist centre could only move in a plane)",
                ));
            }
            let h2 = h[1];
            let perp = |v: Vector3<f64>| v - h2 * h2.dot(&v);
            s.s3 = h2.dot(&h[2]).signum();
            s.a_perp = perp(o[2] - o[1]);
            s.b_perp = perp(w0 - o[2]);
            if s.a_perp.norm() < tol {
                return Err(arrangement_err("axes 2 and 3 coincide"));
            }
            if s.b_perp.norm() < tol {
                return Err(arrangement_err("the wrist centre lies on axis 3"));
            }
            s.ab2 = s.a_perp.norm_squared() + s.b_perp.norm_squared();
            s.d1 = h2.dot(&(w0 - o[0]));
            let mut f = h[0].cross(&h2).normalize();
            if f.dot(&(w0 - o[0])) < 0.0 {
                f = -f;
            }
            s.front = f;
        } else if parallel(&h[0], &h[1]) {
            return Err(arrangement_err(
                "axes 1 and 2 are parallel and axes 2 and 3 are not (solved: axes 2 and 3 parallel, or axes 1 and 2 intersecting)",
            ));
        } else {
            let (p1, p2) = closest_points(&o[0], &h[0], &o[1], &h[1]);
            if (p1 - p2).norm() > tol {
                return Err(arrangement_err(
                    "axes 2 and 3 are not parallel and axes 1 and 2 do not intersect (solved: one or the other)",
                ));
            }
            let c = (p1 + p2) * 0.5;
            let (a, b) = (o[2] - c, w0 - o[2]);
            let perp3 = |v: Vector3<f64>| (v - h[2] * h[2].dot(&v)).norm();
            if perp3(a) * perp3(b) < tol * tol {
                return Err(arrangement_err(
                    "the distance of the wrist centre from where axes 1 and 2 meet does not depend on joint 3",
                ));
            }
            s.arrangement = Arrangement::TwoIntersecting;
            s.c12 = c;
            s.a_perp = a;
            s.b_perp = b;
            s.ab2 = a.norm_squared() + b.norm_squared();
            let mut f = h[0].cross(&h[1]).normalize();
            if f.dot(&(w0 - c)) < 0.0 {
                f = -f;
            }
            s.front = f;
        }
        Ok(s)
    }

    /// The model this solver is for.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// The end-effector frame.
    pub fn body(&self) -> FrameId {
        self.chain.body
    }

    /// The arrangement of the first three axes that was detected.
    pub fn arrangement(&self) -> Arrangement {
        self.arrangement
    }

    /// The configuration indices of the six chain joints, base first.
    pub fn q_indices(&self) -> [usize; 6] {
        self.chain.q_index
    }

    /// The names of the six chain joints, base first.
    pub fn joint_names(&self) -> [&'m str; 6] {
        std::array::from_fn(|k| self.chain.joint_name(self.model, k))
    }

    /// The wrist centre (where axes 4, 5 and 6 meet) in the base frame at the zero
    /// configuration.
    pub fn wrist_center(&self) -> Vector3<f64> {
        self.w0
    }

    /// `q0` with the chain joints replaced by the solution's: a full configuration.
    pub fn config(&self, solution: &Solution, q0: &[f64]) -> Vec<f64> {
        let mut q = q0.to_vec();
        for k in 0..6 {
            q[self.chain.q_index[k]] = solution.q[k];
        }
        q
    }

    /// The nearest solution within the joint limits (`None` when no branch is within them or
    /// the pose is out of reach): a seed for the numeric solver.
    pub fn nearest(
        &self,
        ws: &mut Workspace,
        target: &Pose,
        q0: &[f64],
    ) -> Result<Option<Solution>, AnalyticError> {
        Ok(self.solve(ws, target, q0)?.nearest().copied())
    }

    /// Every configuration of the chain that puts the body at `target` (base frame), each
    /// checked by forward kinematics of the model. `q0` (a full configuration) is the
    /// reference: solutions are sorted by distance from it, a continuum's free joint keeps its
    /// value, and the joints off the chain keep theirs during the check.
    ///
    /// # Method
    ///
    /// With `T(q) = E1 ... E6 M` (product of exponentials at the zero configuration), the
    /// wrist centre `w` is fixed by joints 4 to 6, so `E1 E2 E3 w = w_d = T_d M^-1 w`.
    /// Joints 2 and 3 turn about parallel axes, which keep the component along `h2`:
    /// `h2 . R(h1, -q1)(w_d - o1) = h2 . (w - o1)` gives up to two `q1` (shoulder). The
    /// distance from axis 2 is kept by joint 2: `|a + R(h2, q3) b| = |v - o2|_perp` gives up
    /// to two `q3` (elbow), then `q2` turns one vector onto another. The orientation left,
    /// `R4 R5 R6 = (R1 R2 R3)^T R_d R_M^T`, gives `q5` up to sign (wrist flip) from the image of
    /// `h6`, then `q4` and `q6` each by one angle.
    pub fn solve(
        &self,
        ws: &mut Workspace,
        target: &Pose,
        q0: &[f64],
    ) -> Result<Solutions, AnalyticError> {
        ws.check(self.model)?;
        self.solve_impl(Some(ws), target, q0)
    }

    /// [`solve`](Self::solve) without the check by forward kinematics: the same solutions,
    /// branches, limits and sorting, with `position_error` and `orientation_error` set to NaN
    /// (not computed). For callers that check themselves, or that trust the closed form once
    /// [`solve`](Self::solve) has been tested on their chain.
    pub fn solve_unverified(&self, target: &Pose, q0: &[f64]) -> Result<Solutions, AnalyticError> {
        self.solve_impl(None, target, q0)
    }

    fn solve_impl(
        &self,
        mut ws: Option<&mut Workspace>,
        target: &Pose,
        q0: &[f64],
    ) -> Result<Solutions, AnalyticError> {
        let model = self.model;
        model.check_config(q0)?;
        if !(target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.matrix().iter().all(|v| v.is_finite()))
        {
            return Err(AnalyticError::NonFiniteTarget);
        }
        let mut qref = [0.0; 6];
        for k in 0..6 {
            qref[k] = q0[self.chain.q_index[k]];
        }
        let mut out = Solutions::default();
        let mut raw = [([0.0; 6], Branch::default(), Singularities::default()); MAX_SOLUTIONS];
        let n = self.solve_raw(target, &qref, &mut raw);

        let nq = model.nq();
        let mut qfull = [0.0; MAX_NQ];
        qfull[..nq].copy_from_slice(q0);
        for (q, branch, singular) in raw.iter().take(n) {
            let mut sol = Solution {
                q: *q,
                branch: *branch,
                singular: *singular,
                within_limits: true,
                ..Default::default()
            };
            let mut d2 = 0.0;
            for k in 0..6 {
                let (v, inside) = fit_limits(q[k], self.lower[k], self.upper[k], qref[k]);
                sol.q[k] = v;
                sol.within_limits &= inside;
                d2 += (v - qref[k]) * (v - qref[k]);
                qfull[self.chain.q_index[k]] = v;
            }
            sol.distance = d2.sqrt();
            let Some(ws) = ws.as_deref_mut() else {
                sol.orientation_error = f64::NAN;
                sol.position_error = f64::NAN;
                out.push(sol);
                continue;
            };
            model.fk_unchecked(ws, &qfull[..nq]);
            let reached = &ws.poses[self.chain.body.index()];
            sol.position_error = (target.translation.vector - reached.translation.vector).norm();
            sol.orientation_error = rotation_angle_between(target, reached);
            if sol.orientation_error <= VERIFY_TOLERANCE && sol.position_error <= VERIFY_TOLERANCE {
                out.push(sol);
            }
        }
        out.sort();
        Ok(out)
    }

    /// The closed form itself: up to 8 raw solutions (angles in any `2 pi` range), no check.
    fn solve_raw(
        &self,
        target: &Pose,
        qref: &[f64; 6],
        out: &mut [([f64; 6], Branch, Singularities); MAX_SOLUTIONS],
    ) -> usize {
        let w_d = target.rotation * self.w_body + target.translation.vector;
        let r_g = target.rotation.matrix() * self.rm_t;
        match self.arrangement {
            Arrangement::TwoParallel => self.two_parallel(&w_d, &r_g, qref, out),
            Arrangement::TwoIntersecting => self.two_intersecting(&w_d, &r_g, qref, out),
        }
    }

    /// Axes 1 and 2 meet at `c`: `|E3 w - c| = |w_d - c|` gives `q3`; then
    /// `R(h2, q2) x = R(h1, -q1) y = z` with `x = E3 w - c`, `y = w_d - c`, where `z` has
    /// `h1 . z = h1 . y`, `h2 . z = h2 . x`, `|z| = |x|`: `z = alpha h1 + beta h2 + gamma h1 x h2`
    /// with two signs of `gamma` (shoulder).
    fn two_intersecting(
        &self,
        w_d: &Vector3<f64>,
        r_g: &Matrix3<f64>,
        qref: &[f64; 6],
        out: &mut [([f64; 6], Branch, Singularities); MAX_SOLUTIONS],
    ) -> usize {
        let h = &self.chain.h;
        let tol = GEOM_TOL * self.scale;
        let mut n = 0;
        let y = w_d - self.c12;
        let (a, b) = (self.a_perp, self.b_perp);
        let (ca, cb, e) = sp4_coefficients(&a, &h[2], &b, (y.norm_squared() - self.ab2) * 0.5);
        let mut sing = Singularities::default();
        let (q3s, nq3) = match trig_roots(ca, cb, e, tol * tol, MERGE_TOL) {
            Roots::None | Roots::Any => return 0,
            Roots::One(t) => {
                sing.elbow_stretched = true;
                ([t, 0.0], 1)
            }
            Roots::Two(t1, t2) => ([t1, t2], 2),
        };
        let k12 = h[0].dot(&h[1]);
        let det = 1.0 - k12 * k12;
        let n12 = h[0].cross(&h[1]);
        let y_off_axis = (y - h[0] * h[0].dot(&y)).norm();
        for (i3, &q3) in q3s.iter().take(nq3).enumerate() {
            let elbow = if i3 == 0 { Elbow::Up } else { Elbow::Down };
            let (s3, c3) = q3.sin_cos();
            let x = a + rotate(&h[2], s3, c3, &b);
            let (hy, hx) = (h[0].dot(&y), h[1].dot(&x));
            let alpha = (hy - k12 * hx) / det;
            let beta = (hx - k12 * hy) / det;
            let x2 = x.norm_squared();
            let g2 = (x2 - (alpha * alpha + beta * beta + 2.0 * alpha * beta * k12)) / det;
            let mut sing1 = sing;
            let (gammas, ng) = if y_off_axis < tol {
                sing1.shoulder_on_axis = true;
                ([0.0, 0.0], 1)
            } else if g2 < -MERGE_TOL * x2 {
                continue;
            } else if g2 <= MERGE_TOL * x2 {
                sing1.shoulder_boundary = true;
                ([0.0, 0.0], 1)
            } else {
                let g = g2.sqrt();
                ([g, -g], 2)
            };
            for &gamma in gammas.iter().take(ng) {
                let (q1, s1, c1, z) = if sing1.shoulder_on_axis {
                    let (s1, c1) = qref[0].sin_cos();
                    (qref[0], s1, c1, rotate(&h[0], -s1, c1, &y))
                } else {
                    let z = h[0] * alpha + h[1] * beta + n12 * gamma;
                    let (t, s, c) = sp1_sc(&h[0], &y, &z);
                    (-t, -s, c, z)
                };
                let (q2, s2, c2) = sp1_sc(&h[1], &x, &z);
                let shoulder = if self.front.dot(&z) >= 0.0 {
                    Shoulder::Front
                } else {
                    Shoulder::Back
                };
                let r123 = rot(&h[0], s1, c1) * rot(&h[1], s2, c2) * rot(&h[2], s3, c3);
                self.wrist(
                    &r123,
                    r_g,
                    qref,
                    [q1, q2, q3],
                    shoulder,
                    elbow,
                    sing1,
                    out,
                    &mut n,
                );
            }
        }
        n
    }

    /// Axes 2 and 3 parallel.
    fn two_parallel(
        &self,
        w_d: &Vector3<f64>,
        r_g: &Matrix3<f64>,
        qref: &[f64; 6],
        out: &mut [([f64; 6], Branch, Singularities); MAX_SOLUTIONS],
    ) -> usize {
        let (h, o) = (&self.chain.h, &self.chain.o);
        let tol = GEOM_TOL * self.scale;
        let mut n = 0;
        let w_d = *w_d;

        // Shoulder: h2 . R(h1, theta) p = d with theta = -q1.
        let p = w_d - o[0];
        let (a, b, e) = sp4_coefficients(&h[1], &h[0], &p, self.d1);
        let mut sing = Singularities::default();
        let (q1s, nq1) = match trig_roots(a, b, e, tol, MERGE_TOL) {
            Roots::None => return 0,
            Roots::One(t) => {
                sing.shoulder_boundary = true;
                ([-t, 0.0], 1)
            }
            Roots::Two(t1, t2) => ([-t1, -t2], 2),
            Roots::Any => {
                sing.shoulder_on_axis = true;
                ([qref[0], 0.0], 1)
            }
        };
        let h2 = h[1];
        for &q1 in q1s.iter().take(nq1) {
            let (s1, c1) = q1.sin_cos();
            // v = E1^-1 w_d.
            let v = o[0] + rotate(&h[0], -s1, c1, &p);
            let t = {
                let d = v - o[1];
                d - h2 * h2.dot(&d)
            };
            let shoulder = if self.front.dot(&(v - o[0])) >= 0.0 {
                Shoulder::Front
            } else {
                Shoulder::Back
            };
            // Elbow: |a + R(h2, phi) b|^2 = |t|^2, phi = s3 q3.
            let (ab, bb) = (self.a_perp, self.b_perp);
            let hxb = h2.cross(&bb);
            let ea = (t.norm_squared() - self.ab2) * 0.5;
            let mut sing1 = sing;
            let (phis, nphi) = match trig_roots(ab.dot(&bb), ab.dot(&hxb), ea, tol * tol, MERGE_TOL)
            {
                Roots::None | Roots::Any => continue,
                Roots::One(x) => {
                    sing1.elbow_stretched = true;
                    ([x, 0.0], 1)
                }
                Roots::Two(x, y) => ([x, y], 2),
            };
            let r1 = rot(&h[0], s1, c1);
            for &phi in phis.iter().take(nphi) {
                let (sp, cp) = phi.sin_cos();
                let pp = ab + bb * cp + hxb * sp;
                let (q2, s2, c2) = sp1_sc(&h2, &pp, &t);
                let q3 = self.s3 * phi;
                let r12 = r1 * rot(&h2, s2, c2);
                // R(h3, q3) = R(h2, s3 q3) = R(h2, phi).
                let r123 = r12 * rot(&h2, sp, cp);
                // Elbow label: the elbow point against the shoulder-to-wrist line, in the base.
                let sh = o[0] + r1 * (o[1] - o[0]);
                let el = o[0] + r1 * (o[1] - o[0] + rotate(&h2, s2, c2, &(o[2] - o[1])));
                // Both in the arm plane (perpendicular to axis 2), where the two elbow roots
                // are mirror images across the shoulder-to-wrist line.
                let h2w = r1 * h2;
                let dl = w_d - sh;
                let dl = dl - h2w * h2w.dot(&dl);
                let de = el - sh;
                let de = de - h2w * h2w.dot(&de);
                let nrm = de - dl * (dl.dot(&de) / dl.norm_squared().max(f64::MIN_POSITIVE));
                let up = if nrm.z.abs() > tol {
                    nrm.z > 0.0
                } else {
                    h2w.dot(&dl.cross(&de)) >= 0.0
                };
                let elbow = if up { Elbow::Up } else { Elbow::Down };
                self.wrist(
                    &r123,
                    r_g,
                    qref,
                    [q1, q2, q3],
                    shoulder,
                    elbow,
                    sing1,
                    out,
                    &mut n,
                );
            }
        }
        n
    }

    /// The wrist for one arm solution: up to 2 solutions appended to `out`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn wrist(
        &self,
        r123: &Matrix3<f64>,
        r_g: &Matrix3<f64>,
        qref: &[f64; 6],
        [q1, q2, q3]: [f64; 3],
        shoulder: Shoulder,
        elbow: Elbow,
        sing1: Singularities,
        out: &mut [([f64; 6], Branch, Singularities); MAX_SOLUTIONS],
        n: &mut usize,
    ) {
        let h = &self.chain.h;
        // Wrist: R4 R5 R6 = rw; u = rw h6 = R4 R(h5, gamma) h4, gamma = q5 + beta.
        let rw = r123.transpose() * r_g;
        let u = rw * h[5];
        let ch = u.dot(&h[3]);
        let u_perp = u - h[3] * ch;
        let sn = u_perp.norm();
        let mut sing2 = sing1;
        let aligned = sn < WRIST_ALIGNED_TOL;
        sing2.wrist_aligned = aligned;
        let nw = if aligned { 1 } else { 2 };
        for flip in 0..nw {
            let sign = if flip == 0 { 1.0 } else { -1.0 };
            let (q4, s4, c4) = if aligned {
                let (s4, c4) = qref[3].sin_cos();
                (qref[3], s4, c4)
            } else {
                sp1_sc(&h[3], &(self.n54 * sign), &u_perp)
            };
            // gamma = +-atan2(sn, ch) (0 or pi when aligned); q5 = gamma - beta.
            let r = (sn * sn + ch * ch).sqrt(); // 1 up to rounding: u is a unit vector
            let gamma = sign * sn.atan2(ch);
            let (sg, cg) = (sign * sn / r, ch / r);
            let (sb, cb) = self.sin_cos_beta;
            let q5 = gamma - self.beta;
            let (s5, c5) = (sg * cb - cg * sb, cg * cb + sg * sb);
            // R6 h5 = R5^T R4^T rw h5.
            let y = rw * h[4];
            let y = rotate(&h[3], -s4, c4, &y);
            let y = rotate(&h[4], -s5, c5, &y);
            let q6 = sp1(&h[5], &h[4], &y);
            let wrist = if gamma >= 0.0 && flip == 0 {
                Wrist::NotFlipped
            } else {
                Wrist::Flipped
            };
            out[*n] = (
                [q1, q2, q3, q4, q5, q6],
                Branch {
                    shoulder,
                    elbow,
                    wrist,
                },
                sing2,
            );
            *n += 1;
        }
    }
}

/// The angle `theta` of `R_a R_b^T`, the norm of the orientation part of
/// [`pose_error`](crate::ik::pose_error): `|R_a - R_b|_F = 2 sqrt(2) sin(theta / 2)` for
/// rotations, which is exact and cheaper than the axis-angle conversion.
fn rotation_angle_between(a: &Pose, b: &Pose) -> f64 {
    let f = (a.rotation.matrix() - b.rotation.matrix()).norm();
    2.0 * (f / (2.0 * std::f64::consts::SQRT_2)).min(1.0).asin()
}

/// The `2 pi` equivalent of `q` inside `[lo, hi]` nearest `reference`, and whether there is
/// one; if none, the equivalent nearest `reference`.
fn fit_limits(q: f64, lo: f64, hi: f64, reference: f64) -> (f64, bool) {
    // Nearest to the reference first.
    let base = q - TAU * ((q - reference) / TAU).round();
    if base >= lo && base <= hi {
        return (base, true);
    }
    let mut best: Option<f64> = None;
    for k in 1..=3 {
        for cand in [base + TAU * k as f64, base - TAU * k as f64] {
            if cand >= lo && cand <= hi {
                let better = best.is_none_or(|b| (cand - reference).abs() < (b - reference).abs());
                if better {
                    best = Some(cand);
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    match best {
        Some(b) => (b, true),
        None => (base, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_angle_matches_pose_error() {
        use crate::spatial::{pose_from_xyz_rpy, rpy2rotm};
        let a = pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -1.2, 2.0]);
        for rpy in [[0.0, 0.0, 1e-7], [0.4, 0.5, -0.6], [3.0, 0.1, 0.2]] {
            let mut b = a;
            b.rotation = nalgebra::Rotation3::from_matrix_unchecked(rpy2rotm(rpy)) * a.rotation;
            let e = crate::ik::pose_error(&a, &b);
            let theta = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            assert!(
                (rotation_angle_between(&a, &b) - theta).abs() < 1e-12,
                "{rpy:?}"
            );
        }
    }

    #[test]
    fn fit_limits_brings_angles_inside() {
        use std::f64::consts::PI;
        // 3.0 rad with limits [-pi/2, pi/2]: no equivalent inside.
        let (v, ok) = fit_limits(3.0, -PI / 2.0, PI / 2.0, 0.0);
        assert!(!ok && (v - 3.0).abs() < 1e-15);
        // 3.0 - 2 pi = -3.283 is inside [-4, 0]: the reference 0 would pick 3.0 first.
        let (v, ok) = fit_limits(3.0, -4.0, 0.0, 0.0);
        assert!(ok && (v - (3.0 - TAU)).abs() < 1e-12);
        // Unbounded: nearest the reference, 6.0 is 2 pi away from -0.283.
        let (v, ok) = fit_limits(-0.283, f64::NEG_INFINITY, f64::INFINITY, 6.0);
        assert!(ok && (v - (-0.283 + TAU)).abs() < 1e-12);
    }
}
