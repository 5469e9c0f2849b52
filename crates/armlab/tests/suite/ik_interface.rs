//! The one IK interface: every solver chosen at run time answers through `IkSolver` with one
//! `IkSolution`, checked here against the model's own forward kinematics (not the solvers'
//! error fields), and solvers can be stored and sent to other threads.

use armlab::ik::{
    new_solver, pose_error_norm, pose_miss, Algorithm, AnalyticSolver, ExitFlag, IkParams,
    IkSolution, IkSolver, IkStatus, IkWarning, NumericSolver, Weights,
};
use armlab::spatial::{pose_from_xyz_rpy, Pose};
use armlab::{Error, FrameId, Model};
use rand::SeedableRng;
use std::sync::Arc;

const ALGORITHMS: [Algorithm; 3] = [
    Algorithm::Bfgs,
    Algorithm::LevenbergMarquardt,
    Algorithm::Analytic,
];

fn mover6() -> Arc<Model> {
    Arc::new(armlab::robots::mover6().unwrap().compile().unwrap())
}

fn fk(model: &Model, q: &[f64], body: FrameId) -> Pose {
    let mut ws = model.workspace();
    *model.forward_kinematics(&mut ws, q).unwrap().pose(body)
}

#[test]
fn every_algorithm_reaches_reachable_poses_through_the_trait() {
    let model = mover6();
    let body = model.frame("link6").unwrap();
    let home = model.home_configuration();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let targets: Vec<Pose> = (0..200)
        .map(|_| fk(&model, &model.random_configuration(&mut rng), body))
        .collect();
    let mut ws = model.workspace();
    for alg in ALGORITHMS {
        let mut ik = new_solver(model.clone(), alg, IkParams::for_algorithm(alg), body).unwrap();
        assert_eq!(ik.algorithm(), alg);
        let mut sol = IkSolution::new(model.nq());
        let mut ok = 0;
        for t in &targets {
            ik.solve_into(body, t, &Weights::LAB, &home, &mut sol)
                .unwrap();
            // The report's norm is the weighted error of the returned configuration by the
            // model's FK, and success means it is below the tolerance.
            let err = pose_error_norm(t, &fk(&model, &sol.config, body), &Weights::LAB);
            assert!((err - sol.report.pose_error_norm).abs() < 1e-9, "{alg:?}");
            assert_eq!(
                sol.report.status == IkStatus::Success,
                err < 1e-6,
                "{alg:?}"
            );
            let lo = model.lower_limits();
            let hi = model.upper_limits();
            assert!(sol
                .config
                .iter()
                .enumerate()
                .all(|(k, v)| *v >= lo[k] && *v <= hi[k]));
            if sol.report.status == IkStatus::Success {
                ok += 1;
                let miss = pose_miss(&model, &mut ws, body, t, &sol.config).unwrap();
                assert!(miss.within(1e-6, 1e-5), "{alg:?} {miss:?}");
            }
            if alg != Algorithm::Analytic {
                assert!(sol.branch.is_none());
            }
        }
        // Targets drawn within the driver limits from home: every solver reaches nearly all.
        assert!(ok >= 195, "{alg:?}: {ok} of 200");
    }
}

#[test]
fn the_closed_form_answers_with_its_nearest_branch_within_the_limits() {
    let model = mover6();
    let body = model.frame("link6").unwrap();
    let rich = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ik = new_solver(model.clone(), Algorithm::Analytic, IkParams::bfgs(), body).unwrap();
    let mut ws = model.workspace();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for _ in 0..300 {
        let q = model.random_configuration(&mut rng);
        let q0 = model.random_configuration(&mut rng);
        let t = fk(&model, &q, body);
        let all = rich.solve_all(&mut ws, &t, &q0).unwrap();
        let sol = ik.solve(body, &t, &Weights::ONES, &q0).unwrap();
        assert_eq!(sol.report.exit_flag, ExitFlag::ClosedForm);
        assert_eq!(
            (sol.report.iterations, sol.report.num_random_restarts),
            (0, 0)
        );
        match all.nearest() {
            Some(best) => {
                assert_eq!(sol.branch, Some(*best));
                assert_eq!(sol.config, rich.config(best, &q0));
                assert_eq!(sol.report.status, IkStatus::Success);
                assert!(sol.warnings.is_empty());
            }
            None => {
                assert_eq!(sol.report.status, IkStatus::BestAvailable);
                assert_eq!(
                    sol.warnings,
                    [IkWarning::NoClosedFormWithinLimits {
                        outside_limits: all.len()
                    }]
                );
            }
        }
    }
}

#[test]
fn an_unreachable_pose_is_best_available_not_an_error() {
    let model = mover6();
    let body = model.frame("link6").unwrap();
    let far = pose_from_xyz_rpy([3.0, 0.0, 0.0], [0.0; 3]);
    let home = model.home_configuration();
    for alg in ALGORITHMS {
        let mut p = IkParams::for_algorithm(alg);
        p.max_iterations = 200;
        let mut ik = new_solver(model.clone(), alg, p, body).unwrap();
        let sol = ik.solve(body, &far, &Weights::ONES, &home).unwrap();
        assert_eq!(sol.report.status, IkStatus::BestAvailable, "{alg:?}");
        // Nearly 3 m short: the arm reaches about 0.7 m.
        assert!(sol.report.pose_error_norm > 2.0, "{alg:?}");
    }
    let mut ik = new_solver(model.clone(), Algorithm::Analytic, IkParams::bfgs(), body).unwrap();
    let sol = ik.solve(body, &far, &Weights::ONES, &home).unwrap();
    assert_eq!(
        sol.warnings,
        [IkWarning::NoClosedFormWithinLimits { outside_limits: 0 }]
    );
    assert_eq!(sol.config, home);
}

#[test]
fn errors_are_typed_for_every_solver() {
    let model = mover6();
    let body = model.frame("link6").unwrap();
    let home = model.home_configuration();
    let good = fk(&model, &home, body);
    for alg in ALGORITHMS {
        let mut ik = new_solver(model.clone(), alg, IkParams::for_algorithm(alg), body).unwrap();
        assert!(matches!(
            ik.solve(body, &good, &Weights([0.0; 6]), &home),
            Err(Error::ZeroWeights)
        ));
        assert!(matches!(
            ik.solve(
                body,
                &good,
                &Weights([1.0, -1.0, 1.0, 1.0, 1.0, 1.0]),
                &home
            ),
            Err(Error::BadWeight { index: 1, .. })
        ));
        assert!(matches!(
            ik.solve(body, &good, &Weights::ONES, &home[..5]),
            Err(Error::ConfigLength {
                expected: 6,
                got: 5
            })
        ));
        let mut nan = good;
        nan.translation.vector.y = f64::NAN;
        assert!(matches!(
            ik.solve(body, &nan, &Weights::ONES, &home),
            Err(Error::NonFinite { .. })
        ));
        // The closed form has no chain for link3 (three joints); the numeric solvers do.
        let link3 = model.frame("link3").unwrap();
        let r = ik.solve(
            link3,
            &fk(&model, &home, link3),
            &Weights::POSITION_ONLY,
            &home,
        );
        if alg == Algorithm::Analytic {
            assert!(matches!(r, Err(Error::NoClosedForm { .. })), "{r:?}");
        } else {
            assert_eq!(r.unwrap().report.status, IkStatus::Success);
        }
    }
    // The numeric solver refuses the closed form, and a solver of a chain without one fails
    // at construction.
    assert!(matches!(
        NumericSolver::new(model.clone(), Algorithm::Analytic, IkParams::bfgs()),
        Err(Error::NotNumeric)
    ));
    let link3 = model.frame("link3").unwrap();
    assert!(matches!(
        new_solver(model.clone(), Algorithm::Analytic, IkParams::bfgs(), link3),
        Err(Error::NoClosedForm { .. })
    ));
    let mut bad = IkParams::bfgs();
    bad.solution_tolerance = -1.0;
    for alg in ALGORITHMS {
        assert!(matches!(
            new_solver(
                model.clone(),
                alg,
                bad.clone(),
                model.frame("link6").unwrap()
            ),
            Err(Error::NonFinite { .. })
        ));
    }
}

/// A program keeps its solvers for its whole life and may hand them to another thread.
#[test]
fn solvers_are_stored_and_sent() {
    struct Node {
        solvers: Vec<Box<dyn IkSolver>>,
    }
    let model = mover6();
    let body = model.frame("link6").unwrap();
    let node = Node {
        solvers: ALGORITHMS
            .iter()
            .map(|&a| new_solver(model.clone(), a, IkParams::for_algorithm(a), body).unwrap())
            .collect(),
    };
    let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
    let target = fk(&model, &q, body);
    let home = model.home_configuration();
    let handle = std::thread::spawn(move || {
        let mut node = node;
        node.solvers
            .iter_mut()
            .map(|s| s.solve(body, &target, &Weights::ONES, &home).unwrap())
            .collect::<Vec<_>>()
    });
    for sol in handle.join().unwrap() {
        assert_eq!(sol.report.status, IkStatus::Success);
        assert!(pose_error_norm(&target, &fk(&model, &sol.config, body), &Weights::ONES) < 1e-6);
    }
}
