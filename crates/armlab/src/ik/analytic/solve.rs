//! The solver: detection at construction, every solution per pose.

use super::chain::{
    closest_points, line_distance, AnalyticError, ArmFrame, Arrangement, Chain, Unsupported,
};
use super::subproblems::{rotate, sp1, sp4_coefficients, trig_roots, Angle, Harmonic, Roots};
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

/// The elbow branch. For [`Arrangement::TwoIntersecting`] the names only tell the two roots of
/// `q3` apart (up: `phi + alpha`, down: `phi - alpha`), since no line plays the part of the
/// shoulder-to-wrist line there.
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
    /// `|p_d - p|` by forward kinematics of the chain ([`AnalyticSolver::chain_pose`], the
    /// model's kinematics to rounding), metres.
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

    /// The sorted copy: insertion sort of the indices by (outside the limits, distance),
    /// then one permuted copy (at most 8 items, no allocation). The key is one integer: the
    /// bits of the distance (non-negative, so its bits order as the values do) with the top
    /// bit set outside the limits.
    #[inline(always)]
    fn sorted(&self) -> Solutions {
        let n = self.len.min(MAX_SOLUTIONS);
        let keys: [u64; MAX_SOLUTIONS] = std::array::from_fn(|i| {
            let s = &self.items[i];
            (s.distance.abs().to_bits() & !(1 << 63)) | (u64::from(!s.within_limits) << 63)
        });
        let mut idx: [u8; MAX_SOLUTIONS] = std::array::from_fn(|i| i as u8);
        for i in 1..n {
            let x = idx[i];
            let kx = keys[x as usize];
            let mut j = i;
            while j > 0 && keys[idx[j - 1] as usize] > kx {
                idx[j] = idx[j - 1];
                j -= 1;
            }
            idx[j] = x;
        }
        Solutions {
            items: std::array::from_fn(|i| {
                if i < n {
                    self.items[idx[i] as usize]
                } else {
                    Solution::default()
                }
            }),
            len: n,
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
    /// The elbow's equation `amp cos(theta - phi) = e` has constant `amp` and `phi` (it only
    /// involves the chain): two-parallel `|a + R(h2, phi) b|^2 = |t|^2` with `h2 x b` kept;
    /// two-intersecting `a . R(h3, q3) b = e + c0`.
    elbow: Harmonic,
    hxb: Vector3<f64>,
    elbow_c0: f64,
    /// Wrist: subproblem 1 with constant vectors, `sp1(k, p, x)` as `atan2(n . x, m . x)` with
    /// `n = k x p`, `m = p - (k . p) k`: for `q4` (`k = h4`, `p = h5 x h4`) and `q6`
    /// (`k = h6`, `p = h5`).
    sp1_q4: (Vector3<f64>, Vector3<f64>),
    sp1_q6: (Vector3<f64>, Vector3<f64>),
    /// The angle from axis 4 to axis 6 about axis 5 at zero.
    beta: Angle,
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
            elbow: Harmonic::new(0.0, 0.0),
            hxb: Vector3::zeros(),
            elbow_c0: 0.0,
            sp1_q4: (h[3].cross(&n54), n54 - h[3] * h[3].dot(&n54)),
            sp1_q6: (h[5].cross(&h[4]), h[4] - h[5] * h[5].dot(&h[4])),
            beta: Angle::of(beta),
            scale,
            lower: [0.0; 6],
            upper: [0.0; 6],
            chain,
        };
        for k in 0..6 {
            let i = s.chain.q_index[k];
            s.lower[k] = model.lower[i].clamp(-LIMIT_BOUND, LIMIT_BOUND);
            s.upper[k] = model.upper[i].clamp(-LIMIT_BOUND, LIMIT_BOUND);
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
            s.hxb = h2.cross(&s.b_perp);
            s.elbow = Harmonic::new(s.a_perp.dot(&s.b_perp), s.a_perp.dot(&s.hxb));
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
            let (ca, cb, minus_c0) = sp4_coefficients(&a, &h[2], &b, 0.0);
            s.elbow = Harmonic::new(ca, cb);
            s.elbow_c0 = -minus_c0;
            let mut f = h[0].cross(&h[1]).normalize();
            if f.dot(&(w0 - c)) < 0.0 {
                f = -f;
            }
            s.front = f;
        }
        s.chain.set_wrist_point(w0, 1e-12 * scale);
        s.self_check()?;
        Ok(s)
    }

    /// Construction's guard for the check every solve makes: the chain's own forward
    /// kinematics ([`Chain::fk`], which checks each solution) must reproduce the model's
    /// at a few configurations (other joints of the model at their home values).
    fn self_check(&self) -> Result<(), AnalyticError> {
        let model = self.model;
        let mut ws = model.workspace();
        let mut q = model.home_configuration();
        let mut miss = 0.0f64;
        for t in [0.0, 0.7, -2.1, 2.9] {
            let mut a = [Angle::of(0.0); 6];
            for k in 0..6 {
                let v = t * (1.0 + 0.37 * k as f64);
                a[k] = Angle::of(v);
                q[self.chain.q_index[k]] = v;
            }
            let (r, p) = self.chain.fk(&a);
            let want = *model.forward_kinematics(&mut ws, &q)?.pose(self.chain.body);
            let dr = (r - want.rotation.matrix()).abs().max();
            let dp = (p - want.translation.vector).abs().max() / self.scale;
            miss = miss.max(dr).max(dp);
        }
        if miss > 1e-9 {
            return Err(AnalyticError::Unsupported {
                body: model.frame_name(self.chain.body).to_string(),
                reason: Unsupported::ChainMismatch { miss },
            });
        }
        Ok(())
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

    /// Forward kinematics of the chain alone: the body's pose at chain joint values `q` (base
    /// first), as the product of exponentials `E1(q1) ... E6(q6) M` read from the model at
    /// construction. Every solution of [`solve`](Self::solve) is checked with these same
    /// steps (from the sines and cosines the solve computed, with no further trigonometry);
    /// construction refuses a chain where this misses the model's forward kinematics.
    ///
    /// ```
    /// use armlab::ik::analytic::AnalyticSolver;
    /// let model = armlab::robots::mover6().unwrap().compile().unwrap();
    /// let solver = AnalyticSolver::new(&model, "link6").unwrap();
    /// let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
    /// let mut ws = model.workspace();
    /// let by_model = *model.forward_kinematics(&mut ws, &q).unwrap().pose(solver.body());
    /// let by_chain = solver.chain_pose(&q);
    /// assert!((by_model.to_homogeneous() - by_chain.to_homogeneous()).abs().max() < 1e-12);
    /// ```
    pub fn chain_pose(&self, q: &[f64; 6]) -> Pose {
        let a = q.map(Angle::of);
        let (r, p) = self.chain.fk(&a);
        Pose::from_parts(p.into(), nalgebra::Rotation3::from_matrix_unchecked(r))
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
    /// checked by forward kinematics. `q0` (a full configuration) is the reference: solutions
    /// are sorted by distance from it and a continuum's free joint keeps its value. `ws` must
    /// be a workspace of the solver's model (checked; the solve itself writes nothing to it).
    ///
    /// # The check
    ///
    /// Each solution's pose is computed as `E1 ... E6 M`, the chain's product of exponentials
    /// ([`chain_pose`](Self::chain_pose)), from the sine and cosine of each of its joint
    /// angles that the solve already has: no trigonometry, and `E1 E2 E3` is computed once
    /// for the two wrist solutions that share it. `position_error` and `orientation_error` are
    /// that pose's true errors against `target` (compared in the frame of `E1 E2 E3`, which
    /// keeps lengths, and for a wrist whose axis 5 is perpendicular to axes 4 and 6 in the
    /// wrist's basis `[h4, h5, h4 x h5]`, where `E4 E5 E6` is `Rx Ry Rx` written out); a
    /// solution missing by more than [`VERIFY_TOLERANCE`] is dropped. The
    /// chain's kinematics equal the model's (to 1e-12 on the tested arms; construction
    /// refuses a model where they differ).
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
        self.solve_impl(true, target, q0)
    }

    /// [`solve`](Self::solve) without the check by forward kinematics: the same solutions,
    /// branches, limits and sorting, with `position_error` and `orientation_error` set to NaN
    /// (not computed). For callers that check themselves, or that trust the closed form once
    /// [`solve`](Self::solve) has been tested on their chain.
    pub fn solve_unverified(&self, target: &Pose, q0: &[f64]) -> Result<Solutions, AnalyticError> {
        self.solve_impl(false, target, q0)
    }

    #[inline(always)]
    fn solve_impl(
        &self,
        verify: bool,
        target: &Pose,
        q0: &[f64],
    ) -> Result<Solutions, AnalyticError> {
        self.model.check_config(q0)?;
        if !(target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.matrix().iter().all(|v| v.is_finite()))
        {
            return Err(AnalyticError::NonFiniteTarget);
        }
        let mut qref = [0.0; 6];
        for k in 0..6 {
            qref[k] = q0[self.chain.q_index[k]];
        }
        let ctx = Ctx {
            w_d: target.rotation * self.w_body + target.translation.vector,
            r_g: target.rotation.matrix() * self.rm_t,
            p_d: target.translation.vector,
            qref,
            qfit: qref.map(|v| v.clamp(-REF_BOUND, REF_BOUND)),
            verify,
        };
        let mut out = Solutions::default();
        match self.arrangement {
            Arrangement::TwoParallel => self.two_parallel(&ctx, &mut out),
            Arrangement::TwoIntersecting => self.two_intersecting(&ctx, &mut out),
        }
        Ok(out.sorted())
    }

    /// Axes 1 and 2 meet at `c`: `|E3 w - c| = |w_d - c|` gives `q3`; then
    /// `R(h2, q2) x = R(h1, -q1) y = z` with `x = E3 w - c`, `y = w_d - c`, where `z` has
    /// `h1 . z = h1 . y`, `h2 . z = h2 . x`, `|z| = |x|`: `z = alpha h1 + beta h2 + gamma h1 x h2`
    /// with two signs of `gamma` (shoulder).
    fn two_intersecting(&self, ctx: &Ctx, out: &mut Solutions) {
        let h = &self.chain.h;
        let tol = GEOM_TOL * self.scale;
        let y = ctx.w_d - self.c12;
        let (a, b) = (self.a_perp, self.b_perp);
        let e = (y.norm_squared() - self.ab2) * 0.5 - self.elbow_c0;
        let mut sing = Singularities::default();
        let (q3s, nq3) = match self.elbow.roots(e, tol * tol, MERGE_TOL) {
            Roots::None | Roots::Any => return,
            Roots::One(t) => {
                sing.elbow_stretched = true;
                ([t, t], 1)
            }
            Roots::Two(t1, t2) => ([t1, t2], 2),
        };
        let k12 = h[0].dot(&h[1]);
        let det = 1.0 - k12 * k12;
        let n12 = h[0].cross(&h[1]);
        let y_off_axis = (y - h[0] * h[0].dot(&y)).norm();
        for (i3, &a3) in q3s.iter().take(nq3).enumerate() {
            let elbow = if i3 == 0 { Elbow::Up } else { Elbow::Down };
            let x = a + rotate(&h[2], a3.s, a3.c, &b);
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
                let (a1, z) = if sing1.shoulder_on_axis {
                    let a1 = Angle::of_singular(ctx.qfit[0]);
                    (a1, rotate(&h[0], -a1.s, a1.c, &y))
                } else {
                    let z = h[0] * alpha + h[1] * beta + n12 * gamma;
                    (sp1(&h[0], &y, &z).neg(), z)
                };
                let a2 = sp1(&h[1], &x, &z);
                let shoulder = if self.front.dot(&z) >= 0.0 {
                    Shoulder::Front
                } else {
                    Shoulder::Back
                };
                let sf = self
                    .chain
                    .shoulder_frame(a1, &ctx.r_g, &ctx.p_d, ctx.verify);
                let arm = self.chain.arm_frame(&sf, a2, a3, ctx.verify);
                let f = [
                    self.fit(ctx, 0, a1.q),
                    self.fit(ctx, 1, a2.q),
                    self.fit(ctx, 2, a3.q),
                ];
                self.wrist(ctx, out, &arm, f, shoulder, elbow, sing1);
            }
        }
    }

    /// Axes 2 and 3 parallel.
    fn two_parallel(&self, ctx: &Ctx, out: &mut Solutions) {
        let (h, o) = (&self.chain.h, &self.chain.o);
        let tol = GEOM_TOL * self.scale;
        let w_d = ctx.w_d;

        // Shoulder: h2 . R(h1, theta) p = d with theta = -q1.
        let p = w_d - o[0];
        let (a, b, e) = sp4_coefficients(&h[1], &h[0], &p, self.d1);
        let mut sing = Singularities::default();
        let (q1s, nq1) = match trig_roots(a, b, e, tol, MERGE_TOL) {
            Roots::None => return,
            Roots::One(t) => {
                sing.shoulder_boundary = true;
                ([t.neg(), t], 1)
            }
            Roots::Two(t1, t2) => ([t1.neg(), t2.neg()], 2),
            Roots::Any => {
                sing.shoulder_on_axis = true;
                let a1 = Angle::of_singular(ctx.qfit[0]);
                ([a1, a1], 1)
            }
        };
        let h2 = h[1];
        let (ab, bb, hxb) = (&self.a_perp, &self.b_perp, &self.hxb);
        for &a1 in q1s.iter().take(nq1) {
            // v = E1^-1 w_d.
            let v = o[0] + rotate(&h[0], -a1.s, a1.c, &p);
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
            let t2 = t.norm_squared();
            let mut sing1 = sing;
            let (phis, nphi) = match self
                .elbow
                .roots((t2 - self.ab2) * 0.5, tol * tol, MERGE_TOL)
            {
                Roots::None | Roots::Any => continue,
                Roots::One(x) => {
                    sing1.elbow_stretched = true;
                    ([x, x], 1)
                }
                Roots::Two(x, y) => ([x, y], 2),
            };
            let sf = self
                .chain
                .shoulder_frame(a1, &ctx.r_g, &ctx.p_d, ctx.verify);
            let f1 = self.fit(ctx, 0, a1.q);
            // The arm's plane seen from the base: its "up" is the base's z turned back by
            // joint 1, `R1^T z`, the third row of R1.
            let up_arm = sf.e1.r.row(2).transpose();
            for &phi in phis.iter().take(nphi) {
                let pp = ab + bb * phi.c + hxb * phi.s;
                let a2 = sp1(&h2, &pp, &t);
                let a3 = Angle {
                    q: self.s3 * phi.q,
                    s: self.s3 * phi.s,
                    c: phi.c,
                };
                let arm = self.chain.arm_frame(&sf, a2, a3, ctx.verify);
                // Elbow label: the elbow point against the shoulder-to-wrist line, both in the
                // arm plane (perpendicular to axis 2), where the two elbow roots are mirror
                // images across that line. Turned back by joint 1 the line is `t` and the
                // elbow `de = R2 a_perp`.
                let de = rotate(&h2, a2.s, a2.c, ab);
                let nrm = de - t * (t.dot(&de) / t2.max(f64::MIN_POSITIVE));
                let nz = up_arm.dot(&nrm);
                let up = if nz.abs() > tol {
                    nz > 0.0
                } else {
                    h2.dot(&t.cross(&de)) >= 0.0
                };
                let elbow = if up { Elbow::Up } else { Elbow::Down };
                let f = [f1, self.fit(ctx, 1, a2.q), self.fit(ctx, 2, a3.q)];
                self.wrist(ctx, out, &arm, f, shoulder, elbow, sing1);
            }
        }
    }

    /// The wrist for one arm solution (the target seen from its joint 3, `arm`): up to 2
    /// solutions added to `out`.
    ///
    /// `R4 R5 R6 = rw = R123^T R_d R_M^T`; `u = rw h6 = R4 R(h5, gamma) h4` with
    /// `gamma = q5 + beta` gives `gamma` up to sign and `q4`, then `R6 h5 = R5^T R4^T rw h5`
    /// gives `q6`. The flipped solution is `(q4 + pi, -gamma - beta, q6 + pi)`: with `h5`
    /// perpendicular to `h4` and `h6 = R(h5, beta) h4`,
    /// `R(h4, pi) R(h5, x) R(h4, pi) = R(h5, -x)` and `R(h6, pi) = R(h5, beta) R(h4, pi)
    /// R(h5, -beta)` turn one product into the other (each is checked on its own).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn wrist(
        &self,
        ctx: &Ctx,
        out: &mut Solutions,
        arm: &ArmFrame,
        [f1, f2, f3]: [Fit; 3],
        shoulder: Shoulder,
        elbow: Elbow,
        sing1: Singularities,
    ) {
        let mut sing2 = sing1;
        let (a4, gamma, a6, aligned) = match arm.wrist_target() {
            Some(g) => {
                // In the wrist's basis ([`WristBasis`](super::chain::WristBasis)) the
                // target is `G = Rx(q4) Ry(gamma) Rx(q6)`: its first column
                // `(cos gamma, sin q4 sin gamma, -cos q4 sin gamma)` gives gamma and q4,
                // then `Rx(q6) = Ry(-gamma) Rx(-q4) G`, whose second column is
                // `(0, cos q6, sin q6)`, gives q6.
                let sn = (g.m21 * g.m21 + g.m31 * g.m31).sqrt();
                let aligned = sn < WRIST_ALIGNED_TOL;
                let a4 = if aligned {
                    Angle::of_singular(ctx.qfit[3])
                } else {
                    Angle::from_sc(g.m21, -g.m31)
                };
                let gamma = Angle::from_sc(sn, g.m11);
                let (v0, v1, v2) = (g.m12, g.m22, g.m32);
                let w1 = a4.c * v1 + a4.s * v2;
                let w2 = a4.c * v2 - a4.s * v1;
                let a6 = Angle::from_sc(gamma.s * v0 + gamma.c * w2, w1);
                (a4, gamma, a6, aligned)
            }
            None => {
                let h = &self.chain.h;
                let rw = arm.rw;
                let u = rw * h[5];
                let ch = u.dot(&h[3]);
                let u_perp = u - h[3] * ch;
                let sn = u_perp.norm();
                let aligned = sn < WRIST_ALIGNED_TOL;
                let a4 = if aligned {
                    Angle::of_singular(ctx.qfit[3])
                } else {
                    let (n, m) = &self.sp1_q4;
                    Angle::from_sc(n.dot(&u_perp), m.dot(&u_perp))
                };
                // gamma = atan2(sn, ch) in [0, pi] (0 or pi when aligned); q5 = gamma - beta.
                let gamma = Angle::from_sc(sn, ch);
                let a5 = gamma.minus(self.beta);
                // R6 h5 = R5^T R4^T rw h5.
                let y = rw * h[4];
                let y = rotate(&h[3], -a4.s, a4.c, &y);
                let y = rotate(&h[4], -a5.s, a5.c, &y);
                let a6 = {
                    let (n, m) = &self.sp1_q6;
                    Angle::from_sc(n.dot(&y), m.dot(&y))
                };
                (a4, gamma, a6, aligned)
            }
        };
        sing2.wrist_aligned = aligned;
        let a5 = gamma.minus(self.beta);
        let mut branch = Branch {
            shoulder,
            elbow,
            wrist: Wrist::NotFlipped,
        };
        let f = [f1, f2, f3];
        self.emit(ctx, out, arm, f, [a4, a5, a6], branch, sing2);
        if !aligned {
            branch.wrist = Wrist::Flipped;
            let wf = [a4.plus_pi(), gamma.neg().minus(self.beta), a6.plus_pi()];
            self.emit(ctx, out, arm, f, wf, branch, sing2);
        }
    }

    /// The check of one solution by forward kinematics, `T = E1 E2 E3 * E4 E5 E6 M`, from the
    /// sines and cosines of its angles: `(position error, orientation error)` against the
    /// target. With `E1 E2 E3 = (R123, p123)` and the wrist's part `(R456 R_M, x)`,
    /// `|p_d - p123 - R123 x| = |R123^T (p_d - p123) - x|` and
    /// `|R_d - R123 R456 R_M|_F = |R123^T R_d R_M^T - R456|_F` (rotations keep lengths), so the
    /// comparison happens in the arm's frame ([`ArmFrame`], shared by the two wrists).
    #[inline(always)]
    fn check(&self, arm: &ArmFrame, a4: Angle, a5: Angle, a6: Angle) -> (f64, f64) {
        let (f2, p2) = self.chain.wrist_errors(arm, a4, a5, a6);
        (p2.sqrt(), rotation_angle_from_frobenius(f2.sqrt()))
    }

    /// Joint `k`'s angle moved into its limits ([`fit_limits`]), with its squared distance
    /// from the reference.
    #[inline(always)]
    fn fit(&self, ctx: &Ctx, k: usize, q: f64) -> Fit {
        let (v, inside) = fit_limits(q, self.lower[k], self.upper[k], ctx.qfit[k]);
        let d = v - ctx.qref[k];
        Fit {
            v,
            inside,
            d2: d * d,
        }
    }

    /// One solution: its angles moved into the limits, its distance, and (when verifying)
    /// its check by forward kinematics ([`check`](Self::check)); dropped if it misses by more
    /// than [`VERIFY_TOLERANCE`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn emit(
        &self,
        ctx: &Ctx,
        out: &mut Solutions,
        arm: &ArmFrame,
        [f1, f2, f3]: [Fit; 3],
        [a4, a5, a6]: [Angle; 3],
        branch: Branch,
        singular: Singularities,
    ) {
        if out.len >= MAX_SOLUTIONS {
            return;
        }
        let (position_error, orientation_error) = if ctx.verify {
            let (p, o) = self.check(arm, a4, a5, a6);
            if !(o <= VERIFY_TOLERANCE && p <= VERIFY_TOLERANCE) {
                return;
            }
            (p, o)
        } else {
            (f64::NAN, f64::NAN)
        };
        let (f4, f5, f6) = (
            self.fit(ctx, 3, a4.q),
            self.fit(ctx, 4, a5.q),
            self.fit(ctx, 5, a6.q),
        );
        out.items[out.len] = Solution {
            q: [f1.v, f2.v, f3.v, f4.v, f5.v, f6.v],
            branch,
            within_limits: f1.inside
                && f2.inside
                && f3.inside
                && f4.inside
                && f5.inside
                && f6.inside,
            singular,
            position_error,
            orientation_error,
            distance: (f1.d2 + f2.d2 + f3.d2 + f4.d2 + f5.d2 + f6.d2).sqrt(),
        };
        out.len += 1;
    }
}

/// One joint value moved into the limits: the value, whether it is inside, and its squared
/// distance from the reference.
#[derive(Debug, Clone, Copy)]
struct Fit {
    v: f64,
    inside: bool,
    d2: f64,
}

/// What one solve works on.
struct Ctx {
    /// The wrist centre's target `T_d M^-1 w`, and the rotation `R_d R_M^T` joints 1 to 6
    /// must make.
    w_d: Vector3<f64>,
    r_g: Matrix3<f64>,
    /// The body's target position.
    p_d: Vector3<f64>,
    qref: [f64; 6],
    /// `qref` clamped to `+-REF_BOUND`: the reference of the fit to the limits, and the
    /// value a continuum's free joint keeps (equal to `qref` for any meaningful reference).
    qfit: [f64; 6],
    verify: bool,
}

/// References beyond `+-REF_BOUND` radians are taken at the bound, and joint limits beyond
/// `+-LIMIT_BOUND` (infinite ones included) at theirs: the fit to the limits then rounds
/// its multiples of `2 pi` exactly ([`fit_limits`]), and every angle the solver can return
/// is within the bounds.
const REF_BOUND: f64 = 1e15;
const LIMIT_BOUND: f64 = 2e15;

/// The angle `theta` of `R_a R_b^T`, the norm of the orientation part of
/// [`pose_error`](crate::ik::pose_error): `|R_a - R_b|_F = 2 sqrt(2) sin(theta / 2)` for
/// rotations, which is exact and cheaper than the axis-angle conversion. For the small
/// angles a check meets (`x = sin(theta / 2) < 1e-3`), `asin x = x + x^3/6 + 3 x^5/40` to a
/// relative `5e-20`.
#[cfg(test)]
fn rotation_angle_between(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    rotation_angle_from_frobenius((a - b).norm())
}

/// [`rotation_angle_between`] from `f = |R_a - R_b|_F`.
#[inline(always)]
fn rotation_angle_from_frobenius(f: f64) -> f64 {
    // 1 / (2 sqrt 2) = sqrt(2) / 4, a multiplication instead of a division.
    let x = f * (std::f64::consts::SQRT_2 / 4.0);
    if x < 1e-3 {
        let x2 = x * x;
        2.0 * x * (1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0)))
    } else {
        // Rounding may put x a little above 1 (and NaN goes to 1, as before: pi).
        2.0 * x.min(1.0).asin()
    }
}

/// `x` rounded to an integer (ties either way), without the library call `f64::round` is on
/// baseline x86_64: adding and subtracting `1.5 * 2^52` rounds, exactly for `|x| < 2^51`
/// (the callers keep their arguments below `1e15`, see [`fit_limits`]; no clamp, which
/// keeps NaN and costs more than the rounding).
#[inline(always)]
fn round_small(x: f64) -> f64 {
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    (x + SHIFTER) - SHIFTER
}

/// `ceil(x)` for `0 <= x < 2^51`, from [`round_small`].
#[inline(always)]
fn ceil_fast(x: f64) -> f64 {
    let r = round_small(x);
    if r < x {
        r + 1.0
    } else {
        r
    }
}

/// The `2 pi` equivalent of `q` inside `[lo, hi]` nearest `reference`, and whether there is
/// one; if none, the equivalent nearest `reference`. For `|q - reference| < 1e15` and
/// finite limits within `+-2e15` (the solver's angles are within a few `pi` of zero, its
/// references within [`REF_BOUND`] and its limits within [`LIMIT_BOUND`]), so that the
/// multiples of `2 pi` round exactly without a clamp.
///
/// `base`, the equivalent nearest the reference (within `pi` of it), is the answer when it is
/// inside. When it is below `lo`, the equivalents above it are `base + 2 pi k`, `k >= 1`, each
/// farther from the reference than the last: the answer is the first that reaches `lo`,
/// `k = ceil((lo - base) / 2 pi)`, if that is not above `hi`; likewise downwards.
#[inline(always)]
fn fit_limits(q: f64, lo: f64, hi: f64, reference: f64) -> (f64, bool) {
    let base = q - TAU * round_small((q - reference) * (1.0 / TAU));
    if base < lo {
        let v = base + TAU * ceil_fast((lo - base) * (1.0 / TAU));
        if v >= lo && v <= hi {
            return (v, true);
        }
        (base, false)
    } else if base > hi {
        let v = base - TAU * ceil_fast((base - hi) * (1.0 / TAU));
        if v >= lo && v <= hi {
            return (v, true);
        }
        (base, false)
    } else {
        (base, true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_angle_matches_pose_error() {
        use crate::spatial::{pose_from_xyz_rpy, rpy2rotm};
        let a = pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -1.2, 2.0]);
        for rpy in [
            [0.0, 0.0, 1e-7],
            [1e-4, 2e-4, 0.0],
            [0.0, 2.1e-3, 0.0],
            [0.4, 0.5, -0.6],
            [3.0, 0.1, 0.2],
        ] {
            let mut b = a;
            b.rotation = nalgebra::Rotation3::from_matrix_unchecked(rpy2rotm(rpy)) * a.rotation;
            let e = crate::ik::pose_error(&a, &b);
            let theta = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            let ours = rotation_angle_between(a.rotation.matrix(), b.rotation.matrix());
            assert!((ours - theta).abs() < 1e-12, "{rpy:?}");
        }
    }

    #[test]
    fn small_angle_series_matches_asin() {
        // The series branch (x < 1e-3) against the library's asin, relative to 1e-15.
        let k = nalgebra::Vector3::new(0.3, -0.5, 0.8).normalize();
        for i in 0..400 {
            let theta = 1e-12 * 1.06f64.powi(i);
            if theta > 0.01 {
                break;
            }
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(k), theta);
            let x = (r.matrix() - Matrix3::identity()).norm() / (2.0 * std::f64::consts::SQRT_2);
            let ours = rotation_angle_between(r.matrix(), &Matrix3::identity());
            let lib = 2.0 * x.asin();
            assert!((ours - lib).abs() <= 1e-15 * lib, "{theta}: {ours} {lib}");
            assert!(
                (ours - theta).abs() <= 1e-15 + 1e-12 * theta,
                "{theta}: {ours}"
            );
        }
    }

    #[test]
    fn fast_rounding_is_rounding() {
        for x in [
            0.0,
            0.49,
            0.51,
            -0.51,
            2.4999,
            -7.6,
            1234567.3,
            -1e14 - 0.7,
            4.8e14 + 0.4,
        ] {
            let r = round_small(x);
            assert!((r - x).abs() <= 0.5 && r == r.trunc(), "{x} -> {r}");
        }
        for x in [0.0, 0.2, 1.0, 1.5, 2.0000001, 17.9] {
            assert_eq!(ceil_fast(x), x.ceil(), "{x}");
        }
    }

    /// The check's errors are the true ones: at arbitrary angles and an arbitrary target (not
    /// a solution, so errors of order 1), they equal the errors of the model's own forward
    /// kinematics measured by `ik::pose_error`.
    #[test]
    fn check_reports_the_true_pose_error() {
        use rand::{Rng, SeedableRng};
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(&model, "link6").unwrap();
        let mut ws = model.workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..500 {
            let q: [f64; 6] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let qt = model.random_configuration(&mut rng);
            let target = *model
                .forward_kinematics(&mut ws, &qt)
                .unwrap()
                .pose(solver.body());
            let a = q.map(Angle::of);
            let r_g = target.rotation.matrix() * solver.rm_t;
            let sf = solver
                .chain
                .shoulder_frame(a[0], &r_g, &target.translation.vector, true);
            let arm = solver.chain.arm_frame(&sf, a[1], a[2], true);
            let (ep, eo) = solver.check(&arm, a[3], a[4], a[5]);
            let reached = *model
                .forward_kinematics(&mut ws, &q)
                .unwrap()
                .pose(solver.body());
            let e = crate::ik::pose_error(&target, &reached);
            let n3 = |v: &[f64]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let (eo_true, ep_true) = (n3(&e[..3]), n3(&e[3..]));
            assert!((ep - ep_true).abs() < 1e-12, "{ep} {ep_true}");
            assert!((eo - eo_true).abs() < 1e-9, "{eo} {eo_true}");
        }
    }

    /// The wrist solved in its basis and the general wrist (solved with vector
    /// subproblems, checked by the full product) give the same solutions, errors and names,
    /// at random configurations and at the wrist-aligned home pose.
    #[test]
    fn wrist_basis_and_general_wrist_agree() {
        use rand::SeedableRng;
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(&model, "link6").unwrap();
        assert!(solver.chain.has_wrist_basis());
        let mut general = solver.clone();
        general.chain.drop_wrist_basis();
        let mut ws = model.workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut total = 0;
        for i in 0..300 {
            let q = if i == 0 {
                model.home_configuration()
            } else {
                model.random_configuration(&mut rng)
            };
            let target = *model
                .forward_kinematics(&mut ws, &q)
                .unwrap()
                .pose(solver.body());
            let q0 = model.random_configuration(&mut rng);
            let a = solver.solve(&mut ws, &target, &q0).unwrap();
            let b = general.solve(&mut ws, &target, &q0).unwrap();
            assert_eq!(a.len(), b.len(), "{q:?}");
            if i == 0 {
                assert!(a.as_slice().iter().any(|s| s.singular.wrist_aligned));
            }
            for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
                let dq = (0..6).map(|k| (x.q[k] - y.q[k]).abs()).fold(0.0, f64::max);
                assert!(dq < 1e-9, "{q:?}: {x:?} {y:?}");
                assert_eq!(
                    (x.branch, x.singular, x.within_limits),
                    (y.branch, y.singular, y.within_limits)
                );
                assert!((x.position_error - y.position_error).abs() < 1e-12);
                assert!((x.orientation_error - y.orientation_error).abs() < 1e-9);
                total += 1;
            }
        }
        assert!(total > 1000, "{total}");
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
        // Limits two turns away: the nearest equivalent inside, 2 turns up or 3 turns down.
        let (v, ok) = fit_limits(0.5, 13.0, 14.0, 0.0);
        assert!(ok && (v - (0.5 + 2.0 * TAU)).abs() < 1e-12, "{v}");
        let (v, ok) = fit_limits(0.5, -19.0, -18.0, 0.0);
        assert!(ok && (v - (0.5 - 3.0 * TAU)).abs() < 1e-12, "{v}");
        // Half-bounded: above 10, nearest 10.
        let (v, ok) = fit_limits(0.5, 10.0, f64::INFINITY, 0.0);
        assert!(ok && (v - (0.5 + 2.0 * TAU)).abs() < 1e-12, "{v}");
        let (v, ok) = fit_limits(0.5, f64::NEG_INFINITY, -10.0, 0.0);
        assert!(ok && (v - (0.5 - 2.0 * TAU)).abs() < 1e-12, "{v}");
    }
}
