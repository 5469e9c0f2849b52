//! IK for the dragged marker: one solve per drag event through the one IK interface
//! ([`armlab::ik::new_solver`]), warm-started at the current configuration, and every
//! closed-form branch for the ghosts.
//!
//! The solver is chosen once per marker body: the closed form when
//! [`new_solver`](armlab::ik::new_solver) builds one for the chain of a closed-form family (not the general search of other 6R chains; exact,
//! and the branch nearest the current configuration, so a drag
//! stays on its branch), otherwise Levenberg-Marquardt. When the closed form has no solution
//! within the limits (an unreachable pose), a bounded Levenberg-Marquardt solve from the
//! current configuration gives the best available pose, and the outcome says so. Numeric
//! solves are capped at [`DRAG_MAX_TIME`] and run without random restarts, so a drag never
//! jumps to another branch.

use armlab::ik::{
    analytic::Solution, new_solver, pose_miss, Algorithm, IkParams, IkSolution, IkSolver, IkStatus,
    Weights,
};
use armlab::spatial::Pose;
use armlab::{FrameId, Model, Workspace};
use std::sync::Arc;
use std::time::Duration;

/// Time cap of one numeric drag solve.
pub const DRAG_MAX_TIME: Duration = Duration::from_micros(1500);
/// Iteration cap of one numeric drag solve.
pub const DRAG_MAX_ITERATIONS: usize = 200;
/// A drag counts as reached when the achieved pose is within this distance (m) and angle (rad)
/// of the marker, on the weighted components.
pub const REACHED_TOLERANCE: f64 = 1e-6;

/// What one drag solve gave.
#[derive(Debug, Clone, PartialEq)]
pub struct DragOutcome {
    /// The new configuration.
    pub q: Vec<f64>,
    /// Whether the marker pose is reached (position and orientation within
    /// [`REACHED_TOLERANCE`], weighted components only).
    pub reached: bool,
    /// `success` or `best available` (the solver's status).
    pub status: &'static str,
    /// `analytic` or `lm`: who produced `q`.
    pub algorithm: &'static str,
    /// Distance from the achieved position to the marker's, metres.
    pub position_error: f64,
    /// Angle from the achieved orientation to the marker's, radians.
    pub orientation_error: f64,
}

/// One closed-form branch at the marker pose.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchConfig {
    /// The full configuration.
    pub q: Vec<f64>,
    /// The branch's name, e.g. `shoulder front, elbow up, wrist not flipped`.
    pub label: String,
    /// Whether every joint is within its limits.
    pub within_limits: bool,
}

/// The IK state of the marker: its body, the solvers and their buffers.
#[derive(Debug)]
pub struct DragSolver {
    model: Arc<Model>,
    body: FrameId,
    /// The closed form (it also gives the ghost branches) or Levenberg-Marquardt.
    primary: Box<dyn IkSolver>,
    fallback: Option<Box<dyn IkSolver>>,
    out: IkSolution,
    ws: Workspace,
}

fn lm_params() -> IkParams {
    IkParams {
        max_iterations: DRAG_MAX_ITERATIONS,
        max_time: DRAG_MAX_TIME,
        solution_tolerance: 1e-9,
        allow_random_restart: false,
        ..IkParams::levenberg_marquardt()
    }
}

impl DragSolver {
    /// The solver for `body` (a body frame, not the base).
    pub fn new(model: Arc<Model>, body: FrameId) -> armlab::Result<Self> {
        // A closed-form family only: the general search (any other 6R chain) takes
        // milliseconds per pose and may miss the branch being dragged, where the warm-started
        // numeric solve stays on it.
        let closed_form = new_solver(
            model.clone(),
            Algorithm::Analytic,
            IkParams::for_algorithm(Algorithm::Analytic),
            body,
        )
        .ok()
        .filter(|s| s.as_analytic().is_some_and(|a| !a.may_miss_solutions()));
        let lm = || {
            new_solver(
                model.clone(),
                Algorithm::LevenbergMarquardt,
                lm_params(),
                body,
            )
        };
        let (primary, fallback) = match closed_form {
            Some(p) => (p, Some(lm()?)),
            None => (lm()?, None),
        };
        Ok(DragSolver {
            out: IkSolution::new(model.nq()),
            ws: model.workspace(),
            model,
            body,
            primary,
            fallback,
        })
    }

    /// The marker body.
    pub fn body(&self) -> FrameId {
        self.body
    }

    /// Whether the body has a closed form (ghost branches).
    pub fn has_closed_form(&self) -> bool {
        self.primary.as_analytic().is_some()
    }

    /// Solves for `target` from `q0` with `weights`. `q0` must be a valid configuration and
    /// `target` a finite rigid pose (the caller checks both).
    pub fn solve(
        &mut self,
        target: &Pose,
        weights: &Weights,
        q0: &[f64],
    ) -> armlab::Result<DragOutcome> {
        self.primary
            .solve_into(self.body, target, weights, q0, &mut self.out)?;
        let mut algorithm = self.primary.algorithm().name();
        let primary_ok = self.out.report.status == IkStatus::Success
            && self.out.warnings.is_empty()
            && self.reached(target, weights)?;
        if !primary_ok {
            if let Some(lm) = self.fallback.as_mut() {
                let first_q = self.out.config.clone();
                let first_err = self.out.report.pose_error_norm;
                lm.solve_into(self.body, target, weights, q0, &mut self.out)?;
                algorithm = lm.algorithm().name();
                // Keep whichever of the two misses the marker less (a NaN error loses).
                let lm_better = self
                    .out
                    .report
                    .pose_error_norm
                    .total_cmp(&first_err)
                    .is_le()
                    && self.out.report.pose_error_norm.is_finite();
                if !lm_better {
                    self.out.config.copy_from_slice(&first_q);
                    self.out.report.pose_error_norm = first_err;
                    algorithm = Algorithm::Analytic.name();
                }
            }
        }
        let miss = pose_miss(
            &self.model,
            &mut self.ws,
            self.body,
            target,
            &self.out.config,
        )?;
        let reached = self.reached(target, weights)?;
        Ok(DragOutcome {
            q: self.out.config.clone(),
            reached,
            status: if reached {
                IkStatus::Success.as_str()
            } else {
                IkStatus::BestAvailable.as_str()
            },
            algorithm,
            position_error: miss.position,
            orientation_error: miss.orientation,
        })
    }

    fn reached(&mut self, target: &Pose, weights: &Weights) -> armlab::Result<bool> {
        let miss = pose_miss(
            &self.model,
            &mut self.ws,
            self.body,
            target,
            &self.out.config,
        )?;
        let w = weights.0;
        let rot = w[..3].iter().any(|&x| x > 0.0);
        let pos = w[3..].iter().any(|&x| x > 0.0);
        Ok((!pos || miss.position <= REACHED_TOLERANCE)
            && (!rot || miss.orientation <= REACHED_TOLERANCE))
    }

    /// Every closed-form branch reaching `target` (nearest to `q0` first); empty without a
    /// closed form or when the pose is out of reach.
    pub fn branches(&mut self, target: &Pose, q0: &[f64]) -> armlab::Result<Vec<BranchConfig>> {
        let Some(a) = self.primary.as_analytic() else {
            return Ok(Vec::new());
        };
        let sols = a.solve_all(&mut self.ws, target, q0)?;
        let ok = |s: &Solution| s.position_error <= 1e-6 && s.orientation_error <= 1e-6;
        Ok(sols
            .as_slice()
            .iter()
            .filter(|s| ok(s))
            .map(|s| BranchConfig {
                q: a.config(s, q0),
                label: s.branch.to_string(),
                within_limits: s.within_limits,
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mover6() -> Arc<Model> {
        Arc::new(armlab::robots::mover6().unwrap().compile().unwrap())
    }

    #[test]
    fn reachable_drag_lands_on_the_marker_and_unreachable_says_best_available() {
        let model = mover6();
        let body = model.last_body().unwrap();
        let mut d = DragSolver::new(model.clone(), body).unwrap();
        assert!(d.has_closed_form());
        let q0 = model.random_configuration_seeded(3);
        let mut q1 = q0.clone();
        q1.iter_mut().for_each(|x| *x += 0.02);
        let mut ws = model.workspace();
        let target = *model.forward_kinematics(&mut ws, &q1).unwrap().pose(body);
        let o = d.solve(&target, &Weights::ONES, &q0).unwrap();
        assert!(o.reached, "{o:?}");
        let got = *model.forward_kinematics(&mut ws, &o.q).unwrap().pose(body);
        assert!((got.translation.vector - target.translation.vector).norm() < 1e-9);
        assert!((got.rotation.matrix() - target.rotation.matrix()).norm() < 1e-9);
        // Two metres away: nobody reaches it.
        let mut far = target;
        far.translation.vector.x += 2.0;
        let o = d.solve(&far, &Weights::ONES, &q0).unwrap();
        assert!(!o.reached);
        assert_eq!(o.status, "best available");
        assert!(o.position_error > 1.0);
    }

    #[test]
    fn branches_all_reach_the_pose() {
        let model = mover6();
        let body = model.last_body().unwrap();
        let mut d = DragSolver::new(model.clone(), body).unwrap();
        let q = model.random_configuration_seeded(11);
        let mut ws = model.workspace();
        let target = *model.forward_kinematics(&mut ws, &q).unwrap().pose(body);
        let b = d.branches(&target, &q).unwrap();
        assert!(b.len() >= 2, "{} branches", b.len());
        for br in &b {
            let got = *model.forward_kinematics(&mut ws, &br.q).unwrap().pose(body);
            assert!((got.translation.vector - target.translation.vector).norm() < 1e-6);
        }
    }

    #[test]
    fn a_chain_without_closed_form_uses_lm() {
        let model = mover6();
        // link3 has three joints above it: no 6R closed form.
        let body = model.frame("link3").unwrap();
        let mut d = DragSolver::new(model.clone(), body).unwrap();
        assert!(!d.has_closed_form());
        let q0 = model.home_configuration();
        let mut q1 = q0.clone();
        q1[1] += 0.1;
        let mut ws = model.workspace();
        let target = *model.forward_kinematics(&mut ws, &q1).unwrap().pose(body);
        let o = d.solve(&target, &Weights::ONES, &q0).unwrap();
        assert_eq!(o.algorithm, "lm");
        assert!(o.reached, "{o:?}");
    }
}
