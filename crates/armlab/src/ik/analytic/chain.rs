//! Extracting a chain from a model and deciding whether it has a closed form.
//!
//! # A second forward kinematics, kept for its measured gain
//!
//! The chain's product of exponentials ([`Chain::fk`] and the pieces the solve's check uses:
//! [`Chain::first`], [`Chain::push`], [`Chain::arm_frame`], [`Chain::wrist_errors`]) is the
//! one forward kinematics besides the model's kernel (`model::kinematics::fk_step`). It is
//! evaluated from the sines and cosines the solve already has (no trigonometry), shares
//! `E1` per shoulder and `E1 E2 E3` per elbow among the branches, and compares in joint 3's
//! frame. The alternative, checking each solution with the model's own FK, was measured in
//! the same criterion run (`cargo bench -p armlab --bench analytic`,
//! `armlab/solve_unverified+model_fk_check`, two interleaved runs on a loaded 2-core machine):
//! 10.2 and 11.7 us per pose against 5.9 and 5.3 us for `armlab/solve`, 1.7x and 2.2x slower.
//! By instruction count (callgrind), the chain's check costs about 1,690 instructions per pose
//! for its 8 solutions (`solve` 8,773 minus `solve_unverified` 7,081), where one model FK is
//! 1,196, about 9,600 for 8. See `docs/ik-analytic.md`, "The check".
//!
//! The polish of a chain solved through its nominal geometry ([`Chain::polish`]) evaluates the
//! same product once more, with its Jacobian, in `pose_and_jacobian`: each joint through its own
//! origin, for the few Newton steps of the rare chains that are of their family only to a
//! tolerance.

use super::angles::rotation_angle_from_frobenius;
use super::family::Unsupported;
use super::subproblems::{rotate, Angle, Axis};
use crate::model::{FrameId, Model};
use crate::spatial::Pose;
use crate::tree::JointType;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// At most this many Newton steps (tried steps, accepted or not) polish one solution of a chain solved through its nominal
/// geometry ([`Chain::polish`]); from a start within `1e-4` of the arm's size it converges
/// quadratically, in two to four steps (more from the starts beside a fold,
/// [`Harmonic::starts`](super::subproblems::Harmonic::starts)).
pub(crate) const POLISH_MAX_STEPS: usize = 60;
/// The polish stops when `max(position error / scale, orientation error)` is below this.
pub(crate) const POLISH_GOAL: f64 = 1e-15;
/// The least `mu` of `(J^T J + mu I) dq = J^T e` (the Jacobian's columns are of order 1): a
/// step of Newton's method wherever the smallest singular value of `J` is well above `1e-6`.
const POLISH_DAMPING: f64 = 1e-12;

/// The chain of a model from its base to one body, read at the zero configuration.
///
/// The motion is the product of exponentials `T(q) = E1(q1) ... E6(q6) M`, where `Ei` turns
/// about the line through `o[i]` along `h[i]` (base frame, every joint at zero) and `M` is the
/// body's pose at the zero configuration. Fixed joints fold into `o`, `h` and `M`.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    pub(crate) body: FrameId,
    pub(crate) frames: [FrameId; 6],
    pub(crate) q_index: [usize; 6],
    pub(crate) h: [Vector3<f64>; 6],
    pub(crate) o: [Vector3<f64>; 6],
    pub(crate) m: Pose,
    /// The axes with their `k k^T`; for joints 1 to 3, `o - (h . o) h` and `h x o`, which give
    /// `o - R(h, q) o = (1 - c)(o - (h . o) h) - s (h x o)`.
    axes: [Axis; 6],
    o_perp: [Vector3<f64>; 3],
    h_x_o: [Vector3<f64>; 3],
    /// `R_M` as a matrix, and the wrist's lever arms `m_t - o6`, `o6 - o5`, `o5 - o4`.
    rm: Matrix3<f64>,
    m_o6: Vector3<f64>,
    o6_o5: Vector3<f64>,
    o5_o4: Vector3<f64>,
    /// When axes 4, 5 and 6 pass through one point `w` (to `1e-12` of the arm's size):
    /// `(w, m_t - w)`, and then `E4 E5 E6 m_t = w + R4 R5 R6 (m_t - w)`.
    wrist_point: Option<(Vector3<f64>, Vector3<f64>)>,
    /// `Some(s3)` when `h3 = s3 h2` (to 1e-15), `s3 = +-1`: then `R2 R3 = R(h2, q2 + s3 q3)`.
    h23: Option<f64>,
    /// The wrist in its own basis, when it has a centre and `h5` is perpendicular to `h4`
    /// and `h6` to 1e-15 ([`WristBasis`]).
    wrist_basis: Option<WristBasis>,
}

/// The wrist's part in the orthonormal basis `B = [h4, h5, h4 x h5]` (when `h5` is
/// perpendicular to `h4` and `h6`, and the axes meet in `w`). There `h6 = Ry(beta) e1`, with
/// `beta` the angle from `h4` to `h6` about `h5`, so `R(h4, q4) = B Rx(q4) B^T`,
/// `R(h5, q5) = B Ry(q5) B^T`, `R(h6, q6) = B Ry(beta) Rx(q6) Ry(-beta) B^T` and
/// `R4 R5 R6 = B L Ry(-beta) B^T` with `L = Rx(q4) Ry(q5 + beta) Rx(q6)`, a product of
/// three elementary rotations written out entry by entry. Rotations keep lengths, so
/// `|R4 R5 R6 - rw|_F = |L - B^T rw B Ry(beta)|_F` and, with `x = w + R4 R5 R6 (m_t - w)`,
/// `|p - x| = |B^T (p - w) - L Ry(-beta) B^T (m_t - w)|`: the same product, in other
/// coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WristBasis {
    /// `B^T`.
    bt: Matrix3<f64>,
    /// `B Ry(beta)`.
    b_beta: Matrix3<f64>,
    /// `Ry(-beta) B^T (m_t - w)`.
    m: Vector3<f64>,
    /// The wrist centre.
    w: Vector3<f64>,
    /// `sin beta`, `cos beta`.
    sb: f64,
    cb: f64,
    /// When `h3 = +-h2` ([`Chain::arm_frame`]'s folded path): `R(h2, theta) B =
    /// c P + s Q + C` with `P = B - h2 h2^T B`, `Q = [h2]x B`, `C = h2 h2^T B`; and for the
    /// position `B^T R3^T t3 + B^T w = c3 u3 - s3 v3 + k3` with `u3 = B^T (o3 - (h3 . o3) h3)`,
    /// `v3 = B^T (h3 x o3)`, `k3 = B^T ((h3 . o3) h3 - o3 + w)` (`t3 = o3 - R3 o3`).
    r2b: [Matrix3<f64>; 3],
    u3: Vector3<f64>,
    v3: Vector3<f64>,
    k3: Vector3<f64>,
}

/// The target seen from joint 1's frame: `R1^T r` and `R1^T (p_d - p1)`, for `E1 = (R1, p1)`,
/// where `r` is `R_d R_M^T` as [`Chain::wrist_rotation`] gives it (`R_d R_M^T B Ry(beta)`
/// for a chain whose arm frame is folded into its [`WristBasis`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ShoulderFrame {
    pub(crate) e1: Prefix,
    pub(crate) g: Matrix3<f64>,
    pub(crate) d: Vector3<f64>,
}

/// The target seen from the arm: `rw = R123^T R_d R_M^T` (what joints 4 to 6 must turn) and
/// `p_d = R123^T (p_d - p123)` (where they must carry the body's origin), for
/// `E1 E2 E3 = (R123, p123)`. When the arm frame is folded into the [`WristBasis`] (a wrist
/// basis and `h3 = +-h2`, see [`Chain::arm_frame`]) only `g` and `pw` are computed, and `rw`
/// and `p_d` are zero.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ArmFrame {
    pub(crate) rw: Matrix3<f64>,
    pub(crate) p_d: Vector3<f64>,
    /// With a [`WristBasis`]: `B^T rw B Ry(beta)` and (when the position is asked for)
    /// `B^T (p_d - w)`, what the wrist is solved and checked in.
    g: Option<Matrix3<f64>>,
    pw: Vector3<f64>,
}

impl ArmFrame {
    /// `B^T rw B Ry(beta)`, the rotation the wrist must make seen in its [`WristBasis`]
    /// (`Rx(q4) Ry(q5 + beta) Rx(q6)`), when the chain has one.
    #[inline(always)]
    pub(crate) fn wrist_target(&self) -> Option<&Matrix3<f64>> {
        self.g.as_ref()
    }
}

/// The product `E1 ... Ek` of the first joints' motions, a rigid motion `x -> r x + p`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prefix {
    pub(crate) r: Matrix3<f64>,
    pub(crate) p: Vector3<f64>,
}

fn names(model: &Model, frames: &[FrameId]) -> String {
    frames
        .iter()
        .map(|&f| model.joint_name(f).unwrap_or("?"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Chain {
    pub(crate) fn extract(model: &Model, body: FrameId) -> crate::Result<Chain> {
        let bname = model.frame_name(body).to_string();
        let unsupported = |reason| crate::Error::NoClosedForm {
            body: bname.clone(),
            reason,
        };
        let mut path: Vec<FrameId> = model
            .path_to_base(body)
            .filter(|&f| model.joint_type(f) != JointType::Fixed)
            .collect();
        path.reverse();
        let jname = |f: FrameId| model.joint_name(f).unwrap_or("?").to_string();
        for &f in &path {
            if model.joint_type(f) == JointType::Prismatic {
                return Err(unsupported(Unsupported::Prismatic { joint: jname(f) }));
            }
            if model.mimic_of(f).is_some() {
                return Err(unsupported(Unsupported::Mimic { joint: jname(f) }));
            }
        }
        if path.len() != 6 {
            return Err(unsupported(Unsupported::JointCount {
                found: path.len(),
                joints: names(model, &path),
            }));
        }
        let mut ws = model.workspace();
        let zeros = vec![0.0; model.nq()];
        let kin = model.forward_kinematics(&mut ws, &zeros)?;
        let mut frames = [FrameId::BASE; 6];
        let mut q_index = [0; 6];
        let mut h = [Vector3::zeros(); 6];
        let mut o = [Vector3::zeros(); 6];
        for (k, &f) in path.iter().enumerate() {
            frames[k] = f;
            q_index[k] = model
                .q_index(f)
                .expect("a moving joint that is not a mimic has a configuration index");
            let (axis, origin) = kin.joint_axis_world(f);
            h[k] = axis.normalize();
            o[k] = origin;
        }
        let m = *kin.pose(body);
        Ok(Chain::from_lines(body, frames, q_index, h, o, m))
    }

    /// The chain of the same joints with other lines (`h[k]` unit, through `o[k]`) and the
    /// same `M`: the nominal geometry of a chain that is of a family only to a tolerance.
    pub(crate) fn with_lines(&self, h: [Vector3<f64>; 6], o: [Vector3<f64>; 6]) -> Chain {
        Chain::from_lines(self.body, self.frames, self.q_index, h, o, self.m)
    }

    pub(crate) fn from_lines(
        body: FrameId,
        frames: [FrameId; 6],
        q_index: [usize; 6],
        h: [Vector3<f64>; 6],
        o: [Vector3<f64>; 6],
        m: Pose,
    ) -> Chain {
        Chain {
            axes: h.map(Axis::new),
            o_perp: std::array::from_fn(|k| o[k] - h[k] * h[k].dot(&o[k])),
            h_x_o: std::array::from_fn(|k| h[k].cross(&o[k])),
            body,
            frames,
            q_index,
            h,
            o,
            rm: *m.rotation.matrix(),
            m_o6: m.translation.vector - o[5],
            o6_o5: o[5] - o[4],
            o5_o4: o[4] - o[3],
            wrist_point: None,
            h23: {
                let s3 = h[1].dot(&h[2]).signum();
                ((h[2] - h[1] * s3).norm() <= 1e-15).then_some(s3)
            },
            wrist_basis: None,
            m,
        }
    }

    /// How far the lines of `other` (the same joints) are from this chain's: the largest
    /// change of a unit axis direction, or of a point of `other`'s line from this chain's
    /// line over `scale` (both dimensionless). 0 for the same lines.
    pub(crate) fn line_deviation(&self, other: &Chain, scale: f64) -> f64 {
        (0..6)
            .map(|k| {
                let dh = (other.h[k] - self.h[k]).norm();
                let dp = line_distance(&other.o[k], &self.o[k], &self.h[k]) / scale;
                dh.max(dp)
            })
            .fold(0.0, f64::max)
    }

    /// The body's pose at `q` by the general product `E1 ... E6 M` (each joint through its
    /// own origin, no shortcut), with the geometric Jacobian for the polish: column `k` is
    /// `(w_k, w_k x (p - x_k) / scale)`, `w_k` and `x_k` joint `k`'s axis and origin moved by
    /// the joints before it. Returns `(R, p, J)` with `R` the rotation of `E1 ... E6` (the
    /// body's is `R R_M`).
    fn pose_and_jacobian(
        &self,
        q: &[f64; 6],
        scale: f64,
    ) -> (Matrix3<f64>, Vector3<f64>, Matrix6<f64>) {
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        let mut w = [Vector3::zeros(); 6];
        let mut x = [Vector3::zeros(); 6];
        for k in 0..6 {
            w[k] = r * self.h[k];
            x[k] = r * self.o[k] + p;
            let (s, c) = q[k].sin_cos();
            let rk = self.axes[k].rot(s, c);
            p += r * (self.o[k] - rk * self.o[k]);
            r *= rk;
        }
        let pb = r * self.m.translation.vector + p;
        let mut j = Matrix6::zeros();
        for k in 0..6 {
            let v = w[k].cross(&(pb - x[k])) / scale;
            j.fixed_view_mut::<3, 1>(0, k).copy_from(&w[k]);
            j.fixed_view_mut::<3, 1>(3, k).copy_from(&v);
        }
        (r, pb, j)
    }

    /// The pose error of this chain at `q` against the target (`r_g = R_d R_M^T`, `p_d`):
    /// the residual `e = (vee(R_g R^T) small-angle, (p_d - p) / scale)`, its squared norm,
    /// `(position error, orientation error)` (the solve's check's measures), and `J`.
    fn residual(
        &self,
        q: &[f64; 6],
        r_g: &Matrix3<f64>,
        p_d: &Vector3<f64>,
        scale: f64,
    ) -> (Vector6<f64>, f64, (f64, f64), Matrix6<f64>) {
        let (r, p, j) = self.pose_and_jacobian(q, scale);
        let dp = p_d - p;
        let e_r = r_g * r.transpose();
        let dpn = dp / scale;
        let e = Vector6::new(
            0.5 * (e_r.m32 - e_r.m23),
            0.5 * (e_r.m13 - e_r.m31),
            0.5 * (e_r.m21 - e_r.m12),
            dpn.x,
            dpn.y,
            dpn.z,
        );
        let errs = (dp.norm(), rotation_angle_from_frobenius((r_g - r).norm()));
        // The rotation part of e is sin(theta) k: add the part it misses for large errors.
        let m2 = e.norm_squared() + errs.1 * errs.1 * 1e-3;
        (e, m2, errs, j)
    }

    /// Newton's method on the pose error of this chain, from `q` (Gauss-Newton on the 6x6
    /// system `J dq = e`, `e` the orientation error `vee(R_g R^T)` (small-angle) over the
    /// position error `(p_d - p) / scale`, solved as `(J^T J + mu I) dq = J^T e`; `mu` starts
    /// at `1e-12`, so a regular `J` gives Newton's step, and a step that does not reduce
    /// `|e|` is retried with ten times the `mu` (Levenberg-Marquardt), which keeps the
    /// iteration from jumping across a fold of the workspace). At most
    /// [`POLISH_MAX_STEPS`] steps; stops when the larger of `position error / scale` and
    /// the orientation error is below [`POLISH_GOAL`], or nothing reduces the error. `q`
    /// becomes the best iterate, and the return value is its `(position error, orientation
    /// error)` against the target (`r_g = R_d R_M^T`, `p_d`), the same measures as the
    /// solve's check. Fixed-size arithmetic: no allocation.
    pub(crate) fn polish(
        &self,
        q: &mut [f64; 6],
        r_g: &Matrix3<f64>,
        p_d: &Vector3<f64>,
        scale: f64,
    ) -> (f64, f64) {
        let (mut e, mut m2, mut errs, mut j) = self.residual(q, r_g, p_d, scale);
        let mut mu = POLISH_DAMPING;
        let mut tries = 0;
        while tries < POLISH_MAX_STEPS && (errs.0 / scale).max(errs.1) > POLISH_GOAL {
            tries += 1;
            let a = j.tr_mul(&j) + Matrix6::identity() * mu;
            let Some(ch) = nalgebra::Cholesky::new(a) else {
                break;
            };
            let dq = ch.solve(&j.tr_mul(&e));
            if !dq.iter().all(|v| v.is_finite()) {
                break;
            }
            let qt: [f64; 6] = std::array::from_fn(|k| q[k] + dq[k]);
            let (et, m2t, errst, jt) = self.residual(&qt, r_g, p_d, scale);
            if m2t < m2 {
                (*q, e, m2, errs, j) = (qt, et, m2t, errst, jt);
                mu = (mu * 0.1).max(POLISH_DAMPING);
            } else {
                mu *= 10.0;
                if mu > 1e6 {
                    break;
                }
            }
        }
        errs
    }

    /// `E1(q1)` and the target (rotation `r_g = R_d R_M^T`, position `p_d`) seen from it; the
    /// position only when `position` is set.
    #[inline(always)]
    pub(crate) fn shoulder_frame(
        &self,
        a1: Angle,
        r_g: &Matrix3<f64>,
        p_d: &Vector3<f64>,
        position: bool,
    ) -> ShoulderFrame {
        let e1 = self.first(a1);
        ShoulderFrame {
            g: e1.r.tr_mul(r_g),
            d: if position {
                e1.r.tr_mul(&(p_d - e1.p))
            } else {
                Vector3::zeros()
            },
            e1,
        }
    }

    /// The target seen from the arm after joints 2 and 3: with `Ek = (Rk, tk)`,
    /// `tk = ok - Rk ok`, `rw = R3^T R2^T g` and `p_d = R3^T (R2^T (d - t2) - t3)` (the
    /// position only when `position` is set). With a [`WristBasis`] and `h3 = +-h2` (the
    /// spherical wrists with parallel axes 2 and 3), `sf` must come from
    /// [`wrist_rotation`](Self::wrist_rotation)'s rotation and the frame is folded: the
    /// wrist's `g` and `pw` straight from `R23 B = c P + s Q + C` (measured: about 390 fewer
    /// instructions per Mover6 solve than `rw` then `B^T rw B Ry(beta)`).
    #[inline(always)]
    pub(crate) fn arm_frame(
        &self,
        sf: &ShoulderFrame,
        a2: Angle,
        a3: Angle,
        position: bool,
    ) -> ArmFrame {
        let t2 = self.o_perp[1] * (1.0 - a2.c) - self.h_x_o[1] * a2.s;
        if let (Some(wb), Some(s3)) = (&self.wrist_basis, self.h23) {
            // Folded: `sf.g = R1^T r_g B Ry(beta)` ([`wrist_rotation`](Self::wrist_rotation)),
            // so `g = B^T R23^T sf.g = (R23 B)^T sf.g`, and
            // `pw = B^T (R23^T (d - t2) - R3^T t3 - w) = (R23 B)^T (d - t2) - (c3 u3 - s3 v3 + k3)`.
            let (s, c) = (s3 * a3.s, a3.c);
            let (s23, c23) = (a2.s * c + a2.c * s, a2.c * c - a2.s * s);
            let [p, q, k] = &wb.r2b;
            let rb = p * c23 + q * s23 + k;
            return ArmFrame {
                rw: Matrix3::zeros(),
                p_d: Vector3::zeros(),
                g: Some(rb.tr_mul(&sf.g)),
                pw: if position {
                    rb.tr_mul(&(sf.d - t2)) - (wb.u3 * a3.c - wb.v3 * a3.s + wb.k3)
                } else {
                    Vector3::zeros()
                },
            };
        }
        let t3 = self.o_perp[2] * (1.0 - a3.c) - self.h_x_o[2] * a3.s;
        match self.h23 {
            Some(s3) => {
                // R(h3, q3) = R(h2, s3 q3), so R2 R3 = R(h2, q2 + s3 q3).
                let (s, c) = (s3 * a3.s, a3.c);
                let r23 = self.axes[1].rot(a2.s * c + a2.c * s, a2.c * c - a2.s * s);
                self.arm(
                    r23.tr_mul(&sf.g),
                    if position {
                        r23.tr_mul(&(sf.d - t2)) - rotate(&self.h[2], -a3.s, a3.c, &t3)
                    } else {
                        Vector3::zeros()
                    },
                    position,
                )
            }
            None => {
                let r2 = self.axes[1].rot(a2.s, a2.c);
                let r3 = self.axes[2].rot(a3.s, a3.c);
                self.arm(
                    r3.tr_mul(&r2.tr_mul(&sf.g)),
                    if position {
                        r3.tr_mul(&(r2.tr_mul(&(sf.d - t2)) - t3))
                    } else {
                        Vector3::zeros()
                    },
                    position,
                )
            }
        }
    }

    /// The rotation `r_g = R_d R_M^T` as [`shoulder_frame`](Self::shoulder_frame) takes it
    /// for this chain's [`arm_frame`](Self::arm_frame): `r_g B Ry(beta)` when the arm frame is
    /// folded into the [`WristBasis`] (a wrist basis and `h3 = +-h2`), else `r_g`.
    #[inline(always)]
    pub(crate) fn wrist_rotation(&self, r_g: &Matrix3<f64>) -> Matrix3<f64> {
        match (&self.wrist_basis, self.h23) {
            (Some(wb), Some(_)) => r_g * wb.b_beta,
            _ => *r_g,
        }
    }

    /// Whether the wrist has a [`WristBasis`] in which axis 6 is axis 4 exactly at the zero
    /// configuration (`beta` is exactly 0: `sin beta = 0`, `cos beta = 1`, as on the
    /// Mover6). Then the flipped wrist `(q4 + pi, -gamma, q6 + pi)` gives the same check as
    /// `(q4, gamma, q6)` bit for bit: every entry of `Rx(q4) Ry(gamma) Rx(q6)` in
    /// [`wrist_errors`](Self::wrist_errors) is a product of an even number of the flipped
    /// sines and cosines (`(-a)(-b) = ab` exactly in floating point).
    pub(crate) fn wrist_beta_is_zero(&self) -> bool {
        self.wrist_basis
            .as_ref()
            .is_some_and(|wb| wb.sb == 0.0 && wb.cb == 1.0)
    }

    /// Whether the wrist is solved and checked in a [`WristBasis`].
    #[cfg(test)]
    pub(crate) fn has_wrist_basis(&self) -> bool {
        self.wrist_basis.is_some()
    }

    /// Forgets the [`WristBasis`]: the general wrist, for tests comparing the two.
    #[cfg(test)]
    pub(crate) fn drop_wrist_basis(&mut self) {
        self.wrist_basis = None;
    }

    /// The arm frame `(rw, p_d)` with what the check compares in the [`WristBasis`].
    #[inline(always)]
    fn arm(&self, rw: Matrix3<f64>, p_d: Vector3<f64>, position: bool) -> ArmFrame {
        let (g, pw) = match &self.wrist_basis {
            Some(wb) => (
                Some(wb.bt * (rw * wb.b_beta)),
                if position {
                    wb.bt * (p_d - wb.w)
                } else {
                    Vector3::zeros()
                },
            ),
            None => (None, Vector3::zeros()),
        };
        ArmFrame { rw, p_d, g, pw }
    }

    /// Records the wrist centre `w` when axes 4 to 6 pass through it within `tol`, and the
    /// [`WristBasis`] when `h5` is also perpendicular to `h4` and `h6` to 1e-15.
    pub(crate) fn set_wrist_point(&mut self, w: Vector3<f64>, tol: f64) {
        let on_axes = (3..6).all(|k| line_distance(&w, &self.o[k], &self.h[k]) <= tol);
        self.wrist_point = on_axes.then(|| (w, self.m.translation.vector - w));
        let (h4, h5, h6) = (self.h[3], self.h[4], self.h[5]);
        let square = h4.dot(&h5).abs() <= 1e-15 && h5.dot(&h6).abs() <= 1e-15;
        self.wrist_basis = match self.wrist_point {
            Some((w, m_w)) if square => {
                let n = h4.cross(&h5);
                let b = Matrix3::from_columns(&[h4, h5, n]);
                // h6 = cos(beta) h4 - sin(beta) n.
                let (sb, cb) = (-n.dot(&h6), h4.dot(&h6));
                let r = sb.hypot(cb);
                let (sb, cb) = (sb / r, cb / r);
                let ry = Matrix3::new(cb, 0.0, sb, 0.0, 1.0, 0.0, -sb, 0.0, cb);
                let (h2, h3, o3) = (self.h[1], self.h[2], self.o[2]);
                let c = h2 * (h2.transpose() * b);
                let bt = b.transpose();
                Some(WristBasis {
                    bt,
                    b_beta: b * ry,
                    m: ry.tr_mul(&(b.tr_mul(&m_w))),
                    w,
                    sb,
                    cb,
                    r2b: [b - c, h2.cross_matrix() * b, c],
                    u3: bt * (o3 - h3 * h3.dot(&o3)),
                    v3: bt * h3.cross(&o3),
                    k3: bt * (h3 * h3.dot(&o3) - o3 + w),
                })
            }
            _ => None,
        };
    }

    pub(crate) fn joint_name<'m>(&self, model: &'m Model, k: usize) -> &'m str {
        model.joint_name(self.frames[k]).unwrap_or("?")
    }

    /// `E1(q1)`, from the angle's sine and cosine.
    #[inline(always)]
    pub(crate) fn first(&self, a: Angle) -> Prefix {
        Prefix {
            p: self.o_perp[0] * (1.0 - a.c) - self.h_x_o[0] * a.s,
            r: self.axes[0].rot(a.s, a.c),
        }
    }

    /// `pre * Ek(qk)` for `k = 1, 2` (counted from 0): `Ek x = Rk (x - ok) + ok`.
    #[inline(always)]
    pub(crate) fn push(&self, pre: &Prefix, k: usize, a: Angle) -> Prefix {
        let t = self.o_perp[k] * (1.0 - a.c) - self.h_x_o[k] * a.s;
        Prefix {
            p: pre.p + pre.r * t,
            r: pre.r * self.axes[k].rot(a.s, a.c),
        }
    }

    /// The wrist's part `E4(q4) E5(q5) E6(q6) M` as `(R4 R5 R6, E4 E5 E6 m_t)`: the body's pose
    /// is `pre * (R4 R5 R6 R_M, x)`.
    #[inline(always)]
    pub(crate) fn wrist_part(
        &self,
        a4: Angle,
        a5: Angle,
        a6: Angle,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let r4 = self.axes[3].rot(a4.s, a4.c);
        let r5 = self.axes[4].rot(a5.s, a5.c);
        let r6 = self.axes[5].rot(a6.s, a6.c);
        let r456 = r4 * (r5 * r6);
        let x = match &self.wrist_point {
            Some((w, m_w)) => w + r456 * m_w,
            // E4 E5 E6 m_t = o4 + R4 (o5 - o4 + R5 (o6 - o5 + R6 (m_t - o6))).
            None => self.o[3] + r4 * (self.o5_o4 + r5 * (self.o6_o5 + r6 * self.m_o6)),
        };
        (r456, x)
    }

    /// [`wrist_part`](Self::wrist_part) compared with `rw`: `(|R4 R5 R6 - rw|_F^2, x)`. The
    /// first two columns of `R4 R5 R6` are those of `R6` turned by `R5` then `R4` (Rodrigues,
    /// on vectors), the third their cross product (a rotation's third column; equal to the
    /// product's to rounding).
    #[inline(always)]
    pub(crate) fn wrist_part_against(
        &self,
        a4: Angle,
        a5: Angle,
        a6: Angle,
        rw: &Matrix3<f64>,
    ) -> (f64, Vector3<f64>) {
        let Some((w, m_w)) = &self.wrist_point else {
            let (r456, x) = self.wrist_part(a4, a5, a6);
            return ((r456 - rw).norm_squared(), x);
        };
        let r6 = self.axes[5].rot(a6.s, a6.c);
        let turn = |v: Vector3<f64>| {
            let v = rotate(&self.h[4], a5.s, a5.c, &v);
            rotate(&self.h[3], a4.s, a4.c, &v)
        };
        let c1 = turn(r6.column(0).into());
        let c2 = turn(r6.column(1).into());
        let c3 = c1.cross(&c2);
        let f2 = (c1 - rw.column(0)).norm_squared()
            + (c2 - rw.column(1)).norm_squared()
            + (c3 - rw.column(2)).norm_squared();
        (f2, w + c1 * m_w.x + c2 * m_w.y + c3 * m_w.z)
    }

    /// The check of the wrist against an arm frame: `(|R4 R5 R6 - rw|_F^2, |p_d - x|^2)`
    /// with `x = E4 E5 E6 m_t`, through the [`WristBasis`] when there is one (the arm frame
    /// must then have been made with the position), else through
    /// [`wrist_part_against`](Self::wrist_part_against).
    #[inline(always)]
    pub(crate) fn wrist_errors(
        &self,
        arm: &ArmFrame,
        a4: Angle,
        a5: Angle,
        a6: Angle,
    ) -> (f64, f64) {
        let (Some(wb), Some(g)) = (&self.wrist_basis, &arm.g) else {
            let (f2, x) = self.wrist_part_against(a4, a5, a6, &arm.rw);
            return (f2, (arm.p_d - x).norm_squared());
        };
        // L = Rx(a) Ry(g) Rx(b), g = q5 + beta.
        let (sa, ca, sb, cb) = (a4.s, a4.c, a6.s, a6.c);
        let sg = a5.s * wb.cb + a5.c * wb.sb;
        let cg = a5.c * wb.cb - a5.s * wb.sb;
        let (cg_sb, cg_cb) = (cg * sb, cg * cb);
        let l = Matrix3::new(
            cg,
            sg * sb,
            sg * cb,
            sa * sg,
            ca * cb - sa * cg_sb,
            -ca * sb - sa * cg_cb,
            -ca * sg,
            sa * cb + ca * cg_sb,
            ca * cg_cb - sa * sb,
        );
        ((l - g).norm_squared(), (arm.pw - l * wb.m).norm_squared())
    }

    /// The body's pose `pre * E4(q4) E5(q5) E6(q6) M` from the prefix of joints 1 to 3, as
    /// `(R, p)`.
    #[inline(always)]
    pub(crate) fn finish(
        &self,
        pre: &Prefix,
        a4: Angle,
        a5: Angle,
        a6: Angle,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let (r456, x) = self.wrist_part(a4, a5, a6);
        (pre.r * (r456 * self.rm), pre.p + pre.r * x)
    }

    /// Where axes `a` and `b` (0-based) meet, or come closest: the midpoint of their closest
    /// points (the axes must not be parallel).
    pub(crate) fn meeting_point(&self, a: usize, b: usize) -> Vector3<f64> {
        let (pa, pb) = closest_points(&self.o[a], &self.h[a], &self.o[b], &self.h[b]);
        (pa + pb) * 0.5
    }

    /// The pose of [`fk`](Self::fk) at joint values `q`.
    pub(crate) fn pose(&self, q: &[f64; 6]) -> Pose {
        let (r, p) = self.fk(&q.map(Angle::of));
        Pose::from_parts(p.into(), nalgebra::Rotation3::from_matrix_unchecked(r))
    }

    /// Forward kinematics of the chain alone, `E1 ... E6 M`, from each joint's sine and
    /// cosine: the same steps the solver's check takes.
    pub(crate) fn fk(&self, a: &[Angle; 6]) -> (Matrix3<f64>, Vector3<f64>) {
        let p1 = self.first(a[0]);
        let p2 = self.push(&p1, 1, a[1]);
        let p3 = self.push(&p2, 2, a[2]);
        self.finish(&p3, a[3], a[4], a[5])
    }
}

/// The closest points of two non-parallel lines `p + s u` and `q + t v`.
pub(crate) fn closest_points(
    p: &Vector3<f64>,
    u: &Vector3<f64>,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let w0 = p - q;
    let (a, b, c) = (u.dot(u), u.dot(v), v.dot(v));
    let (d, e) = (u.dot(&w0), v.dot(&w0));
    let den = a * c - b * b;
    let s = (b * e - c * d) / den;
    let t = (a * e - b * d) / den;
    (p + u * s, q + v * t)
}

/// Distance from point `x` to the line through `p` along the unit `u`.
pub(crate) fn line_distance(x: &Vector3<f64>, p: &Vector3<f64>, u: &Vector3<f64>) -> f64 {
    let d = x - p;
    (d - u * u.dot(&d)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arm frame with `R2 R3 = R(h2, q2 + s3 q3)` (the Mover6's axes 2 and 3 are exactly
    /// parallel) equals the general product, and both equal the definition
    /// `R123^T R_d R_M^T`, `R123^T (p_d - p123)` from the forward prefix `E1 E2 E3`.
    #[test]
    fn arm_frame_is_the_target_seen_from_joint_3() {
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let body = model.frame("link6").unwrap();
        let chain = Chain::extract(&model, body).unwrap();
        assert!(chain.h23.is_some());
        let general = Chain {
            h23: None,
            ..chain.clone()
        };
        let r_g = *crate::spatial::pose_from_xyz_rpy([0.0; 3], [0.3, -0.4, 1.1])
            .rotation
            .matrix();
        let p_d = Vector3::new(0.2, -0.1, 0.35);
        for i in 0..100 {
            let t = -3.0 + 0.06 * i as f64;
            let a = [Angle::of(t), Angle::of(0.7 * t + 0.2), Angle::of(-1.3 * t)];
            let p3 = chain.push(&chain.push(&chain.first(a[0]), 1, a[1]), 2, a[2]);
            let want_r = p3.r.tr_mul(&r_g);
            let want_p = p3.r.tr_mul(&(p_d - p3.p));
            for c in [&chain, &general] {
                let f = c.arm_frame(&c.shoulder_frame(a[0], &r_g, &p_d, true), a[1], a[2], true);
                assert!((f.rw - want_r).norm() < 1e-14, "{t}");
                assert!((f.p_d - want_p).norm() < 1e-14, "{t}");
            }
        }
    }

    /// The Mover6's chain to `link6` with its wrist centre set (the midpoint of the closest
    /// points of axes 4 and 5), and that centre.
    fn mover6_chain_with_wrist_point() -> (Chain, Vector3<f64>) {
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let body = model.frame("link6").unwrap();
        let mut chain = Chain::extract(&model, body).unwrap();
        let centre = chain.meeting_point(3, 4);
        chain.set_wrist_point(centre, 1e-12);
        (chain, centre)
    }

    /// The check's column-by-column comparison equals the comparison with the full product,
    /// through the wrist centre or not.
    #[test]
    fn wrist_comparison_equals_the_full_product() {
        let (chain, _) = mover6_chain_with_wrist_point();
        let general = Chain {
            wrist_point: None,
            ..chain.clone()
        };
        let rw = *crate::spatial::pose_from_xyz_rpy([0.0; 3], [0.3, -0.4, 1.1])
            .rotation
            .matrix();
        for i in 0..100 {
            let t = -3.0 + 0.06 * i as f64;
            let a = [Angle::of(t), Angle::of(0.7 * t + 0.2), Angle::of(-1.3 * t)];
            let (r456, x) = general.wrist_part(a[0], a[1], a[2]);
            let want = (r456 - rw).norm_squared();
            for c in [&chain, &general] {
                let (f2, y) = c.wrist_part_against(a[0], a[1], a[2], &rw);
                assert!((f2 - want).abs() < 1e-14 && (y - x).norm() < 1e-15, "{t}");
            }
        }
    }

    /// The check in the wrist's basis equals the comparison with the general product
    /// `E4 E5 E6 M` through each joint's own origin, at arbitrary angles and an arbitrary
    /// arm frame (errors of order 1); a wrist whose axis 5 is not perpendicular gets none.
    #[test]
    fn wrist_basis_errors_equal_the_general_product() {
        let (chain, _) = mover6_chain_with_wrist_point();
        assert!(chain.wrist_basis.is_some());
        let general = Chain {
            wrist_point: None,
            wrist_basis: None,
            ..chain.clone()
        };
        let r_g = *crate::spatial::pose_from_xyz_rpy([0.0; 3], [0.3, -0.4, 1.1])
            .rotation
            .matrix();
        let p_d = Vector3::new(0.2, -0.1, 0.35);
        for i in 0..100 {
            let t = -3.0 + 0.06 * i as f64;
            let a: [Angle; 6] =
                std::array::from_fn(|k| Angle::of(t * (0.5 + 0.3 * k as f64) + 0.1));
            // The general chain's arm frame (`rw`, `p_d`), and the basis chain's, folded.
            let sf = general.shoulder_frame(a[0], &r_g, &p_d, true);
            let garm = general.arm_frame(&sf, a[1], a[2], true);
            let sf = chain.shoulder_frame(a[0], &chain.wrist_rotation(&r_g), &p_d, true);
            let arm = chain.arm_frame(&sf, a[1], a[2], true);
            let (r456, x) = general.wrist_part(a[3], a[4], a[5]);
            let want = (
                (r456 - garm.rw).norm_squared(),
                (garm.p_d - x).norm_squared(),
            );
            let got = chain.wrist_errors(&arm, a[3], a[4], a[5]);
            assert!(
                want.0 > 1e-3 && want.1 > 1e-6,
                "{t}: not a meaningful comparison"
            );
            assert!((got.0 - want.0).abs() < 1e-13, "{t}: {got:?} {want:?}");
            assert!((got.1 - want.1).abs() < 1e-15, "{t}: {got:?} {want:?}");
            assert_eq!(general.wrist_errors(&garm, a[3], a[4], a[5]), want);
        }
        // Axis 5 tilted by 1e-9 from perpendicular to axis 4: no basis.
        let mut tilted = chain.clone();
        tilted.h[4] = (tilted.h[4] + tilted.h[3] * 1e-9).normalize();
        tilted.set_wrist_point(chain.wrist_point.unwrap().0, 1.0);
        assert!(tilted.wrist_point.is_some() && tilted.wrist_basis.is_none());
    }

    /// The wrist's part through the wrist centre equals the general product through each
    /// joint's own origin.
    #[test]
    fn wrist_point_shortcut_equals_the_general_product() {
        let (mut chain, centre) = mover6_chain_with_wrist_point();
        assert!(chain.wrist_point.is_some());
        let general = Chain {
            wrist_point: None,
            ..chain.clone()
        };
        for i in 0..100 {
            let t = -3.0 + 0.06 * i as f64;
            let a = [Angle::of(t), Angle::of(0.7 * t + 0.2), Angle::of(-1.3 * t)];
            let (r1, x1) = chain.wrist_part(a[0], a[1], a[2]);
            let (r2, x2) = general.wrist_part(a[0], a[1], a[2]);
            assert!((r1 - r2).norm() < 1e-15 && (x1 - x2).norm() < 1e-15, "{t}");
        }
        // A point off the axes is not taken.
        chain.set_wrist_point(centre + Vector3::new(0.0, 0.0, 1e-6), 1e-12);
        assert!(chain.wrist_point.is_none());
    }
}
