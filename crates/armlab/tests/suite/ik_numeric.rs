//! Numeric IK: FK -> IK -> FK round trips, limits, honesty of the report, reproducibility, bad
//! input, and no allocation per solve.
//!
//! Every success claimed by the solver is re-checked here independently: FK of the returned
//! configuration, then the public `pose_error_norm` against the target.

use armlab::ik::{
    pose_error_norm, Algorithm, ExitFlag, IkParams, IkSolution, IkSolver, IkStatus, IkWarning,
    NumericSolver, Weights,
};
use armlab::spatial::{pose_from_xyz_rpy, Pose, Tform};
use armlab::{Error, FrameId, Joint, Model, RigidBody, RigidBodyTree};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::time::{Duration, Instant};

use crate::alloc::allocations;

// --- robots ----------------------------------------------------------------------------------

fn mover6() -> Model {
    armlab::robots::mover6().unwrap().compile().unwrap()
}

/// A 7-joint arm written the way a URDF importer would build it (joint origins as xyz + rpy,
/// unit axes, one continuous joint, one non-principal axis, a rotated fixed tool frame) plus two
/// side branches off the tool's path: a prismatic finger and a revolute camera mast.
fn urdf_like_arm() -> Model {
    urdf_like_arm_with(true, true)
}

/// [`urdf_like_arm`] with or without its finger and its mast: 7, 8 or 9 configuration
/// entries.
fn urdf_like_arm_with(with_finger: bool, with_mast: bool) -> Model {
    let mut t = RigidBodyTree::new("world").unwrap();
    let mut add = |name: &str, parent: &str, joint: Joint, xyz: [f64; 3], rpy: [f64; 3]| {
        let mut j = joint;
        j.set_transforms(pose_from_xyz_rpy(xyz, rpy), Pose::identity());
        let mut b = RigidBody::new(name).unwrap();
        b.set_joint(j);
        t.add_body(b, parent).unwrap();
    };
    let rev = |name: &str, axis: [f64; 3], lo: f64, hi: f64| {
        let mut j = Joint::revolute(name, axis).unwrap();
        j.set_position_limits(lo, hi).unwrap();
        j
    };
    let mut cont = Joint::revolute("j3", [0.0, 0.0, 1.0]).unwrap();
    cont.set_unbounded().unwrap();
    let mut finger = Joint::prismatic("finger_joint", [0.0, 1.0, 0.0]).unwrap();
    finger.set_position_limits(0.0, 0.04).unwrap();
    add(
        "link0",
        "world",
        Joint::fixed("j0").unwrap(),
        [0.0, 0.0, 0.1],
        [0.0; 3],
    );
    add(
        "link1",
        "link0",
        rev("j1", [0.0, 0.0, 1.0], -2.9, 2.9),
        [0.0, 0.0, 0.333],
        [0.0; 3],
    );
    add(
        "link2",
        "link1",
        rev("j2", [0.0, 0.0, 1.0], -1.76, 1.76),
        [0.0; 3],
        [-FRAC_PI_2, 0.0, 0.0],
    );
    add(
        "link3",
        "link2",
        cont,
        [0.0, -0.316, 0.0],
        [FRAC_PI_2, 0.0, 0.0],
    );
    add(
        "link4",
        "link3",
        rev("j4", [0.0, 0.0, 1.0], -3.07, -0.07),
        [0.0825, 0.0, 0.0],
        [FRAC_PI_2, 0.0, 0.0],
    );
    add(
        "link5",
        "link4",
        rev("j5", [0.0, 0.0, 1.0], -2.9, 2.9),
        [-0.0825, 0.384, 0.0],
        [-FRAC_PI_2, 0.0, 0.0],
    );
    add(
        "link6",
        "link5",
        rev("j6", [0.0, 0.0, 1.0], -0.0175, 3.75),
        [0.0; 3],
        [FRAC_PI_2, 0.0, 0.0],
    );
    add(
        "link7",
        "link6",
        rev("j7", [0.0, 0.6, 0.8], -2.9, 2.9),
        [0.088, 0.0, 0.0],
        [FRAC_PI_2, 0.0, 0.0],
    );
    add(
        "tool",
        "link7",
        Joint::fixed("tool_joint").unwrap(),
        [0.0, 0.0, 0.107],
        [0.0, 0.0, -FRAC_PI_4],
    );
    if with_finger {
        add("finger", "link7", finger, [0.0, 0.0, 0.1], [0.0; 3]);
    }
    if with_mast {
        add(
            "mast",
            "link0",
            rev("mast_joint", [0.0, 0.0, 1.0], -1.0, 1.0),
            [0.2, 0.0, 0.0],
            [0.0; 3],
        );
    }
    t.compile().unwrap()
}

fn fk(model: &Model, q: &[f64], body: FrameId) -> Pose {
    let mut ws = model.workspace();
    *model.forward_kinematics(&mut ws, q).unwrap().pose(body)
}

fn within_limits(model: &Model, q: &[f64]) -> bool {
    q.iter()
        .enumerate()
        .all(|(k, v)| *v >= model.lower_limits()[k] && *v <= model.upper_limits()[k])
}

/// Round trips from `q0`; returns the success rate. Checks every claimed success, every
/// returned error norm and the limits.
fn round_trips(model: &Model, body: &str, alg: Algorithm, n: usize, seed: u64, w: Weights) -> f64 {
    let b = model.frame(body).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let q0 = model.home_configuration();
    let mut ik = NumericSolver::with_defaults(model.clone(), alg).unwrap();
    let mut sol = IkSolution::new(model.nq());
    let mut ok = 0;
    for _ in 0..n {
        let q = model.random_configuration(&mut rng);
        let target = fk(model, &q, b);
        ik.solve_into(b, &target, &w, &q0, &mut sol).unwrap();
        let (r, out) = (&sol.report, &sol.config);
        let err = pose_error_norm(&target, &fk(model, out, b), &w);
        assert!(
            (err - r.pose_error_norm).abs() < 1e-9,
            "reported {} vs {err}",
            r.pose_error_norm
        );
        assert_eq!(
            r.status == IkStatus::Success,
            err < 1e-6,
            "status {:?} for error {err}",
            r.status
        );
        assert!(within_limits(model, out), "limits violated: {out:?}");
        assert!(r.iterations <= 1500);
        if r.status == IkStatus::Success {
            assert_eq!(r.exit_flag, ExitFlag::LocalMinimumFound);
            ok += 1;
        }
    }
    ok as f64 / n as f64
}

// --- round trips -----------------------------------------------------------------------------

#[test]
fn mover6_bfgs_round_trips() {
    let rate = round_trips(&mover6(), "link6", Algorithm::Bfgs, 3000, 11, Weights::ONES);
    // The target is 99.9 %; the 10,000-pose figure is in docs/ik-numeric.md.
    assert!(rate >= 0.998, "success rate {rate}");
}

#[test]
fn mover6_lm_round_trips() {
    let rate = round_trips(
        &mover6(),
        "link6",
        Algorithm::LevenbergMarquardt,
        1000,
        12,
        Weights::ONES,
    );
    assert!(rate >= 0.97, "success rate {rate}");
}

/// The Mover6 with every limit at +-pi: the peer-bench kit's description
/// (`../shared/peer-bench/mover6.urdf`).
fn mover6_pi_limits() -> Model {
    let mut t = armlab::robots::mover6().unwrap();
    for i in 0..t.num_bodies() {
        let body = t.bodies()[i].name().to_string();
        let mut j = t.bodies()[i].joint().clone();
        if j.position_limits()[0].is_finite() && j.position_limits()[0] < j.position_limits()[1] {
            j.set_position_limits(-std::f64::consts::PI, std::f64::consts::PI)
                .unwrap();
            t.replace_joint(&body, j).unwrap();
        }
    }
    t.compile().unwrap()
}

#[test]
fn the_kits_hard_poses_are_solved_from_zero() {
    // Configurations of peer-bench kit poses (q ~ U(+-pi), fixed seed; rounded here) that the
    // solvers failed from q = 0 before the BFGS stall test and the longer polish: a BFGS run
    // creeping for all 1500 iterations, or runs ending at ~1e-5 near a solution with the wrist
    // centre almost on axis 1. Rounded, most of them are solved by the old code too; the last
    // one is not (BFGS: 33 restarts ending at 9e-6), so the test fails without the changes.
    let qs: [[f64; 6]; 8] = [
        [-0.373, 1.061, -3.019, -1.706, -3.091, -1.974],
        [2.513, 2.841, 3.006, 3.072, 2.319, -1.647],
        [1.693, 1.412, 1.078, -1.318, 1.082, -0.176],
        [0.811, 3.048, 1.287, 2.614, 2.28, -2.019],
        [1.514, 2.332, -0.541, 1.466, 2.41, -2.605],
        [-2.857, -1.698, 2.769, -2.902, -1.866, -1.588],
        [-2.897, -0.902, 2.143, -1.995, 0.71, -2.904],
        [1.5669, 1.5663, 0.9042, -2.7496, 1.3619, 0.8344],
    ];
    let model = mover6_pi_limits();
    assert!(model
        .upper_limits()
        .iter()
        .all(|u| *u == std::f64::consts::PI));
    let b = model.frame("link6").unwrap();
    let zero = [0.0; 6];
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let mut ik = NumericSolver::with_defaults(model.clone(), alg).unwrap();
        for q in &qs {
            let target = fk(&model, q, b);
            let sol = ik.solve(b, &target, &Weights::ONES, &zero).unwrap();
            let err = pose_error_norm(&target, &fk(&model, &sol.config, b), &Weights::ONES);
            assert_eq!(
                sol.report.status,
                IkStatus::Success,
                "{alg:?} {q:?}: {:?}",
                sol.report
            );
            assert!(err < 1e-6, "{alg:?} {q:?}: error {err}");
            assert!(within_limits(&model, &sol.config));
        }
    }
}

#[test]
fn the_handover_keeps_the_budget_and_an_honest_status() {
    // BFGS (LM) hands over to Gauss-Newton below PoseErrorNorm 0.4 (0.05) and resumes when
    // that fails:
    // whatever the iteration budget (cut inside the BFGS run, the handover's polish or the
    // resumed run), the iterations stay within it, a success is one by FK, and the reported
    // error is the answer's.
    let model = mover6_pi_limits();
    let b = model.frame("link6").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let targets: Vec<Pose> = (0..40)
        .map(|_| fk(&model, &model.random_configuration(&mut rng), b))
        .collect();
    let zero = [0.0; 6];
    let algs = [Algorithm::Bfgs, Algorithm::LevenbergMarquardt];
    for (alg, max_iterations) in algs
        .into_iter()
        .flat_map(|a| [1, 5, 12, 20, 40, 1500].map(|m| (a, m)))
    {
        let p = IkParams {
            max_iterations,
            ..IkParams::for_algorithm(alg)
        };
        let mut ik = NumericSolver::new(model.clone(), alg, p).unwrap();
        let mut ok = 0;
        for t in &targets {
            let sol = ik.solve(b, t, &Weights::ONES, &zero).unwrap();
            let r = &sol.report;
            assert!(
                r.iterations <= max_iterations,
                "{alg:?} {max_iterations}: {r:?}"
            );
            let err = pose_error_norm(t, &fk(&model, &sol.config, b), &Weights::ONES);
            assert!((err - r.pose_error_norm).abs() < 1e-12, "{r:?}: {err}");
            assert!(within_limits(&model, &sol.config));
            if r.status == IkStatus::Success {
                assert!(err < 1e-6);
                assert_eq!(r.exit_flag, ExitFlag::LocalMinimumFound);
                ok += 1;
            }
        }
        if max_iterations == 1500 {
            assert_eq!(ok, targets.len());
        }
    }
}

#[test]
fn a_redundant_arm_from_zero_leaves_its_bounds_and_keeps_the_budget() {
    // The Panda-like arm from q = 0 clamped into its limits: joint 4 onto its upper bound
    // (the arm stretched out), joint 6 onto its lower. With the toolbox's active set (a bound
    // is dropped only once its multiplier exceeds 2 |H g|) and first step (H = I), 168 of
    // these 400 first runs succeeded and the solves took 48,339 iterations with restarts;
    // with armlab's rules for redundant problems (drop at once, first step at most 1.5 rad,
    // handover below 0.2, bound stall test) 248 and 31,199.
    let model = urdf_like_arm();
    let b = model.frame("tool").unwrap();
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    let q0: Vec<f64> = (0..model.nq())
        .map(|k| 0.0f64.clamp(lo[k], hi[k]))
        .collect();
    assert_eq!(q0[model.joint_index("j4").unwrap()], -0.07);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let targets: Vec<Pose> = (0..400)
        .map(|_| fk(&model, &model.random_configuration(&mut rng), b))
        .collect();
    let check = |t: &Pose, sol: &IkSolution| {
        let err = pose_error_norm(t, &fk(&model, &sol.config, b), &Weights::ONES);
        assert!((err - sol.report.pose_error_norm).abs() < 1e-12);
        assert!(within_limits(&model, &sol.config));
        assert_eq!(sol.report.status == IkStatus::Success, err < 1e-6);
        err < 1e-6
    };
    let first = targets
        .iter()
        .filter(|t| {
            check(
                t,
                &solve_without_restarts(&model, Algorithm::Bfgs, b, t, &q0),
            )
        })
        .count();
    assert!(first >= 220, "first runs that succeed: {first} of 400");
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    let mut iterations = 0;
    for t in &targets {
        let sol = ik.solve(b, t, &Weights::ONES, &q0).unwrap();
        assert!(check(t, &sol), "{:?}", sol.report);
        iterations += sol.report.iterations;
    }
    assert!(iterations <= 40_000, "{iterations} iterations");
    // Whatever the budget (cut in a run, in the handover's polish or in the resumed run), the
    // iterations stay within it and the status is the answer's.
    for max_iterations in [1, 5, 12, 20, 40] {
        let p = IkParams {
            max_iterations,
            ..IkParams::bfgs()
        };
        let mut ik = NumericSolver::new(model.clone(), Algorithm::Bfgs, p).unwrap();
        for t in &targets[..40] {
            let sol = ik.solve(b, t, &Weights::ONES, &q0).unwrap();
            assert!(sol.report.iterations <= max_iterations, "{:?}", sol.report);
            check(t, &sol);
        }
    }
}

#[test]
fn lab_task1_round_trips() {
    let model = armlab::robots::lab_task1().unwrap().compile().unwrap();
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let rate = round_trips(&model, "endeffector", alg, 1000, 13, Weights::ONES);
        assert!(rate >= 0.999, "{alg:?}: success rate {rate}");
    }
}

#[test]
fn urdf_like_arm_round_trips_and_keeps_side_branches() {
    let model = urdf_like_arm();
    assert_eq!(model.nq(), 9);
    let rate = round_trips(&model, "tool", Algorithm::Bfgs, 500, 14, Weights::ONES);
    assert!(rate >= 0.99, "BFGS: success rate {rate}");
    let rate = round_trips(
        &model,
        "tool",
        Algorithm::LevenbergMarquardt,
        500,
        14,
        Weights::ONES,
    );
    assert!(rate >= 0.97, "LM: success rate {rate}");
    // The finger and the mast are off the tool's path: they keep the initial guess, also
    // through random restarts (a far target forces restarts).
    let tool = model.frame("tool").unwrap();
    let fi = model.joint_index("finger_joint").unwrap();
    let mi = model.joint_index("mast_joint").unwrap();
    let mut q0 = model.home_configuration();
    q0[fi] = 0.03;
    q0[mi] = -0.7;
    let far = pose_from_xyz_rpy([3.0, 0.0, 0.0], [0.0; 3]);
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    let mut p = ik.params().clone();
    p.max_iterations = 300;
    ik.set_params(p).unwrap();
    let sol = ik.solve(tool, &far, &Weights::ONES, &q0).unwrap();
    assert!(sol.report.num_random_restarts > 0);
    assert_eq!(sol.config[fi], 0.03);
    assert_eq!(sol.config[mi], -0.7);
}

#[test]
fn seven_and_eight_joint_models_round_trip() {
    // 7 and 8 configuration entries run on fixed-size buffers, 9 on dynamic ones: the same
    // arm solves alike through each (every success checked by FK in `round_trips`).
    for (finger, mast, nq) in [(false, false, 7), (true, false, 8), (true, true, 9)] {
        let model = urdf_like_arm_with(finger, mast);
        assert_eq!(model.nq(), nq);
        for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
            let rate = round_trips(&model, "tool", alg, 200, 15, Weights::ONES);
            assert!(rate >= 0.97, "{nq} joints, {alg:?}: success rate {rate}");
        }
    }
}

#[test]
fn continuous_joints_round_trip_without_overflow() {
    // The lab URDF as it is: six continuous joints.
    let model = armlab::robots::mover6_description()
        .unwrap()
        .compile()
        .unwrap();
    assert!(model.lower_limits().iter().all(|l| l.is_infinite()));
    let b = model.frame("link6").unwrap();
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut ok = 0;
    let n = 300;
    for _ in 0..n {
        let q: Vec<f64> = (0..6).map(|_| rng.random_range(-3.0..3.0)).collect();
        let target = fk(&model, &q, b);
        // A far-off initial guess: restarts sample a 2 pi window around it.
        let q0 = [100.0; 6];
        let sol = ik.solve(b, &target, &Weights::ONES, &q0).unwrap();
        // Finite; no wrapping (angle policy is the caller's): FK decides.
        assert!(sol.config.iter().all(|v| v.is_finite()));
        let err = pose_error_norm(&target, &fk(&model, &sol.config, b), &Weights::ONES);
        assert_eq!(err < 1e-6, sol.report.status == IkStatus::Success);
        if sol.report.status == IkStatus::Success {
            ok += 1;
        }
    }
    assert!(ok as f64 / n as f64 >= 0.99, "{ok}/{n}");
}

// --- the lab, limits, honesty ----------------------------------------------------------------

#[test]
fn lab_task4_flow_succeeds() {
    // Random configuration, target from FK, solve from home with the lab's weights.
    let model = mover6();
    let b = model.frame("link6").unwrap();
    let w = Weights::new([0.25, 0.25, 0.25, 1.0, 1.0, 1.0]).unwrap();
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    for seed in 0..50 {
        let q_rand = model.random_configuration_seeded(seed);
        let target = fk(&model, &q_rand, b);
        let sol = ik
            .solve(b, &target, &w, &model.home_configuration())
            .unwrap();
        assert_eq!(
            sol.report.status,
            IkStatus::Success,
            "seed {seed}: {:?}",
            sol.report
        );
        assert_eq!(sol.report.exit_flag, ExitFlag::LocalMinimumFound);
        let err = pose_error_norm(&target, &fk(&model, &sol.config, b), &w);
        assert!(err < 1e-6);
        assert!(within_limits(&model, &sol.config));
    }
}

#[test]
fn unreachable_target_is_best_available_with_its_true_error() {
    let model = mover6();
    let b = model.frame("link6").unwrap();
    // 2 m from the base: the arm reaches about 0.6 m.
    let target = pose_from_xyz_rpy([2.0, 0.0, 0.5], [0.0; 3]);
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let mut p = IkParams::for_algorithm(alg);
        p.max_iterations = 400;
        let mut ik = NumericSolver::new(model.clone(), alg, p).unwrap();
        let sol = ik
            .solve(b, &target, &Weights::ONES, &model.home_configuration())
            .unwrap();
        assert_eq!(sol.report.status, IkStatus::BestAvailable);
        let err = pose_error_norm(&target, &fk(&model, &sol.config, b), &Weights::ONES);
        assert!((err - sol.report.pose_error_norm).abs() < 1e-9);
        // At least the distance beyond the reach: |p_d| - 0.75 m is a safe lower bound.
        assert!(err > 2.06 - 0.75, "{err}");
        assert!(sol.report.num_random_restarts > 0);
        assert!(sol.report.iterations <= 400);
        assert!(within_limits(&model, &sol.config));
    }
}

#[test]
fn a_target_beyond_a_limit_ends_on_the_limit() {
    // One revolute joint about z with limits [0, 0.5], a unit link along x. The target is the
    // pose at q = 1.0: the best within the limits is q = 0.5 exactly.
    let model = one_joint_arm(0.0, 0.5);
    let tipf = model.frame("tip").unwrap();
    let target = fk(&model, &[1.0], tipf);
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let mut ik = NumericSolver::with_defaults(model.clone(), alg).unwrap();
        let sol = ik.solve(tipf, &target, &Weights::ONES, &[0.1]).unwrap();
        assert_eq!(sol.config[0], 0.5, "{alg:?}");
        assert_eq!(sol.report.status, IkStatus::BestAvailable);
        // Error at q = 0.5: rotation 0.5 rad about z and chord 2 sin(0.25) -> by hand.
        let want = (0.25f64 + (2.0 * 0.25f64.sin()).powi(2)).sqrt();
        assert!((sol.report.pose_error_norm - want).abs() < 1e-9);
        // Without limits the same solver finds q = 1.
        let mut p = ik.params().clone();
        p.enforce_joint_limits = false;
        ik.set_params(p).unwrap();
        let sol = ik.solve(tipf, &target, &Weights::ONES, &[0.1]).unwrap();
        assert_eq!(sol.report.status, IkStatus::Success);
        assert!((sol.config[0] - 1.0).abs() < 1e-6);
    }
}

/// One revolute joint about z with limits `[lo, hi]` and a unit link along x, ending in `tip`.
fn one_joint_arm(lo: f64, hi: f64) -> Model {
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut j = Joint::revolute("j", [0.0, 0.0, 1.0]).unwrap();
    j.set_position_limits(lo, hi).unwrap();
    let mut b = RigidBody::new("link").unwrap();
    b.set_joint(j);
    t.add_body(b, "base").unwrap();
    let mut tip = RigidBody::new("tip").unwrap();
    let mut f = Joint::fixed("tipj").unwrap();
    f.set_transforms(
        pose_from_xyz_rpy([1.0, 0.0, 0.0], [0.0; 3]),
        Pose::identity(),
    );
    tip.set_joint(f);
    t.add_body(tip, "link").unwrap();
    t.compile().unwrap()
}

/// One solve by `alg` with its default parameters but no random restarts (so the run itself
/// must reach the answer).
fn solve_without_restarts(
    model: &Model,
    alg: Algorithm,
    body: FrameId,
    target: &Pose,
    guess: &[f64],
) -> IkSolution {
    let mut p = IkParams::for_algorithm(alg);
    p.allow_random_restart = false;
    let mut ik = NumericSolver::new(model.clone(), alg, p).unwrap();
    ik.solve(body, target, &Weights::ONES, guess).unwrap()
}

#[test]
#[allow(clippy::approx_constant)] // 3.1416 and 3.14159 are meant: limits as URDFs write them
fn a_joint_with_a_full_turn_of_limits_is_searched_as_continuous() {
    // From q = 3.0 the target at q = -3.0 is 0.28 rad further up, across +pi: a search that
    // holds the bound ends on it (a KKT point); limits spanning a full turn let it cross, and
    // the answer is turned back into the limits. Without restarts, so the run itself must do it.
    // With limits [0, 2 pi], from 0.5 to 6.0: 0.78 rad down, across 0.
    use std::f64::consts::PI;
    let cases = [
        (-PI, PI, 3.0, -3.0),
        (-3.1416, 3.1416, 3.0, -3.0),
        (-3.14159, 3.14159, 3.0, -3.0),
        (0.0, 2.0 * PI, 0.5, 6.0),
    ];
    for (lo, hi, guess, want) in cases {
        let model = one_joint_arm(lo, hi);
        let tipf = model.frame("tip").unwrap();
        let target = fk(&model, &[want], tipf);
        for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
            let sol = solve_without_restarts(&model, alg, tipf, &target, &[guess]);
            let tag = format!("{alg:?} [{lo}, {hi}]");
            assert_eq!(
                sol.report.status,
                IkStatus::Success,
                "{tag}: {:?}",
                sol.report
            );
            assert_eq!(sol.report.num_random_restarts, 0, "{tag}");
            assert!(
                within_limits(&model, &sol.config),
                "{tag}: {:?}",
                sol.config
            );
            let err = pose_error_norm(&target, &fk(&model, &sol.config, tipf), &Weights::ONES);
            assert!(err < 1e-6, "{tag}: {err}");
            assert!(
                (sol.config[0] - want).abs() < 1e-6,
                "{tag}: {:?}",
                sol.config
            );
        }
    }
    // Limits short of a full turn (by more than the slack) are bounds: the search ends on one.
    let model = one_joint_arm(-3.1, 3.1);
    let tipf = model.frame("tip").unwrap();
    let target = fk(&model, &[-3.0], tipf);
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let sol = solve_without_restarts(&model, alg, tipf, &target, &[3.0]);
        assert_eq!(sol.report.status, IkStatus::BestAvailable, "{alg:?}");
        assert_eq!(sol.config[0], 3.1, "{alg:?}");
    }
}

/// Limits wider than a turn (a UR arm's `+-2 pi`): of the two equivalents of the answer within
/// the limits, the one nearest the initial guess, so that a solve started from the last answer
/// along a path does not jump a turn (a joint commanded through 2 pi).
#[test]
fn limits_wider_than_a_turn_answer_the_equivalent_nearest_the_guess() {
    use std::f64::consts::PI;
    let model = one_joint_arm(-2.0 * PI, 2.0 * PI);
    let tipf = model.frame("tip").unwrap();
    // (target angle, guess, answer). From 6.0 towards 0.5 the run goes up across 2 pi to
    // 6.78, beyond the limit: of its equivalents within the limits, 0.5 (5.5 from the guess)
    // and 0.5 - 2 pi (11.8), the first; likewise downwards. Inside the limits the run's own
    // answer is the nearest.
    for (angle, guess, want) in [
        (0.5, 6.0, 0.5),
        (-0.5, -6.0, -0.5),
        (3.0, 2.5, 3.0),
        (3.0, -2.5, 3.0 - 2.0 * PI),
    ] {
        let target = fk(&model, &[angle], tipf);
        for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
            let sol = solve_without_restarts(&model, alg, tipf, &target, &[guess]);
            let tag = format!("{alg:?} from {guess}");
            assert_eq!(sol.report.status, IkStatus::Success, "{tag}");
            assert!(
                (sol.config[0] - want).abs() < 1e-6,
                "{tag}: {:?}",
                sol.config
            );
        }
    }
}

#[test]
fn initial_guess_outside_the_limits_is_clamped_and_reported() {
    let model = mover6();
    let b = model.frame("link6").unwrap();
    let target = fk(&model, &[0.2, 0.1, -0.3, 0.4, 0.5, 0.6], b);
    let mut q0 = model.home_configuration();
    q0[1] = 3.0; // joint2's upper limit is 60 degrees
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    let sol = ik.solve(b, &target, &Weights::ONES, &q0).unwrap();
    assert_eq!(
        sol.warnings,
        [IkWarning::InitialGuessClamped {
            index: 1,
            given: 3.0,
            clamped: 60f64.to_radians()
        }]
    );
    assert_eq!(sol.report.status, IkStatus::Success);
    assert!(within_limits(&model, &sol.config));
}

#[test]
fn position_only_and_orientation_only() {
    let model = mover6();
    let b = model.frame("link6").unwrap();
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let home = model.home_configuration();
    for _ in 0..100 {
        let q = model.random_configuration(&mut rng);
        let reached = fk(&model, &q, b);
        // Same position, an orientation that is generally not reachable there.
        let odd = pose_from_xyz_rpy(
            reached.translation.vector.into(),
            [rng.random_range(-3.0..3.0), 1.2, -2.0],
        );
        let pos = Weights::new([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
        let sol = ik.solve(b, &odd, &pos, &home).unwrap();
        assert_eq!(sol.report.status, IkStatus::Success);
        let got = fk(&model, &sol.config, b);
        assert!((got.translation.vector - reached.translation.vector).norm() < 1e-6);

        let odd = pose_from_xyz_rpy([5.0, -5.0, 9.0], [0.0; 3]);
        let odd = Pose::from_parts(odd.translation, reached.rotation);
        let ori = Weights::new([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
        let sol = ik.solve(b, &odd, &ori, &home).unwrap();
        assert_eq!(sol.report.status, IkStatus::Success);
        let got = fk(&model, &sol.config, b);
        let r = got.rotation.matrix().transpose() * reached.rotation.matrix();
        assert!((r - nalgebra::Matrix3::identity()).abs().max() < 1e-6);
    }
}

#[test]
fn same_seed_same_answer_other_seed_other_restarts() {
    let model = mover6();
    let b = model.frame("link6").unwrap();
    let target = pose_from_xyz_rpy([1.0, 0.3, 0.2], [0.1, 0.2, 0.3]); // unreachable: restarts
    let solve = |seed: u64, warm_up: bool| {
        let mut p = IkParams::bfgs();
        p.max_iterations = 300;
        p.seed = seed;
        let mut ik = NumericSolver::new(model.clone(), Algorithm::Bfgs, p).unwrap();
        if warm_up {
            let other = pose_from_xyz_rpy([0.3, 0.0, 0.3], [0.0; 3]);
            ik.solve(b, &other, &Weights::ONES, &model.home_configuration())
                .unwrap();
        }
        ik.solve(b, &target, &Weights::ONES, &model.home_configuration())
            .unwrap()
    };
    let a = solve(7, false);
    let b2 = solve(7, true);
    assert!(a.report.num_random_restarts > 1);
    assert_eq!(a, b2, "same seed, same answer, whatever was solved before");
    let c = solve(8, false);
    assert_ne!(a.config, c.config);
}

#[test]
fn max_time_is_respected() {
    let model = urdf_like_arm();
    let tool = model.frame("tool").unwrap();
    let far = pose_from_xyz_rpy([3.0, 0.0, 0.0], [0.0; 3]);
    let mut p = IkParams::bfgs();
    p.max_iterations = usize::MAX; // only the clock can stop it
    p.max_time = Duration::from_millis(30);
    let mut ik = NumericSolver::new(model.clone(), Algorithm::Bfgs, p).unwrap();
    let t0 = Instant::now();
    let sol = ik
        .solve(tool, &far, &Weights::ONES, &model.home_configuration())
        .unwrap();
    let dt = t0.elapsed();
    assert_eq!(sol.report.status, IkStatus::BestAvailable);
    assert!(sol.report.num_random_restarts > 0);
    // Generous: the machine is shared; without MaxTime this would not stop for hours.
    assert!(dt < Duration::from_secs(2), "{dt:?}");
}

// --- bad input -------------------------------------------------------------------------------

#[test]
fn bad_input_is_a_typed_error() {
    let model = mover6();
    let b = model.frame("link6").unwrap();
    let home = model.home_configuration();
    let good = fk(&model, &home, b);
    let mut ik = NumericSolver::with_defaults(model.clone(), Algorithm::Bfgs).unwrap();
    let w = Weights::ONES;

    let mut nan = good;
    nan.translation.vector.x = f64::NAN;
    assert!(matches!(
        ik.solve(b, &nan, &w, &home),
        Err(Error::NonFinite { .. })
    ));

    let sheared = Pose::from_parts(
        good.translation,
        nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::identity() * 2.0),
    );
    assert!(matches!(
        ik.solve(b, &sheared, &w, &home),
        Err(Error::NotRigid { .. })
    ));
    let mut t = Tform::identity();
    t[(3, 0)] = 0.5;
    assert!(matches!(
        ik.solve_named("link6", &t, &[1.0; 6], &home),
        Err(Error::NotRigid { .. })
    ));

    assert!(ik
        .solve(b, &good, &Weights([1.0, -1.0, 1.0, 1.0, 1.0, 1.0]), &home)
        .is_err());
    assert!(ik.solve(b, &good, &Weights([0.0; 6]), &home).is_err());
    assert!(ik
        .solve(
            b,
            &good,
            &Weights([f64::NAN, 1.0, 1.0, 1.0, 1.0, 1.0]),
            &home
        )
        .is_err());

    assert!(matches!(
        ik.solve_named("nope", &Tform::identity(), &[1.0; 6], &home),
        Err(Error::UnknownBody { .. })
    ));
    let foreign = urdf_like_arm().frame("mast").unwrap(); // index 11 > mover6's frames
    assert!(matches!(
        ik.solve(foreign, &good, &w, &home),
        Err(Error::UnknownBody { .. })
    ));
    let base = model.frame("base_link").unwrap();
    assert!(matches!(
        ik.solve(base, &good, &w, &home),
        Err(Error::BaseNotABody(..))
    ));

    assert!(matches!(
        ik.solve(b, &good, &w, &home[..5]),
        Err(Error::ConfigLength {
            expected: 6,
            got: 5
        })
    ));
    let mut q_nan = home.clone();
    q_nan[2] = f64::NAN;
    assert!(matches!(
        ik.solve(b, &good, &w, &q_nan),
        Err(Error::NonFiniteConfig { .. })
    ));
    // An answer buffer of another size is resized, not refused.
    let mut short = IkSolution::new(4);
    ik.solve_into(b, &good, &w, &home, &mut short).unwrap();
    assert_eq!(short.config.len(), 6);

    let mut p = IkParams::bfgs();
    p.solution_tolerance = f64::NAN;
    assert!(NumericSolver::new(model.clone(), Algorithm::Bfgs, p).is_err());

    // A body with no moving joint between it and the base.
    let arm = urdf_like_arm();
    let mut ik = NumericSolver::with_defaults(arm.clone(), Algorithm::Bfgs).unwrap();
    let link0 = arm.frame("link0").unwrap();
    assert!(matches!(
        ik.solve(link0, &good, &w, &arm.home_configuration()),
        Err(Error::NoMovingJointToBody { .. })
    ));
}

// --- no allocation per solve -----------------------------------------------------------------

#[test]
fn solve_into_allocates_nothing() {
    // Fixed-size buffers (6 and 8 configuration entries) and dynamic ones (9).
    let models = [
        (mover6(), "link6"),
        (urdf_like_arm_with(true, false), "tool"),
        (urdf_like_arm(), "tool"),
    ];
    for (model, body) in models {
        let b = model.frame(body).unwrap();
        let q0 = model.home_configuration();
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let targets: Vec<Pose> = (0..100)
            .map(|_| fk(&model, &model.random_configuration(&mut rng), b))
            .chain(std::iter::once(pose_from_xyz_rpy(
                [3.0, 0.0, 0.0],
                [0.0; 3],
            )))
            .collect();
        let mut q0_out = q0.clone();
        q0_out[0] = 100.0; // clamped: a warning, still no allocation
        for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
            let mut p = IkParams::for_algorithm(alg);
            p.max_iterations = 500;
            let mut ik = NumericSolver::new(model.clone(), alg, p).unwrap();
            let mut out = IkSolution::new(model.nq());
            let before = allocations();
            let mut restarts = 0;
            for t in &targets {
                for guess in [&q0, &q0_out] {
                    ik.solve_into(b, t, &Weights::ONES, guess, &mut out)
                        .unwrap();
                    restarts += out.report.num_random_restarts;
                }
            }
            let after = allocations();
            assert!(restarts > 0);
            assert_eq!(
                after - before,
                0,
                "{body} {alg:?}: {} allocations",
                after - before
            );
        }
    }
}
