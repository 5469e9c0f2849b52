//! The position subproblems: the wrist centre gives joints 1 to 3, for each arrangement.

use super::solution::*;
use super::solver::*;
use super::subproblems::{rotate, sp1, sp4_coefficients, Angle, Harmonic, Roots};
use super::tolerances::*;
use nalgebra::Vector3;

impl AnalyticSolver {
    /// Axes 1 and 2 meet at `c`: `|E3 w - c| = |w_d - c|` gives `q3`; then
    /// `R(h2, q2) x = R(h1, -q1) y = z` with `x = E3 w - c`, `y = w_d - c`, where `z` has
    /// `h1 . z = h1 . y`, `h2 . z = h2 . x`, `|z| = |x|`: `z = alpha h1 + beta h2 + gamma h1 x h2`
    /// with two signs of `gamma` (shoulder).
    #[inline(always)]
    pub(super) fn two_intersecting(&self, ctx: &Ctx, out: &mut Solutions) {
        let h = &self.chain.h;
        let tol = GEOM_TOL * self.scale;
        let y = ctx.w_d - self.c12;
        let (a, b) = (self.a_perp, self.b_perp);
        let e = (y.norm_squared() - self.ab2) * 0.5 - self.elbow_c0;
        let Some((q3s, nq3, sing)) = self.elbow_roots(e, tol, Singularities::default()) else {
            return;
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
                    .shoulder_frame(a1, &ctx.r_w, &ctx.p_d, ctx.verify);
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

    /// The shoulder's roots `q1` (at most two) and its singularities: axes 2 to 4 (or 2 and
    /// 3) keep the component along `h2` of `p = x_d - o1`, the target of the point they carry
    /// seen from joint 1's origin, so `h2 . R(h1, theta) p = d1` with `theta = -q1`
    /// (subproblem 4). `None` when no `q1` reaches.
    #[inline(always)]
    pub(super) fn shoulder_roots(
        &self,
        ctx: &Ctx,
        p: &Vector3<f64>,
        tol: f64,
    ) -> Option<([Angle; 2], usize, Singularities)> {
        let h = &self.chain.h;
        let (a, b, e) = sp4_coefficients(&h[1], &h[0], p, self.d1);
        let mut sing = Singularities::default();
        let (q1s, n) = match self.roots(&Harmonic::new(a, b), e, tol) {
            Roots::None => return None,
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
        Some((q1s, n, sing))
    }

    /// The elbow's roots (at most two) of `self.elbow` for `e`, with the singularities `sing`
    /// of the shoulder and the elbow stretched at a double root; `None` when no elbow
    /// reaches (or every angle does, which no solved arm allows).
    #[inline(always)]
    pub(super) fn elbow_roots(
        &self,
        e: f64,
        tol: f64,
        mut sing: Singularities,
    ) -> Option<([Angle; 2], usize, Singularities)> {
        let (roots, n) = match self.roots(&self.elbow, e, tol * tol) {
            Roots::None | Roots::Any => return None,
            Roots::One(x) => {
                sing.elbow_stretched = true;
                ([x, x], 1)
            }
            Roots::Two(x, y) => ([x, y], 2),
        };
        Some((roots, n, sing))
    }

    /// Axes 2 and 3 parallel.
    #[inline(always)]
    pub(super) fn two_parallel(&self, ctx: &Ctx, out: &mut Solutions) {
        let (h, o) = (&self.chain.h, &self.chain.o);
        let tol = GEOM_TOL * self.scale;
        let w_d = ctx.w_d;

        let p = w_d - o[0];
        let Some((q1s, nq1, sing)) = self.shoulder_roots(ctx, &p, tol) else {
            return;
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
            let Some((phis, nphi, sing1)) = self.elbow_roots((t2 - self.ab2) * 0.5, tol, sing)
            else {
                continue;
            };
            let sf = self
                .chain
                .shoulder_frame(a1, &ctx.r_w, &ctx.p_d, ctx.verify);
            let f1 = self.fit(ctx, 0, a1.q);
            // The arm's plane seen from the base: its "up" is the base's z turned back by
            // joint 1, `R1^T z`, the third row of R1.
            let up_arm = sf.e1.r.row(2).transpose();
            let mut first: Option<Elbow> = None;
            for &phi in phis.iter().take(nphi) {
                let pp = ab + bb * phi.c + hxb * phi.s;
                let a2 = sp1(&h2, &pp, &t);
                let a3 = phi.times_sign(self.s3);
                let arm = self.chain.arm_frame(&sf, a2, a3, ctx.verify);
                // The two elbow roots are mirror images across the shoulder-to-wrist line:
                // the second has the other name.
                let elbow = match first {
                    None => elbow_label(&h2, a2, ab, &t, t2, &up_arm, tol),
                    Some(Elbow::Up) => Elbow::Down,
                    Some(Elbow::Down) => Elbow::Up,
                };
                first = Some(elbow);
                let f = [f1, self.fit(ctx, 1, a2.q), self.fit(ctx, 2, a3.q)];
                self.wrist(ctx, out, &arm, f, shoulder, elbow, sing1);
            }
        }
    }
}

/// The elbow's name: the elbow point against the shoulder-to-wrist line (for the
/// three-parallel family: to axis 4's origin), both in the arm plane (perpendicular to axis
/// 2), where the two elbow roots are mirror images across that line. Turned back by joint 1
/// the line is `t` (`t2 = |t|^2`) and the elbow `de = R2 a_perp`; up is the side of `up_arm`
/// (the base's z seen from the arm plane), or by the turn from `t` to `de` about `h2` when
/// the line is vertical to within `tol`.
#[inline(always)]
pub(super) fn elbow_label(
    h2: &Vector3<f64>,
    a2: Angle,
    a_perp: &Vector3<f64>,
    t: &Vector3<f64>,
    t2: f64,
    up_arm: &Vector3<f64>,
    tol: f64,
) -> Elbow {
    let de = rotate(h2, a2.s, a2.c, a_perp);
    let nrm = de - t * (t.dot(&de) / t2.max(f64::MIN_POSITIVE));
    let nz = up_arm.dot(&nrm);
    let up = if nz.abs() > tol {
        nz > 0.0
    } else {
        h2.dot(&t.cross(&de)) >= 0.0
    };
    if up {
        Elbow::Up
    } else {
        Elbow::Down
    }
}
