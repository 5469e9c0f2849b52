//! The closed-form solver: its state, accessors and the solve's entry points. Construction
//! (the geometric classification) is in `classify`, the position subproblems in `position`,
//! the wrist and each solution's check in `wrist`.

use super::angles::*;
use super::chain::Chain;
use super::family::{Arrangement, Unsupported};
use super::search::Search;
use super::solution::*;
use super::subproblems::{Angle, Harmonic, Roots};
use super::tolerances::*;
use crate::error::{Error, Result};
use crate::ik::IkParams;
use crate::model::{FrameId, Model, Workspace};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// Closed-form IK of one body of one model. Construction checks that the chain from the base
/// to the body belongs to a solved family and explains why not; [`solve_all`](Self::solve_all) then
/// returns every solution of a pose without allocating.
#[derive(Debug, Clone)]
pub struct AnalyticSolver {
    pub(super) model: Arc<Model>,
    pub(super) params: IkParams,
    pub(super) chain: Chain,
    pub(super) arrangement: Arrangement,
    /// Wrist centre in the base frame at zero, and in the body frame.
    pub(super) w0: Vector3<f64>,
    pub(super) w_body: Vector3<f64>,
    /// `R_M^T`, and `R_M^T` as [`Chain::wrist_rotation`] takes it (`R_M^T B Ry(beta)` when
    /// the arm frame is folded into the wrist's basis), so that `Ctx::r_w` is one product.
    pub(super) rm_t: Matrix3<f64>,
    pub(super) rm_w: Matrix3<f64>,
    /// Two-parallel: `d = h2 . (w - o1)`, the sign of `h3` against `h2`, `a = o3 - o2` and
    /// `b = w - o3` (both perpendicular to `h2`), `|a|^2 + |b|^2`, and the unit "front"
    /// direction (perpendicular to axes 1 and 2, towards the zero configuration's wrist centre).
    pub(super) d1: f64,
    pub(super) s3: f64,
    /// Three parallel: the sign of `h4` against `h2`; `beta5`, the angle from `h2` to `h6`
    /// about `h5` at zero (`h6 = cos(beta5) h2 + sin(beta5) h5 x h2`). The shoulder's point
    /// (`w0`, `d1`) is where axes 5 and 6 meet, and `b_perp` goes from axis 3 to axis 4's
    /// origin.
    pub(super) s4: f64,
    pub(super) beta5: Angle,
    pub(super) a_perp: Vector3<f64>,
    pub(super) b_perp: Vector3<f64>,
    pub(super) ab2: f64,
    pub(super) front: Vector3<f64>,
    /// Two-intersecting: the common point of axes 1 and 2 (`a = o3 - c`, `b = w - o3` are then
    /// stored in `a_perp`, `b_perp` whole).
    pub(super) c12: Vector3<f64>,
    /// The elbow's equation `amp cos(theta - phi) = e` has constant `amp` and `phi` (it only
    /// involves the chain): two-parallel `|a + R(h2, phi) b|^2 = |t|^2` with `h2 x b` kept;
    /// two-intersecting `a . R(h3, q3) b = e + c0`.
    pub(super) elbow: Harmonic,
    pub(super) hxb: Vector3<f64>,
    pub(super) elbow_c0: f64,
    /// Wrist: subproblem 1 with constant vectors, `sp1(k, p, x)` as `atan2(n . x, m . x)` with
    /// `n = k x p`, `m = p - (k . p) k`: for `q4` (`k = h4`, `p = h5 x h4`) and `q6`
    /// (`k = h6`, `p = h5`).
    pub(super) sp1_q4: (Vector3<f64>, Vector3<f64>),
    pub(super) sp1_q6: (Vector3<f64>, Vector3<f64>),
    /// The angle from axis 4 to axis 6 about axis 5 at zero.
    pub(super) beta: Angle,
    /// `beta` is exactly 0 in the solve and in the wrist's basis
    /// ([`Chain::wrist_beta_is_zero`]): the flipped wrist's check is the unflipped one's,
    /// bit for bit, and is not computed twice.
    pub(super) flip_shares_check: bool,
    pub(super) scale: f64,
    pub(super) lower: [f64; 6],
    pub(super) upper: [f64; 6],
    /// The true chain when `chain` is its nominal geometry: each solution is polished on it
    /// by Newton's method and checked against it. `None` when the chain is solved as it is.
    pub(super) truth: Option<Chain>,
    /// How far the nominal geometry is from the true chain ([`Chain::line_deviation`]).
    pub(super) deviation: f64,
    /// [`Arrangement::GeneralSearch`]: the search's tables, and why no family applies.
    pub(super) search: Option<Box<Search>>,
    pub(super) refusal: Option<Unsupported>,
}

impl AnalyticSolver {
    /// The end-effector frame.
    pub fn body(&self) -> FrameId {
        self.chain.body
    }

    /// The arrangement of the first three axes that was detected, or
    /// [`Arrangement::GeneralSearch`] for a chain of no closed-form family.
    pub fn arrangement(&self) -> Arrangement {
        self.arrangement
    }

    /// Why the chain is of no closed-form family, when it is solved by the general search
    /// ([`Arrangement::GeneralSearch`]; the refusal the closed form alone would give);
    /// `None` for a chain of a family.
    pub fn closed_form_refusal(&self) -> Option<&Unsupported> {
        self.refusal.as_ref()
    }

    /// Whether the solutions of this solver may be incomplete: the general search
    /// ([`Arrangement::GeneralSearch`]) returns every solution it finds and may miss some;
    /// the closed-form families return all. Each [`Solutions`] says so too
    /// ([`Solutions::may_miss_solutions`]).
    pub fn may_miss_solutions(&self) -> bool {
        self.arrangement == Arrangement::GeneralSearch
    }

    /// How far the chain is from the ideal geometry of its family: the largest change of a
    /// unit axis direction, or of a point of an axis over the arm's size, that snapping the
    /// axes to meet, to be parallel or perpendicular makes (dimensionless; at most
    /// [`FAMILY_TOL`], or the chain is refused). Above [`EXACT_TOL`] the solve works on the
    /// snapped (nominal) chain and then polishes each solution by Newton's method on the
    /// true chain to about `1e-15` ([`polished`](Self::polished)); the errors each
    /// [`Solution`] reports are measured on the true chain.
    pub fn nominal_deviation(&self) -> f64 {
        self.deviation
    }

    /// Whether the solutions are polished on the true chain (the chain is of its family only
    /// to [`FAMILY_TOL`], not to [`EXACT_TOL`]; see
    /// [`nominal_deviation`](Self::nominal_deviation)).
    pub fn polished(&self) -> bool {
        self.truth.is_some()
    }

    /// The roots of `h` for `e` (the position subproblems): the exact roots, or with a
    /// nominal geometry also the boundary's root just beyond it ([`Harmonic::starts`],
    /// within `POLISH_MARGIN * deviation`).
    #[inline(always)]
    pub(super) fn roots(&self, h: &Harmonic, e: f64, amp_tol: f64) -> Roots {
        if self.truth.is_none() {
            h.roots(e, amp_tol, MERGE_TOL)
        } else {
            h.starts(e, amp_tol, MERGE_TOL, POLISH_MARGIN * self.deviation)
        }
    }

    /// The chain whose kinematics are the model's: the true chain.
    pub(super) fn kinematics(&self) -> &Chain {
        self.truth.as_ref().unwrap_or(&self.chain)
    }

    /// The configuration indices of the six chain joints, base first.
    pub fn q_indices(&self) -> [usize; 6] {
        self.chain.q_index
    }

    /// The names of the six chain joints, base first.
    pub fn joint_names(&self) -> [&str; 6] {
        std::array::from_fn(|k| self.chain.joint_name(&self.model, k))
    }

    /// The wrist centre (where axes 4, 5 and 6 meet) in the base frame at the zero
    /// configuration; for [`Arrangement::ThreeParallel`] the point where axes 5 and 6 meet.
    /// Of the nominal geometry when the solutions are [`polished`](Self::polished).
    pub fn wrist_center(&self) -> Vector3<f64> {
        self.w0
    }

    /// Forward kinematics of the chain alone: the body's pose at chain joint values `q` (base
    /// first), as the product of exponentials `E1(q1) ... E6(q6) M` read from the model at
    /// construction. Every solution of [`solve_all`](Self::solve_all) is checked with these same
    /// steps (from the sines and cosines the solve computed, with no further trigonometry);
    /// construction refuses a chain where this misses the model's forward kinematics.
    ///
    /// ```
    /// use armlab::ik::analytic::AnalyticSolver;
    /// let model = armlab::robots::mover6().unwrap().compile().unwrap();
    /// let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    /// let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
    /// let mut ws = model.workspace();
    /// let by_model = *model.forward_kinematics(&mut ws, &q).unwrap().pose(solver.body());
    /// let by_chain = solver.chain_pose(&q);
    /// assert!((by_model.to_homogeneous() - by_chain.to_homogeneous()).abs().max() < 1e-12);
    /// ```
    pub fn chain_pose(&self, q: &[f64; 6]) -> Pose {
        self.kinematics().pose(q)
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
    ) -> Result<Option<Solution>> {
        Ok(self.solve_all(ws, target, q0)?.nearest().copied())
    }

    /// Every configuration of the chain that puts the body at `target` (base frame), each
    /// checked by forward kinematics. `q0` (a full configuration) is the reference: solutions
    /// are sorted by distance from it and a continuum's representative is the member nearest it
    /// (see [`Singularities`](super::Singularities)). `ws` must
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
    /// solution missing by more than [`VERIFY_TOLERANCE`] is dropped. When axis 6 is axis 4
    /// at zero (the angle `beta` between them exactly 0, as on the Mover6), the flipped
    /// wrist's product is the unflipped one's on sign-flipped sines and cosines, the same to
    /// the bit, and is computed once for both. The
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
    pub fn solve_all(&self, ws: &mut Workspace, target: &Pose, q0: &[f64]) -> Result<Solutions> {
        ws.check(&self.model)?;
        self.solve_impl(true, target, q0)
    }

    /// [`solve_all`](Self::solve_all) without the check by forward kinematics: the same solutions,
    /// branches, limits and sorting, with `position_error` and `orientation_error` set to NaN
    /// (not computed). For callers that check themselves, or that trust the closed form once
    /// [`solve_all`](Self::solve_all) has been tested on their chain.
    pub fn solve_all_unverified(&self, target: &Pose, q0: &[f64]) -> Result<Solutions> {
        self.solve_impl(false, target, q0)
    }

    #[inline(always)]
    pub(super) fn solve_impl(&self, verify: bool, target: &Pose, q0: &[f64]) -> Result<Solutions> {
        if let Some(v) = target
            .translation
            .vector
            .iter()
            .chain(target.rotation.matrix().iter())
            .find(|v| !v.is_finite())
        {
            return Err(Error::NonFinite {
                what: "every entry of the IK target".into(),
                value: *v,
            });
        }
        let mut out = Solutions::EMPTY;
        self.solve_unsorted_into(verify, target, q0, &mut out)?;
        out.sort();
        Ok(out)
    }

    /// [`solve_impl`](Self::solve_impl) before the sort, into `out` (whatever it held): the
    /// same solutions in the order the family's method found them (for a caller that wants
    /// only the nearest, [`Solutions::nearest_unsorted`]). Written in place: `Solutions` has
    /// room for 16 and returning it by value cost a copy of it per layer (measured: about
    /// 960 instructions per Mover6 solve in copies). The caller has checked that `target` is
    /// finite ([`solve_impl`](Self::solve_impl), or the interface's `check_target`).
    #[inline(always)]
    pub(super) fn solve_unsorted_into(
        &self,
        verify: bool,
        target: &Pose,
        q0: &[f64],
        out: &mut Solutions,
    ) -> Result<()> {
        out.clear();
        self.model.check_config(q0)?;
        let mut qref = [0.0; 6];
        for k in 0..6 {
            qref[k] = q0[self.chain.q_index[k]];
        }
        let ctx = self.ctx(target, qref, verify);
        self.family_solutions(&ctx, out);
        if self.truth.is_some() {
            *out = self.refine_all(&ctx, out);
        }
        Ok(())
    }

    /// What one solve of `target` from the reference `qref` works on.
    #[inline(always)]
    pub(super) fn ctx(&self, target: &Pose, qref: [f64; 6], verify: bool) -> Ctx {
        let qfit = qref.map(|v| v.clamp(-REF_BOUND, REF_BOUND));
        Ctx {
            w_d: target.rotation * self.w_body + target.translation.vector,
            r_w: target.rotation.matrix() * self.rm_w,
            p_d: target.translation.vector,
            qref,
            qfit,
            turn: std::array::from_fn(|k| holds_a_turn(self.lower[k], self.upper[k], qfit[k])),
            verify,
            target: *target,
        }
    }

    /// The rotation `R_d R_M^T` that joints 1 to 6 must make, for the solve `ctx`.
    pub(super) fn r_g(&self, ctx: &Ctx) -> Matrix3<f64> {
        ctx.target.rotation.matrix() * self.rm_t
    }

    /// The nominal chain's solutions of `target` from `qref` (no check), unsorted.
    fn solve_nominal(&self, target: &Pose, qref: [f64; 6]) -> Solutions {
        let mut out = Solutions::EMPTY;
        self.family_solutions(&self.ctx(target, qref, false), &mut out);
        out
    }

    /// The solutions of the chain `self.chain` by its family's method, unsorted, appended
    /// to `out`. On x86_64 processors with AVX2 (detected at run time; the detection is
    /// cached) the closed-form families run from a second copy compiled for AVX2: the same
    /// operations in the same order (Rust contracts no multiply-add into FMA), so the same
    /// bits (test `avx2_and_baseline_solutions_are_identical`), in three-operand instructions
    /// (measured: about 2 % less time per Mover6 solve).
    #[inline(always)]
    fn family_solutions(&self, ctx: &Ctx, out: &mut Solutions) {
        #[cfg(target_arch = "x86_64")]
        #[allow(unsafe_code)]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `family_solutions_avx2` is only compiled to use AVX2 instructions, which
            // `is_x86_feature_detected!` has just confirmed.
            unsafe { self.family_solutions_avx2(ctx, out) };
            return;
        }
        self.family_solutions_any(ctx, out);
    }

    /// [`family_solutions_any`](Self::family_solutions_any) compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) fn family_solutions_avx2(&self, ctx: &Ctx, out: &mut Solutions) {
        self.family_solutions_any(ctx, out);
    }

    /// The family's method, for any instruction set (the families' functions are inlined
    /// here, so that each copy has its own).
    #[inline(always)]
    pub(super) fn family_solutions_any(&self, ctx: &Ctx, out: &mut Solutions) {
        match self.arrangement {
            Arrangement::TwoParallel => self.two_parallel(ctx, out),
            Arrangement::TwoIntersecting => self.two_intersecting(ctx, out),
            Arrangement::ThreeParallel => self.three_parallel(ctx, out),
            Arrangement::GeneralSearch => self.general_search(ctx, out),
        }
    }

    /// Every solution the general search finds ([`Search::find`]), added to `out` unsorted,
    /// each named [`Branch::search`] by its rank in `(q1, q2, ...)` order within `(-pi, pi]`.
    fn general_search(&self, ctx: &Ctx, out: &mut Solutions) {
        let Some(search) = self.search.as_deref() else {
            return;
        };
        out.searched = true;
        let mut found = [[0.0; 6]; MAX_SOLUTIONS];
        let mut errs = [(0.0, 0.0); MAX_SOLUTIONS];
        let r_g = self.r_g(ctx);
        let nf = search.find(
            &self.chain,
            self.scale,
            &ctx.target,
            &r_g,
            &ctx.p_d,
            &mut found,
            &mut errs,
        );
        for rank in 0..nf {
            let f: [Fit; 6] = std::array::from_fn(|j| self.fit(ctx, j, found[rank][j]));
            let errors = if ctx.verify {
                errs[rank]
            } else {
                (f64::NAN, f64::NAN)
            };
            let branch = Branch {
                search: Some(SearchRoot {
                    index: rank as u8 + 1,
                    found: nf as u8,
                }),
                ..Branch::default()
            };
            out.items[out.len] = Solution::from_fits(&f, branch, Singularities::default(), errors);
            out.len += 1;
        }
    }

    /// Every nominal solution carried to the true chain ([`refine`](Self::refine)), its
    /// errors measured there, moved into the limits from the solve's reference; dropped
    /// (when verifying) if it still misses by more than [`POLISHED_TOLERANCE`], and kept once
    /// when two reach the same configuration.
    #[cold]
    #[inline(never)]
    fn refine_all(&self, ctx: &Ctx, nominal: &Solutions) -> Solutions {
        let mut out = Solutions::EMPTY;
        // A root at a fold of the nominal workspace (two branches merged) may be two
        // solutions of the true chain: follow it under both names.
        let mut starts = [Solution::default(); 2 * MAX_SOLUTIONS];
        let mut n = 0;
        for s in nominal {
            starts[n] = *s;
            n += 1;
            let mut other = *s;
            if s.singular.elbow_stretched {
                other.branch.elbow = match s.branch.elbow {
                    Elbow::Up => Elbow::Down,
                    Elbow::Down => Elbow::Up,
                };
            } else if s.singular.shoulder_boundary {
                other.branch.shoulder = match s.branch.shoulder {
                    Shoulder::Front => Shoulder::Back,
                    Shoulder::Back => Shoulder::Front,
                };
            } else {
                continue;
            }
            if nominal.as_slice().iter().all(|t| t.branch != other.branch) {
                starts[n] = other;
                n += 1;
            }
        }
        for s in &starts[..n] {
            if out.len >= MAX_SOLUTIONS {
                break;
            }
            let (q, singular, (pe, oe)) = self.refine(ctx, s);
            if ctx.verify && !(pe <= POLISHED_TOLERANCE && oe <= POLISHED_TOLERANCE) {
                continue;
            }
            let f: [Fit; 6] = std::array::from_fn(|k| self.fit(ctx, k, q[k]));
            let same = |t: &Solution| (0..6).all(|k| (t.q[k] - f[k].v).abs() <= 1e-9);
            if out.as_slice().iter().any(same) {
                continue;
            }
            let errors = if ctx.verify {
                (pe, oe)
            } else {
                (f64::NAN, f64::NAN)
            };
            out.items[out.len] = Solution::from_fits(&f, s.branch, singular, errors);
            out.len += 1;
        }
        out
    }

    /// One solution of the nominal chain carried to the true chain. The nominal geometry
    /// misses the true pose by about the chain's deviation; the target is corrected by that
    /// miss and solved again in closed form, keeping the branch (by name):
    /// `T' = T_n(q) T_t(q)^-1 T_d`, whose nominal solution `q'` has `T_t(q') = T_d` at the
    /// fixed point (`T_n`, `T_t` the nominal and true chains' forward kinematics), up to
    /// [`CORRECTIONS`] times while the miss shrinks; then Newton's method on the true chain
    /// ([`Chain::polish`]) for the last digits. The closed form follows the branch exactly
    /// near a fold of the workspace (elbow stretched, shoulder boundary), where Newton's
    /// method alone, from a start off by the square root of the deviation, may go astray.
    /// `ctx` is the solve of the target `T_d` (`ctx.target`, with its `p_d`).
    /// Returns the configuration, its singularities (of the last nominal solve) and its
    /// `(position error, orientation error)` on the true chain.
    fn refine(&self, ctx: &Ctx, s: &Solution) -> ([f64; 6], Singularities, (f64, f64)) {
        let target = &ctx.target;
        let truth = self.kinematics();
        let miss = |t: &Pose| {
            let dp = (t.translation.vector - target.translation.vector).norm() / self.scale;
            let dr = (t.rotation.matrix() - target.rotation.matrix()).norm();
            dp.max(dr)
        };
        let (mut q, mut singular) = (s.q, s.singular);
        let mut m = miss(&truth.pose(&q));
        for _ in 0..CORRECTIONS {
            if m < 1e-14 {
                break;
            }
            let corrected = self.chain.pose(&q) * truth.pose(&q).inverse() * target;
            let next = self.solve_nominal(&corrected, q);
            let Some(n) = next.as_slice().iter().find(|n| n.branch == s.branch) else {
                break;
            };
            let mn = miss(&truth.pose(&n.q));
            // Stop unless the miss shrinks (a NaN stops too).
            if mn.partial_cmp(&m) != Some(std::cmp::Ordering::Less) {
                break;
            }
            (q, singular, m) = (n.q, n.singular, mn);
        }
        let errs = truth.polish(&mut q, &self.r_g(ctx), &ctx.p_d, self.scale);
        (q, singular, errs)
    }
}

/// One joint value moved into the limits: the value, whether it is inside, and its squared
/// distance from the reference.
#[derive(Debug, Clone, Copy)]
pub(super) struct Fit {
    pub(super) v: f64,
    pub(super) inside: bool,
    pub(super) d2: f64,
}

impl Solution {
    /// The solution whose six joints are `f` (each fitted to the limits,
    /// [`AnalyticSolver::fit`](super::AnalyticSolver)): within the limits when all are, its
    /// distance from the reference, and `(position error, orientation error)` `errors`.
    #[inline(always)]
    pub(super) fn from_fits(
        f: &[Fit; 6],
        branch: Branch,
        singular: Singularities,
        (position_error, orientation_error): (f64, f64),
    ) -> Solution {
        Solution {
            q: f.map(|f| f.v),
            branch,
            // `&`, not `all`: no short-circuit branch per joint (the families' hot path).
            within_limits: f.iter().fold(true, |all, f| all & f.inside),
            singular,
            position_error,
            orientation_error,
            distance: f.iter().map(|f| f.d2).sum::<f64>().sqrt(),
        }
    }
}

/// What one solve works on.
pub(super) struct Ctx {
    /// The wrist centre's target `T_d M^-1 w`.
    pub(super) w_d: Vector3<f64>,
    /// `r_g = R_d R_M^T` as the families' shoulder frames take it
    /// ([`Chain::wrist_rotation`]: times `B Ry(beta)` when the arm frame is folded into the
    /// wrist's basis); `r_g` itself is [`AnalyticSolver::r_g`].
    pub(super) r_w: Matrix3<f64>,
    /// The body's target position.
    pub(super) p_d: Vector3<f64>,
    pub(super) qref: [f64; 6],
    /// `qref` clamped to `+-REF_BOUND`: the reference of the fit to the limits, and the
    /// value a continuum's free joint keeps (equal to `qref` for any meaningful reference).
    pub(super) qfit: [f64; 6],
    /// Whether joint `k`'s limits hold a whole turn around `qfit[k]` ([`holds_a_turn`]).
    pub(super) turn: [bool; 6],
    pub(super) verify: bool,
    /// The body's target pose.
    pub(super) target: Pose,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 copy of the families and the baseline copy give the same solutions to the
    /// bit, on random poses of the Mover6 from random references (skipped where the processor
    /// has no AVX2).
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx2_and_baseline_solutions_are_identical() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
        let mut ws = model.workspace();
        let mut compared = 0;
        for seed in 0..2000u64 {
            let q = model.random_configuration_seeded(seed);
            let target = *model
                .forward_kinematics(&mut ws, &q)
                .unwrap()
                .pose(solver.body());
            let qref = std::array::from_fn(|k| (seed as f64 * 0.37 + k as f64).sin() * 3.0);
            let ctx = solver.ctx(&target, qref, true);
            let (mut a, mut b) = (Solutions::EMPTY, Solutions::EMPTY);
            solver.family_solutions_any(&ctx, &mut a);
            #[allow(unsafe_code)]
            // SAFETY: AVX2 was detected above.
            unsafe {
                solver.family_solutions_avx2(&ctx, &mut b)
            };
            assert_eq!(a.len(), b.len());
            for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
                let bits = |s: &Solution| {
                    (
                        s.q.map(f64::to_bits),
                        s.position_error.to_bits(),
                        s.orientation_error.to_bits(),
                        s.distance.to_bits(),
                    )
                };
                assert_eq!(bits(x), bits(y));
                assert_eq!(
                    (x.branch, x.singular, x.within_limits),
                    (y.branch, y.singular, y.within_limits)
                );
                compared += 1;
            }
        }
        assert!(compared > 10_000, "{compared}");
    }
}
