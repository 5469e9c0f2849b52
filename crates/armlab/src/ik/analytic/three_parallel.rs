//! The three-parallel family ([`Arrangement::ThreeParallel`](super::Arrangement)): axes 2, 3
//! and 4 parallel, no spherical wrist (the UR3, UR5, UR10 and their e-series).
//!
//! With `T(q) = E1 ... E6 M` and `T_d` the target:
//!
//! 1. *Shoulder* (`q1`, two roots). The point `b` where axes 5 and 6 meet is fixed by joints
//!    5 and 6, so `E1 E2 E3 E4 b = b_d = T_d M^-1 b`. Joints 2 to 4 turn about parallel
//!    axes, which keep every point's component along `h2`:
//!    `h2 . R(h1, -q1) (b_d - o1) = h2 . (b - o1)`, subproblem 4, as for the spherical
//!    arms' wrist centre.
//! 2. *Wrist* (`q5`, two roots). The orientation left after joint 1 is
//!    `G = R1^T R_d R_M^T = R234 R5 R6`, and `R234` (a rotation about `h2`) keeps the
//!    angle to `h2`: `G h6 = R234 R5 h6` makes the angle `gamma = q5 + beta5` with `h2`
//!    (`h5` perpendicular to `h2` and `h6`), so `gamma = +-atan2(|G h6 x h2|, h2 . G h6)`.
//! 3. `q6`: `R6^T R5^T h2 = G^T h2` (subproblem 1 about `h6`), then `q2 + s3 q3 + s4 q4`,
//!    the angle of `R234 = G R6^T R5^T` about `h2` (subproblem 1 on `h5`).
//! 4. *Elbow* (`q3`, two roots). Joint 4 fixes its own origin `o4`, so
//!    `E2 E3 o4 = E1^-1 T_d M^-1 E6^-1 E5^-1 o4`: the planar two-link problem of joints 2
//!    and 3 (the distance from axis 2 gives `q3`, then subproblem 1 gives `q2`), and `q4`
//!    by difference.
//!
//! At `gamma = 0` or `pi` (axis 6 parallel to axes 2 to 4; `q5 = 0` or `pi` on the UR) only
//! `q2 + s3 q3 + s4 q4 +- q6` is fixed by the orientation: a continuum, whose representative
//! keeps `q6` of the reference (then `q2`, `q3`, `q4` follow from the position). The
//! solutions are flagged [`Singularities::wrist_aligned`]; no angle there is NaN (every
//! angle comes from `atan2` of finite values, `0` when both vanish).

use super::position::elbow_label;
use super::solution::*;
use super::solver::*;
use super::subproblems::{rotate, sp1, Angle};
use super::tolerances::*;

impl AnalyticSolver {
    /// Every solution of the three-parallel family (see the module's documentation), each
    /// checked and added by [`emit`](Self::emit): up to 2 shoulders x 2 wrists x 2 elbows.
    #[inline(always)]
    pub(super) fn three_parallel(&self, ctx: &Ctx, out: &mut Solutions) {
        let (h, o) = (&self.chain.h, &self.chain.o);
        let tol = GEOM_TOL * self.scale;
        // Shoulder: p = b_d - o1, b the point where axes 5 and 6 meet.
        let p = ctx.w_d - o[0];
        let Some((q1s, nq1, sing)) = self.shoulder_roots(ctx, &p, tol) else {
            return;
        };
        let h2 = h[1];
        let (ab, bb, hxb) = (&self.a_perp, &self.b_perp, &self.hxb);
        let m_t = self.chain.m.translation.vector;
        // o4 - o5 and o5 - o6, for E6^-1 E5^-1 o4.
        let (o45, o56) = (o[3] - o[4], o[4] - o[5]);
        let r_g = self.r_g(ctx);
        for &a1 in q1s.iter().take(nq1) {
            let v = o[0] + rotate(&h[0], -a1.s, a1.c, &p);
            let shoulder = if self.front.dot(&(v - o[0])) >= 0.0 {
                Shoulder::Front
            } else {
                Shoulder::Back
            };
            let sf = self.chain.shoulder_frame(a1, &r_g, &ctx.p_d, true);
            let g = &sf.g;
            let f1 = self.fit(ctx, 0, a1.q);
            let up_arm = sf.e1.r.row(2).transpose();
            // Wrist: the angle gamma = q5 + beta5 between h2 and G h6.
            let u = g * h[5];
            let ch = h2.dot(&u);
            let sn = (u - h2 * ch).norm();
            let aligned = sn < WRIST_ALIGNED_TOL;
            let gamma = Angle::from_sc(sn, ch);
            let y = g.tr_mul(&h2);
            let mut sing1 = sing;
            sing1.wrist_aligned = aligned;
            let nw = if aligned { 1 } else { 2 };
            for iw in 0..nw {
                let (gm, wrist) = if iw == 0 {
                    (gamma, Wrist::NotFlipped)
                } else {
                    (gamma.neg(), Wrist::Flipped)
                };
                let a5 = gm.minus(self.beta5);
                // q6: R6 (G^T h2) = R5^T h2.
                let a6 = if aligned {
                    Angle::of_singular(ctx.qfit[5])
                } else {
                    sp1_projected(&h[5], &y, &rotate(&h[4], -a5.s, a5.c, &h2))
                };
                // phi = q2 + s3 q3 + s4 q4: R234 h5 = G R6^T h5.
                let z = g * rotate(&h[5], -a6.s, a6.c, &h[4]);
                let phi = sp1(&h2, &h[4], &z);
                // Where joints 2 and 3 must carry o4, seen from joint 1:
                // G (E6^-1 E5^-1 o4 - m_t) + R1^T (p_d - p1).
                let back = o[5]
                    + rotate(
                        &h[5],
                        -a6.s,
                        a6.c,
                        &(rotate(&h[4], -a5.s, a5.c, &o45) + o56),
                    );
                let t4 = g * (back - m_t) + sf.d;
                let t = {
                    let d = t4 - o[1];
                    d - h2 * h2.dot(&d)
                };
                let t2 = t.norm_squared();
                let Some((phis, nphi, sing2)) = self.elbow_roots((t2 - self.ab2) * 0.5, tol, sing1)
                else {
                    continue;
                };
                for &p3 in phis.iter().take(nphi) {
                    let pp = ab + bb * p3.c + hxb * p3.s;
                    let a2 = sp1(&h2, &pp, &t);
                    let a3 = p3.times_sign(self.s3);
                    let p4 = phi.minus(a2).minus(p3);
                    let a4 = p4.times_sign(self.s4);
                    let arm = self.chain.arm_frame(&sf, a2, a3, ctx.verify);
                    // As for the spherical arms, against the line from axis 2 to axis 4's
                    // origin.
                    let elbow = elbow_label(&h2, a2, ab, &t, t2, &up_arm, tol);
                    let f = [f1, self.fit(ctx, 1, a2.q), self.fit(ctx, 2, a3.q)];
                    let branch = Branch {
                        shoulder,
                        elbow,
                        wrist,
                        search: None,
                    };
                    self.emit(ctx, out, &arm, f, [a4, a5, a6], branch, sing2);
                }
            }
        }
    }
}

/// Subproblem 1 ([`sp1`]) with `p` and `q` first projected onto the plane perpendicular to
/// `k`: `atan2(k . (p' x q'), p' . q')`. Near the wrist singularity `p` and `q` lie almost
/// along `k` (their perpendicular parts are of the size of `sin(gamma)`), where `sp1`'s
/// `p . q - (k . p)(k . q)` loses its digits to cancellation (a relative error of
/// `1e-16 / sin(gamma)^2`); the projections keep it at `1e-16 / sin(gamma)`.
#[inline(always)]
fn sp1_projected(
    k: &nalgebra::Vector3<f64>,
    p: &nalgebra::Vector3<f64>,
    q: &nalgebra::Vector3<f64>,
) -> Angle {
    let pp = p - k * k.dot(p);
    let qp = q - k * k.dot(q);
    Angle::from_sc(k.dot(&pp.cross(&qp)), pp.dot(&qp))
}
