//! The wrist (joints 4 to 6) for one arm solution, and each solution's check by forward
//! kinematics and fit to the limits.

use super::angles::*;
use super::atan::atan2;
use super::chain::ArmFrame;
use super::solution::*;
use super::solver::*;
use super::subproblems::{rotate, Angle};
use super::tolerances::*;

impl AnalyticSolver {
    /// The wrist for one arm solution (the target seen from its joint 3, `arm`): up to 2
    /// solutions added to `out`.
    ///
    /// `R4 R5 R6 = rw = R123^T R_d R_M^T`; `u = rw h6 = R4 R(h5, gamma) h4` with
    /// `gamma = q5 + beta` gives `gamma` up to sign and `q4`, then `R6 h5 = R5^T R4^T rw h5`
    /// gives `q6`. The flipped solution is `(q4 + pi, -gamma - beta, q6 + pi)`: with `h5`
    /// perpendicular to `h4` and `h6 = R(h5, beta) h4`,
    /// `R(h4, pi) R(h5, x) R(h4, pi) = R(h5, -x)` and `R(h6, pi) = R(h5, beta) R(h4, pi)
    /// R(h5, -beta)` turn one product into the other. Each is checked on its own, except
    /// where `beta` is exactly 0 (the Mover6): there the flipped wrist's check is the same
    /// products of sign-flipped sines and cosines, equal bit for bit, and is taken from the
    /// first (`flip_shares_check`; test `the_flipped_wrist_check_is_the_same_computation`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn wrist(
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
                let sn2 = g.m21 * g.m21 + g.m31 * g.m31;
                let sn = sn2.sqrt();
                let aligned = sn < WRIST_ALIGNED_TOL;
                // The first column `(m11, m21, m31)` is a unit vector to rounding: its squared
                // length `r2` is 1 within about 1e-15, and then `1 / sqrt(r2) = 3/2 - r2/2`
                // and `sqrt(r2) = (1 + r2)/2`, each to `(r2 - 1)^2`, below 1e-29: gamma's
                // sine and cosine, and `rg`, without a square root or a division on the way
                // to q6 and the check.
                let r2 = sn2 + g.m11 * g.m11;
                let (gamma, rg) = if (r2 - 1.0).abs() < 1e-9 {
                    let k = 1.5 - 0.5 * r2;
                    let gamma = Angle {
                        q: atan2(sn, g.m11),
                        s: sn * k,
                        c: g.m11 * k,
                    };
                    (gamma, 0.5 * (1.0 + r2))
                } else {
                    (Angle::from_sc(sn, g.m11), r2.sqrt())
                };
                let (v0, v1, v2) = (g.m12, g.m22, g.m32);
                if aligned {
                    let a4 = Angle::of_singular(ctx.qfit[3]);
                    let w1 = a4.c * v1 + a4.s * v2;
                    let w2 = a4.c * v2 - a4.s * v1;
                    let a6 = Angle::from_sc(gamma.s * v0 + gamma.c * w2, w1);
                    (a4, gamma, a6, aligned)
                } else {
                    // The same `atan2` with both arguments scaled by `sn rg > 0`
                    // (`rg = |(sn, m11)|`): `(cos q4, sin q4) = (-m31, m21) / sn` and
                    // `(sin gamma, cos gamma) = (sn, m11) / rg`, so `q6` waits on no
                    // square root or division of `q4`'s or `gamma`'s.
                    let w1 = g.m21 * v2 - g.m31 * v1;
                    let w2 = -g.m31 * v2 - g.m21 * v1;
                    let a6 = Angle::from_sc(sn2 * v0 + g.m11 * w2, rg * w1);
                    (Angle::from_sc(g.m21, -g.m31), gamma, a6, aligned)
                }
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
        let (a4, a6) = if aligned {
            self.continuum_member(ctx, a4, a6, gamma.c > 0.0)
        } else {
            (a4, a6)
        };
        let a5 = gamma.minus(self.beta);
        let mut branch = Branch {
            shoulder,
            elbow,
            wrist: Wrist::NotFlipped,
            search: None,
        };
        let f = [f1, f2, f3];
        let errors = self.verified_errors(ctx, arm, [a4, a5, a6]);
        if let Some(e) = errors {
            self.push(ctx, out, f, [a4, a5, a6], branch, sing2, e);
        }
        if !aligned {
            branch.wrist = Wrist::Flipped;
            let wf = [a4.plus_pi(), gamma.neg().minus(self.beta), a6.plus_pi()];
            // With beta exactly 0 the flipped wrist's check would repeat the same products
            // on sign-flipped sines and cosines, to the same bits (`flip_shares_check`).
            let errors = if self.flip_shares_check && arm.wrist_target().is_some() {
                errors
            } else {
                self.verified_errors(ctx, arm, wf)
            };
            if let Some(e) = errors {
                self.push(ctx, out, f, wf, branch, sing2, e);
            }
        }
    }

    /// At an aligned wrist only `q4 + q6` (`sum`, axes 4 and 6 turning the same way) or
    /// `q4 - q6` (turning opposite ways) is fixed: `(a4, a6)` is one member of that continuum.
    /// This returns the member nearest the reference `(r4, r6)` with both joints within their
    /// limits when one exists, else `(a4, a6)`.
    ///
    /// With `q6 = s (c - q4)` (`s = +1` for the sum, `-1` for the difference, `c` the invariant
    /// up to `2 pi k`), `(q4 - r4)^2 + (q6 - r6)^2` is least at `q4* = (r4 + c - s r6) / 2`, and
    /// the limits of both joints leave an interval of `q4` for each `k`: `q4*` clamped into it
    /// is the nearest member for that `k`, and the nearest over `k` (the representatives of `c`
    /// within two turns of `r4 + s r6`) is the answer.
    fn continuum_member(&self, ctx: &Ctx, a4: Angle, a6: Angle, sum: bool) -> (Angle, Angle) {
        let s = if sum { 1.0 } else { -1.0 };
        let (r4, r6) = (ctx.qfit[3], ctx.qfit[5]);
        let (lo4, hi4, lo6, hi6) = (self.lower[3], self.upper[3], self.lower[5], self.upper[5]);
        let c = a4.q + s * a6.q;
        let centre = r4 + s * r6;
        let c0 =
            c - std::f64::consts::TAU * round_small((c - centre) * (1.0 / std::f64::consts::TAU));
        let mut best: Option<(f64, f64, f64)> = None;
        for k in -2..=2 {
            let ck = c0 + std::f64::consts::TAU * f64::from(k);
            // q6 = s (ck - q4) within [lo6, hi6] bounds q4.
            let (a, b) = if sum {
                (ck - hi6, ck - lo6)
            } else {
                (ck + lo6, ck + hi6)
            };
            let (lo, hi) = (lo4.max(a), hi4.min(b));
            if lo > hi {
                continue;
            }
            let q4 = (0.5 * (r4 + ck - s * r6)).clamp(lo, hi);
            let q6 = s * (ck - q4);
            let d = (q4 - r4).powi(2) + (q6 - r6).powi(2);
            if best.is_none_or(|(bd, _, _)| d < bd) {
                best = Some((d, q4, q6));
            }
        }
        match best {
            Some((_, q4, q6)) => (Angle::of_singular(q4), Angle::of_singular(q6)),
            None => (a4, a6),
        }
    }

    /// The check of one solution by forward kinematics, `T = E1 E2 E3 * E4 E5 E6 M`, from the
    /// sines and cosines of its angles: `(position error, orientation error)` against the
    /// target. With `E1 E2 E3 = (R123, p123)` and the wrist's part `(R456 R_M, x)`,
    /// `|p_d - p123 - R123 x| = |R123^T (p_d - p123) - x|` and
    /// `|R_d - R123 R456 R_M|_F = |R123^T R_d R_M^T - R456|_F` (rotations keep lengths), so the
    /// comparison happens in the arm's frame ([`ArmFrame`], shared by the two wrists).
    #[inline(always)]
    pub(super) fn check(&self, arm: &ArmFrame, a4: Angle, a5: Angle, a6: Angle) -> (f64, f64) {
        let (f2, p2) = self.chain.wrist_errors(arm, a4, a5, a6);
        (p2.sqrt(), rotation_angle_from_frobenius(f2.sqrt()))
    }

    /// Joint `k`'s angle moved into its limits ([`fit_limits`]), with its squared distance
    /// from the reference.
    #[inline(always)]
    pub(super) fn fit(&self, ctx: &Ctx, k: usize, q: f64) -> Fit {
        // Limits holding a whole turn around the reference (the kit's +-3.1416 from 0): the
        // nearest equivalent, without the tests against them.
        let (v, inside) = if ctx.turn[k] {
            (nearest_turn(q, ctx.qfit[k]), true)
        } else {
            fit_limits(q, self.lower[k], self.upper[k], ctx.qfit[k])
        };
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
    pub(super) fn emit(
        &self,
        ctx: &Ctx,
        out: &mut Solutions,
        arm: &ArmFrame,
        f: [Fit; 3],
        angles: [Angle; 3],
        branch: Branch,
        singular: Singularities,
    ) {
        if let Some(errors) = self.verified_errors(ctx, arm, angles) {
            self.push(ctx, out, f, angles, branch, singular, errors);
        }
    }

    /// The check of one solution when the solve verifies on this chain: its
    /// `(position error, orientation error)` ([`check`](Self::check)), `None` when either
    /// exceeds [`VERIFY_TOLERANCE`] (or is NaN): the solution is dropped. `(NaN, NaN)` when
    /// not checked here (not verifying, or checked on the true chain after the correction,
    /// `refine_all`).
    #[inline(always)]
    fn verified_errors(
        &self,
        ctx: &Ctx,
        arm: &ArmFrame,
        [a4, a5, a6]: [Angle; 3],
    ) -> Option<(f64, f64)> {
        if ctx.verify && self.truth.is_none() {
            let (p, o) = self.check(arm, a4, a5, a6);
            (o <= VERIFY_TOLERANCE && p <= VERIFY_TOLERANCE).then_some((p, o))
        } else {
            Some((f64::NAN, f64::NAN))
        }
    }

    /// Adds one solution with its `errors` ([`verified_errors`](Self::verified_errors))
    /// unless `out` is full.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn push(
        &self,
        ctx: &Ctx,
        out: &mut Solutions,
        [f1, f2, f3]: [Fit; 3],
        [a4, a5, a6]: [Angle; 3],
        branch: Branch,
        singular: Singularities,
        errors: (f64, f64),
    ) {
        if out.len >= MAX_SOLUTIONS {
            return;
        }
        let (f4, f5, f6) = (
            self.fit(ctx, 3, a4.q),
            self.fit(ctx, 4, a5.q),
            self.fit(ctx, 5, a6.q),
        );
        let f = [f1, f2, f3, f4, f5, f6];
        out.items[out.len] = Solution::from_fits(&f, branch, singular, errors);
        out.len += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The check's errors are the true ones: at arbitrary angles and an arbitrary target (not
    /// a solution, so errors of order 1), they equal the errors of the model's own forward
    /// kinematics measured by `ik::pose_error`.
    #[test]
    pub(super) fn check_reports_the_true_pose_error() {
        use rand::{Rng, SeedableRng};
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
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
            let r_g = solver
                .chain
                .wrist_rotation(&(target.rotation.matrix() * solver.rm_t));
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

    /// With `beta` exactly 0 (the Mover6) the flipped wrist's check equals the unflipped
    /// one's bit for bit, at arbitrary angles and arm frames (errors of order 1), which is why
    /// the solve computes it once (`flip_shares_check`); a chain whose `beta` is not 0 checks
    /// each on its own.
    #[test]
    fn the_flipped_wrist_check_is_the_same_computation() {
        use rand::{Rng, SeedableRng};
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
        assert!(solver.flip_shares_check);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for _ in 0..2000 {
            let q: [f64; 6] = std::array::from_fn(|_| rng.random_range(-3.2..3.2));
            let a = q.map(Angle::of);
            let r_g = *crate::spatial::pose_from_xyz_rpy([0.0; 3], [q[1], q[0], q[2]])
                .rotation
                .matrix();
            let p_d = nalgebra::Vector3::new(q[3], q[4], q[5]) * 0.1;
            let sf =
                solver
                    .chain
                    .shoulder_frame(a[0], &solver.chain.wrist_rotation(&r_g), &p_d, true);
            let arm = solver.chain.arm_frame(&sf, a[1], a[2], true);
            let gamma = a[4];
            let a5 = gamma.minus(solver.beta);
            let a5f = gamma.neg().minus(solver.beta);
            let e = solver.check(&arm, a[3], a5, a[5]);
            let ef = solver.check(&arm, a[3].plus_pi(), a5f, a[5].plus_pi());
            assert!(e.0 > 1e-3 && e.1 > 1e-3, "not a meaningful comparison");
            assert_eq!(
                (e.0.to_bits(), e.1.to_bits()),
                (ef.0.to_bits(), ef.1.to_bits())
            );
        }
        // Axis 6 turned by 0.3 rad about axis 5 off axis 4 at zero, through the wrist centre:
        // beta is not 0, and both wrists are checked.
        let mut tree = crate::robots::mover6().unwrap();
        let mut j = tree.body("link6").unwrap().joint().clone();
        j.set_transforms(
            crate::spatial::pose_from_xyz_rpy([0.0; 3], [0.0, 0.3, 0.0]),
            crate::spatial::Pose::identity(),
        );
        tree.replace_joint("link6", j).unwrap();
        let tilted_model = tree.compile().unwrap();
        let tilted = AnalyticSolver::new(tilted_model.clone(), "link6").unwrap();
        assert!(tilted.beta.q.abs() > 0.2 && !tilted.flip_shares_check);
        // Its solutions still reach the target (by the model's own FK), flipped ones included.
        let mut ws = tilted_model.workspace();
        let mut flipped = 0;
        for _ in 0..50 {
            let q = tilted_model.random_configuration(&mut rng);
            let target = *tilted_model
                .forward_kinematics(&mut ws, &q)
                .unwrap()
                .pose(tilted.body());
            for sol in &tilted.solve_all(&mut ws, &target, &q).unwrap() {
                let qs = tilted.config(sol, &q);
                let got = *tilted_model
                    .forward_kinematics(&mut ws, &qs)
                    .unwrap()
                    .pose(tilted.body());
                let e = crate::ik::pose_error(&target, &got);
                assert!(e.iter().all(|v| v.abs() < 1e-9), "{sol:?}");
                flipped += usize::from(sol.branch.wrist == Wrist::Flipped);
            }
        }
        assert!(flipped > 50, "{flipped}");
    }

    /// The wrist solved in its basis and the general wrist (solved with vector
    /// subproblems, checked by the full product) give the same solutions, errors and names,
    /// at random configurations and at the wrist-aligned home pose.
    #[test]
    pub(super) fn wrist_basis_and_general_wrist_agree() {
        use rand::SeedableRng;
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
        assert!(solver.chain.has_wrist_basis());
        let mut general = solver.clone();
        general.chain.drop_wrist_basis();
        general.fold_wrist();
        assert!(!general.flip_shares_check);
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
            let a = solver.solve_all(&mut ws, &target, &q0).unwrap();
            let b = general.solve_all(&mut ws, &target, &q0).unwrap();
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
}
