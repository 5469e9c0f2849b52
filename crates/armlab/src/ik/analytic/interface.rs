//! The closed form through the one IK interface: the nearest solution within the limits as an
//! ordinary [`IkSolution`].

use super::{AnalyticSolver, Solutions};
use crate::error::Result;
use crate::ik::{
    check_target, pose_error_norm, ExitFlag, IkParams, IkReport, IkSolution, IkSolver, IkStatus,
    IkWarning, SolverChoice, Weights,
};
use crate::model::{FrameId, Model};
use crate::spatial::Pose;
use std::sync::Arc;

impl AnalyticSolver {
    /// This solver with `params` (checked with [`IkParams::check`]). The closed form uses
    /// `SolutionTolerance` (success below it) and `EnforceJointLimits` (the nearest solution
    /// within the limits, or the nearest of all); the rest does not apply.
    pub fn with_params(mut self, params: IkParams) -> Result<Self> {
        params.check()?;
        self.params = params;
        Ok(self)
    }
}

impl IkSolver for AnalyticSolver {
    fn model(&self) -> &Arc<Model> {
        &self.model
    }

    fn choice(&self) -> SolverChoice {
        SolverChoice::analytic()
    }

    fn as_analytic(&self) -> Option<&AnalyticSolver> {
        Some(self)
    }

    fn params(&self) -> &IkParams {
        &self.params
    }

    fn set_params(&mut self, params: IkParams) -> Result<()> {
        params.check()?;
        self.params = params;
        Ok(())
    }

    /// Every branch of the pose ([`solve_all`](AnalyticSolver::solve_all)), then the one
    /// nearest `q0` within the joint limits (with `enforce_joint_limits` off: the nearest of
    /// all). Its joints replace the chain's in `q0`; `branch` holds it; the report has no
    /// iterations, exit flag [`ExitFlag::ClosedForm`], and `PoseErrorNorm = |W e|` of the
    /// chain's forward kinematics (from the solve's own check for isotropic weights). With no
    /// solution (out of reach, or none within the limits) the answer is `q0` (clamped into the
    /// limits when they are enforced), `best available`, with
    /// [`IkWarning::NoClosedFormWithinLimits`]. A chain of no closed-form family is solved by
    /// the general search ([`Arrangement::GeneralSearch`](super::Arrangement::GeneralSearch)),
    /// which may miss solutions: its answers carry [`IkWarning::SearchMayMissSolutions`] and
    /// their `branch` names the search's solution ([`Branch::search`](super::Branch::search)).
    ///
    /// A body other than the solver's re-reads the chain for that body (allocating once); it
    /// is an error if that chain has no closed form.
    fn solve_into(
        &mut self,
        body: FrameId,
        target: &Pose,
        weights: &Weights,
        q0: &[f64],
        out: &mut IkSolution,
    ) -> Result<()> {
        if body != self.body() {
            let params = self.params.clone();
            *self = AnalyticSolver::for_frame(self.model.clone(), body)?.with_params(params)?;
        }
        check_target(target)?;
        let weights = Weights::new(weights.0)?;
        // Only the nearest is wanted: picked without sorting (the same one).
        let mut sols = Solutions::EMPTY;
        self.solve_unsorted_into(true, target, q0, &mut sols)?;
        let n = self.model.nq();
        out.reset(n);
        out.config.copy_from_slice(q0);
        let enforce = self.params.enforce_joint_limits;
        if sols.may_miss_solutions() {
            out.warnings
                .push(IkWarning::SearchMayMissSolutions { found: sols.len() });
        }
        let pick = sols.nearest_unsorted(enforce);
        match pick {
            Some(s) => {
                for (k, &i) in self.chain.q_index.iter().enumerate() {
                    out.config[i] = s.q[k];
                }
                out.branch = Some(*s);
            }
            None => {
                out.warnings.push(IkWarning::NoClosedFormWithinLimits {
                    outside_limits: sols.len(),
                });
                if enforce {
                    let (lo, hi) = (self.model.lower_limits(), self.model.upper_limits());
                    for k in 0..n {
                        out.config[k] = out.config[k].clamp(lo[k], hi[k]);
                    }
                }
            }
        }
        let w = &weights.0;
        let norm = match &out.branch {
            // Isotropic weights (the same for the three orientation entries, and for the
            // three position entries): |W e|^2 = (wo theta)^2 + (wp |dp|)^2, from the errors
            // the solve's check measured.
            Some(s) if w[0] == w[1] && w[1] == w[2] && w[3] == w[4] && w[4] == w[5] => {
                norm2(w[0] * s.orientation_error, w[3] * s.position_error)
            }
            _ => {
                let q6: [f64; 6] = std::array::from_fn(|k| out.config[self.chain.q_index[k]]);
                pose_error_norm(target, &self.chain_pose(&q6), &weights)
            }
        };
        out.report = IkReport {
            iterations: 0,
            num_random_restarts: 0,
            pose_error_norm: norm,
            exit_flag: ExitFlag::ClosedForm,
            status: if norm < self.params.solution_tolerance {
                IkStatus::Success
            } else {
                IkStatus::BestAvailable
            },
        };
        Ok(())
    }
}

/// `|(a, b)|`: the square root of the sum of squares, or `f64::hypot` (a library call, about
/// ten times slower) where the squares could overflow or underflow.
#[inline(always)]
fn norm2(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m < 1e150 && (m > 1e-150 || m == 0.0) {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}
