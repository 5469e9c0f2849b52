//! The inverse kinematics Task 4 asks for, straight from the library's one constructor,
//! `armlab::ik::new_solver`, on the shared model: [`numeric`] is `armlab::ik::numeric` (BFGS
//! gradient projection), [`closed_form`] is `armlab::ik::analytic` (every branch of a 6R
//! spherical-wrist arm).

use armlab::ik::{new_solver, Algorithm, IkParams, IkSolution, Weights};
use armlab::spatial::Pose;
use armlab::Model;
use std::sync::Arc;

/// The numeric solver's name, as the report prints it.
pub(crate) const NUMERIC_NAME: &str = "BFGS gradient projection (`armlab::ik::numeric`)";

/// One closed-form solution branch.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Branch {
    /// Joint values, configuration order.
    pub(crate) config: Vec<f64>,
    /// The solver's name for the branch (`shoulder front, elbow up, ...`), with its
    /// singularities if it has any.
    pub(crate) label: String,
}

/// Numeric IK of `end_effector` to `target` (pose in the base frame) with `weights`
/// (orientation xyz, position xyz) from `initial_guess`, with `params`.
pub(crate) fn numeric(
    model: &Arc<Model>,
    end_effector: &str,
    target: &Pose,
    weights: &Weights,
    initial_guess: &[f64],
    params: &IkParams,
) -> armlab::Result<IkSolution> {
    let body = model.body_frame(end_effector, "it cannot be the end effector of IK")?;
    let mut ik = new_solver(model.clone(), Algorithm::Bfgs, params.clone(), body)?;
    ik.solve(body, target, weights, initial_guess)
}

/// Every closed-form branch for `target`, whether or not inside the joint limits, as full
/// configurations: `reference` supplies the joints outside the chain and is the solver's
/// reference configuration (free joints of a continuum keep its values; branches come sorted
/// by distance from it). An unreachable target has no branches.
pub(crate) fn closed_form(
    model: &Arc<Model>,
    end_effector: &str,
    target: &Pose,
    reference: &[f64],
) -> armlab::Result<Vec<Branch>> {
    let body = model.body_frame(end_effector, "it cannot be an end effector")?;
    let analytic = Algorithm::Analytic;
    let ik = new_solver(
        model.clone(),
        analytic,
        IkParams::for_algorithm(analytic),
        body,
    )?;
    let Some(solver) = ik.as_analytic() else {
        return Ok(Vec::new());
    };
    let mut ws = model.workspace();
    let sols = solver.solve_all(&mut ws, target, reference)?;
    Ok(sols
        .as_slice()
        .iter()
        .map(|s| {
            let mut label = s.branch.to_string();
            if s.singular.any() {
                label.push_str(&format!(" (singular: {})", s.singular));
            }
            Branch {
                config: solver.config(s, reference),
                label,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use armlab::ik::pose_error_norm;

    /// A configuration off every singularity is one of the branches of its own pose (the
    /// first: it is the reference, at distance 0), the solver's name for it is the posture read
    /// from the frames, and every branch reaches the pose.
    #[test]
    fn a_configuration_is_the_first_branch_of_its_own_pose() {
        let m = Arc::new(armlab::robots::mover6().unwrap().compile().unwrap());
        let q = vec![0.3, 0.2, -0.4, 0.5, 0.6, -0.2];
        let f6 = m.frame("link6").unwrap();
        let mut ws = m.workspace();
        let target = *m.forward_kinematics(&mut ws, &q).unwrap().pose(f6);
        let b = closed_form(&m, "link6", &target, &q).unwrap();
        assert!(b.len() >= 2 && b.len() <= 8, "{}", b.len());
        assert!(crate::posture::config_distance(&b[0].config, &q) < 1e-9);
        let w = crate::posture::posture(&m, &q).unwrap().words();
        let name = format!("shoulder {}, elbow {}, wrist not flipped", w[0], w[1]);
        assert_eq!(b[0].label, name);
        let unit = Weights::new([1.0; 6]).unwrap();
        for x in &b {
            let p = *m.forward_kinematics(&mut ws, &x.config).unwrap().pose(f6);
            assert!(pose_error_norm(&target, &p, &unit) < 1e-9, "{x:?}");
        }
    }

    #[test]
    fn the_base_is_not_an_end_effector() {
        let m = Arc::new(armlab::robots::mover6().unwrap().compile().unwrap());
        let home = m.home_configuration();
        let w = Weights::new([1.0; 6]).unwrap();
        let e = numeric(
            &m,
            m.base_name(),
            &Pose::identity(),
            &w,
            &home,
            &IkParams::bfgs(),
        )
        .unwrap_err();
        assert!(e.to_string().contains(m.base_name()), "{e}");
        assert!(closed_form(&m, "no-such-body", &Pose::identity(), &home).is_err());
    }
}
