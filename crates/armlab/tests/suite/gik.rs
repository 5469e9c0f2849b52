//! Generalized IK: every constraint checked after the solve by the model's own forward
//! kinematics (never by the solver's violations alone), on random chains and on the Mover6;
//! aiming and bounds together; unsatisfiable sets; dead zones; bad input; the IkSolver route;
//! no allocation per solve.

use armlab::ik::gik::{
    Aiming, CartesianBounds, Constraint, ConstraintKind, ConstraintViolations, DistanceBounds,
    GikSolver, JointBounds, OrientationTarget, PoseTarget, PositionTarget,
};
use armlab::ik::{Algorithm, IkParams, IkSolution, IkSolver, IkStatus, Weights};
use armlab::spatial::{pose_from_xyz_rpy, rotm2quat, Pose};
use armlab::{Error, FrameId, Joint, Model, RigidBody, RigidBodyTree};
use nalgebra::{Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

use crate::alloc::allocations;

// --- robots and independent checks ----------------------------------------------------------

fn mover6() -> Arc<Model> {
    Arc::new(armlab::robots::mover6().unwrap().compile().unwrap())
}

/// A random serial chain of `n` revolute joints (random unit axes, offsets 0.1..0.3 m, random
/// rotations), limits [-pi, pi], plus a fixed tool; bodies `b0..b{n-1}`, `tool`.
fn random_chain(seed: u64, n: usize) -> Arc<Model> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut parent = "base".to_string();
    for i in 0..n {
        let axis = loop {
            let a: [f64; 3] = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ];
            if a.iter().map(|v| v * v).sum::<f64>() > 0.1 {
                break a;
            }
        };
        let mut j = Joint::revolute(format!("j{i}"), axis).unwrap();
        let xyz = [
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            rng.random_range(0.1..0.3),
        ];
        let rpy = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ];
        j.set_transforms(pose_from_xyz_rpy(xyz, rpy), Pose::identity());
        let mut b = RigidBody::new(format!("b{i}")).unwrap();
        b.set_joint(j);
        t.add_body(b, &parent).unwrap();
        parent = format!("b{i}");
    }
    let mut j = Joint::fixed("jtool").unwrap();
    j.set_transforms(
        pose_from_xyz_rpy([0.0, 0.05, 0.1], [0.3, 0.0, 0.2]),
        Pose::identity(),
    );
    let mut b = RigidBody::new("tool").unwrap();
    b.set_joint(j);
    t.add_body(b, &parent).unwrap();
    Arc::new(t.compile().unwrap())
}

/// The pose of `body` (base frame) at `q`, by the model's FK.
fn pose(model: &Model, q: &[f64], body: &str) -> Pose {
    let mut ws = model.workspace();
    let f = model.frame(body).unwrap();
    *model.forward_kinematics(&mut ws, q).unwrap().pose(f)
}

/// `body` relative to `reference` (None: the base).
fn rel(model: &Model, q: &[f64], body: &str, reference: Option<&str>) -> Pose {
    let b = pose(model, q, body);
    match reference {
        None => b,
        Some(r) => pose(model, q, r).inverse() * b,
    }
}

fn angle(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    // Through the quaternion: robust near 0, where acos((tr - 1)/2) can be NaN.
    nalgebra::UnitQuaternion::from_rotation_matrix(&(a * b.inverse())).angle()
}

/// Checks constraint `c` at `q` independently (FK, plain geometry) within `slack`.
fn holds(model: &Model, q: &[f64], c: &Constraint, slack: f64) -> Result<(), String> {
    let ok = |what: &str, v: f64, lim: f64| {
        if v <= lim + slack {
            Ok(())
        } else {
            Err(format!("{what}: {v} > {lim}"))
        }
    };
    match c {
        Constraint::PoseTarget(p) => {
            let x = rel(model, q, &p.end_effector, p.reference_body.as_deref());
            ok(
                "pose angle",
                angle(&x.rotation, &p.target_transform.rotation),
                p.orientation_tolerance,
            )?;
            ok(
                "pose distance",
                (x.translation.vector - p.target_transform.translation.vector).norm(),
                p.position_tolerance,
            )
        }
        Constraint::PositionTarget(p) => {
            let x = rel(model, q, &p.end_effector, p.reference_body.as_deref());
            ok(
                "position",
                (x.translation.vector - Vector3::from(p.target_position)).norm(),
                p.position_tolerance,
            )
        }
        Constraint::OrientationTarget(o) => {
            let x = rel(model, q, &o.end_effector, o.reference_body.as_deref());
            let [w, i, j, k] = o.target_orientation;
            let t =
                nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, i, j, k))
                    .to_rotation_matrix();
            ok(
                "orientation",
                angle(&x.rotation, &t),
                o.orientation_tolerance,
            )
        }
        Constraint::Aiming(a) => {
            let e = pose(model, q, &a.end_effector);
            let point = match &a.reference_body {
                None => Vector3::from(a.target_point),
                Some(r) => {
                    (pose(model, q, r) * nalgebra::Point3::from(Vector3::from(a.target_point)))
                        .coords
                }
            };
            let z = e.rotation * Vector3::z();
            let u = point - e.translation.vector;
            ok("aiming angle", z.angle(&u), a.angular_tolerance)
        }
        Constraint::CartesianBounds(cb) => {
            let e = pose(model, q, &cb.end_effector);
            let r = match &cb.reference_body {
                None => Pose::identity(),
                Some(r) => pose(model, q, r),
            };
            let p = ((r * cb.target_transform).inverse() * e).translation.vector;
            for i in 0..3 {
                let [lo, hi] = cb.bounds[i];
                ok("cartesian below", lo - p[i], 0.0)?;
                ok("cartesian above", p[i] - hi, 0.0)?;
            }
            Ok(())
        }
        Constraint::DistanceBounds(d) => {
            let e = pose(model, q, &d.end_effector).translation.vector;
            let r = match &d.reference_body {
                None => Vector3::zeros(),
                Some(r) => pose(model, q, r).translation.vector,
            };
            let dist = (e - r).norm();
            ok("distance below", d.bounds[0] - dist, 0.0)?;
            ok("distance above", dist - d.bounds[1], 0.0)
        }
        Constraint::JointBounds(j) => {
            for (k, v) in q.iter().enumerate() {
                ok("joint below", j.bounds[k][0] - v, 0.0)?;
                ok("joint above", v - j.bounds[k][1], 0.0)?;
            }
            Ok(())
        }
    }
}

/// Constraints that a known configuration `q_true` meets (by construction, from its FK).
fn constraints_met_by(model: &Model, q_true: &[f64], rng: &mut ChaCha8Rng) -> Vec<Constraint> {
    let n = model.nq();
    let mid = format!("b{}", n / 2);
    let tool = rel(model, q_true, "tool", None);
    let tool_in_mid = rel(model, q_true, "tool", Some(&mid));
    let b = |v: f64, h: f64| [v - h, v + h];
    let mut pose_t = PoseTarget::new("tool");
    pose_t.reference_body = Some(mid.clone());
    pose_t.target_transform = tool_in_mid;
    let mut pos = PositionTarget::new("tool");
    pos.target_position = tool.translation.vector.into();
    pos.position_tolerance = 1e-3;
    let mut ori = OrientationTarget::new("tool");
    ori.target_orientation = rotm2quat(tool.rotation.matrix());
    ori.orientation_tolerance = 1e-3;
    // A point 0.4 m down the tool's z axis, given in the mid body's frame.
    let mut aim = Aiming::new("tool");
    let p_world = tool * nalgebra::Point3::new(0.0, 0.0, 0.4);
    let mid_pose = rel(model, q_true, &mid, None);
    aim.reference_body = Some(mid.clone());
    aim.target_point = (mid_pose.inverse() * p_world).coords.into();
    aim.angular_tolerance = 0.01;
    // A 2 cm box about the tool's origin in a random frame of the base.
    let frame = pose_from_xyz_rpy(
        [rng.random_range(-0.2..0.2), 0.1, -0.1],
        [rng.random_range(-1.0..1.0), 0.5, -0.3],
    );
    let p_f = (frame.inverse() * tool).translation.vector;
    let mut cart = CartesianBounds::new("tool");
    cart.target_transform = frame;
    cart.bounds = [b(p_f.x, 0.01), b(p_f.y, 0.01), b(p_f.z, 0.01)];
    let dist = (tool.translation.vector - mid_pose.translation.vector).norm();
    let mut db = DistanceBounds::new("tool");
    db.reference_body = Some(mid.clone());
    db.bounds = b(dist, 0.005);
    let mut jb = JointBounds::new(model);
    jb.bounds = q_true.iter().map(|v| b(*v, 0.8)).collect();
    vec![
        pose_t.into(),
        pos.into(),
        ori.into(),
        aim.into(),
        cart.into(),
        db.into(),
        jb.into(),
    ]
}

// --- every constraint on random chains -------------------------------------------------------

#[test]
fn every_constraint_holds_after_the_solve_on_random_chains() {
    for seed in 0..6u64 {
        let model = random_chain(seed, 6 + (seed as usize % 2));
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let q_true: Vec<f64> = (0..model.nq())
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
        let all = constraints_met_by(&model, &q_true, &mut rng);
        // Each constraint alone (with the joint bounds), then every one together.
        let mut sets: Vec<Vec<Constraint>> = all[..6]
            .iter()
            .map(|c| vec![c.clone(), all[6].clone()])
            .collect();
        sets.push(all.clone());
        for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
            let mut p = IkParams::for_algorithm(alg);
            p.seed = seed;
            let mut gik = GikSolver::new(model.clone(), alg, p).unwrap();
            for set in &sets {
                let (sol, v) = gik
                    .solve_constraints(set, &model.home_configuration())
                    .unwrap();
                let kinds: Vec<_> = set.iter().map(|c| c.kind().as_str()).collect();
                assert_eq!(
                    sol.report.status,
                    IkStatus::Success,
                    "seed {seed} {alg:?} {kinds:?}: {:?} {:?}",
                    sol.report,
                    v
                );
                assert_eq!(v.len(), set.len());
                for (c, viol) in set.iter().zip(v.as_slice()) {
                    assert_eq!(viol.kind, c.kind());
                    holds(&model, &sol.config, c, 1e-6)
                        .unwrap_or_else(|e| panic!("seed {seed} {alg:?} {kinds:?}: {e}"));
                    assert!(viol.violation < 1e-6, "{viol:?}");
                }
            }
        }
    }
}

// --- aiming and bounds together on the Mover6 -------------------------------------------------

#[test]
fn aiming_and_bounds_together_on_the_mover6() {
    let model = mover6();
    let point = [0.5, 0.2, 0.05];
    let mut aim = Aiming::new("link6");
    aim.target_point = point;
    aim.angular_tolerance = 0.02;
    let mut boxed = CartesianBounds::new("link6");
    boxed.bounds = [[0.15, 0.25], [-0.05, 0.05], [0.35, 0.45]];
    let mut jb = JointBounds::new(&model);
    jb.bounds[0] = [-0.5, 0.5];
    let set: Vec<Constraint> = vec![aim.into(), boxed.into(), jb.into()];
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let mut gik = GikSolver::new(model.clone(), alg, IkParams::for_algorithm(alg)).unwrap();
        let (sol, v) = gik
            .solve_constraints(&set, &model.home_configuration())
            .unwrap();
        assert_eq!(
            sol.report.status,
            IkStatus::Success,
            "{alg:?} {:?}",
            sol.report
        );
        // By FK: the z axis points at the point within 0.02 rad, the origin is in the box.
        let e = pose(&model, &sol.config, "link6");
        let z = e.rotation * Vector3::z();
        let u = Vector3::from(point) - e.translation.vector;
        assert!(z.angle(&u) <= 0.02 + 1e-6, "{alg:?}: {}", z.angle(&u));
        let p = e.translation.vector;
        assert!((0.15 - 1e-6..=0.25 + 1e-6).contains(&p.x), "{p:?}");
        assert!((-0.05 - 1e-6..=0.05 + 1e-6).contains(&p.y), "{p:?}");
        assert!((0.35 - 1e-6..=0.45 + 1e-6).contains(&p.z), "{p:?}");
        assert!((-0.5..=0.5).contains(&sol.config[0]));
        let lo = model.lower_limits();
        let hi = model.upper_limits();
        for k in 0..6 {
            assert!(sol.config[k] >= lo[k] && sol.config[k] <= hi[k]);
        }
        assert!(v.max() < 1e-6, "{v:?}");
    }
}

// --- unsatisfiable sets -------------------------------------------------------------------------

#[test]
fn two_targets_that_disagree_meet_halfway_as_best_available() {
    // Two position targets 4 cm apart with equal weights: the least-squares optimum is the
    // midpoint, each violation half the gap (2 cm), by hand.
    let model = mover6();
    let q = [0.3, 0.2, -0.4, 0.5, 0.6, -0.7];
    let p = pose(&model, &q, "link6").translation.vector;
    let mut a = PositionTarget::new("link6");
    a.target_position = (p + Vector3::new(0.02, 0.0, 0.0)).into();
    let mut b = PositionTarget::new("link6");
    b.target_position = (p - Vector3::new(0.02, 0.0, 0.0)).into();
    let set: Vec<Constraint> = vec![a.into(), b.into()];
    let mut params = IkParams::bfgs();
    params.max_iterations = 300;
    let mut gik = GikSolver::new(model.clone(), Algorithm::Bfgs, params).unwrap();
    let (sol, v) = gik.solve_constraints(&set, &q).unwrap();
    assert_eq!(sol.report.status, IkStatus::BestAvailable);
    assert_eq!(sol.report.status.as_str(), "best available");
    for viol in v.as_slice() {
        assert_eq!(viol.kind, ConstraintKind::PositionTarget);
        assert!((viol.violation - 0.02).abs() < 1e-6, "{v:?}");
    }
    // pose_error_norm = |W r| over both: sqrt(2) * 0.02.
    assert!((sol.report.pose_error_norm - 0.02 * 2f64.sqrt()).abs() < 1e-6);
    let reached = pose(&model, &sol.config, "link6").translation.vector;
    assert!((reached - p).norm() < 1e-6);
}

#[test]
fn an_unreachable_point_is_best_available_with_its_violation() {
    let model = mover6();
    let mut far = PositionTarget::new("link6");
    far.target_position = [3.0, 0.0, 0.2];
    let mut params = IkParams::bfgs();
    params.max_iterations = 400;
    let mut gik = GikSolver::new(model.clone(), Algorithm::Bfgs, params).unwrap();
    let (sol, v) = gik
        .solve_constraints(&[far.into()], &model.home_configuration())
        .unwrap();
    assert_eq!(sol.report.status, IkStatus::BestAvailable);
    assert!(sol.report.num_random_restarts > 0);
    // The violation is the distance the model's FK reports, and at least 3 m minus the reach
    // (the sum of the link lengths from joint 2: 0.19 + 0.06 + 0.29 + 0.055 < 0.6 m above 0.1925).
    let reached = pose(&model, &sol.config, "link6").translation.vector;
    let miss = (reached - Vector3::new(3.0, 0.0, 0.2)).norm();
    assert!((v[0].violation - miss).abs() < 1e-9);
    assert!(v[0].violation > 3.0 - 0.7);
}

#[test]
fn a_target_outside_the_joint_bounds_box_is_best_available() {
    let model = mover6();
    let q = [0.3, 0.2, -0.4, 0.5, 0.6, -0.7];
    let mut t = PoseTarget::new("link6");
    t.target_transform = pose(&model, &q, "link6");
    let mut jb = JointBounds::new(&model);
    jb.bounds[0] = [-1.0, -0.5]; // joint 1 cannot reach 0.3
    let mut params = IkParams::bfgs();
    params.max_iterations = 300;
    let mut gik = GikSolver::new(model.clone(), Algorithm::Bfgs, params).unwrap();
    let (sol, v) = gik
        .solve_constraints(&[t.into(), jb.into()], &model.home_configuration())
        .unwrap();
    assert_eq!(sol.report.status, IkStatus::BestAvailable);
    assert!(v[0].violation > 1e-3);
    assert_eq!(v[1].violation, 0.0); // box bounds are never left
    assert!((-1.0..=-0.5).contains(&sol.config[0]));
}

// --- dead zones ------------------------------------------------------------------------------------

#[test]
fn a_target_within_tolerance_has_violation_zero() {
    let model = mover6();
    let q0 = model.home_configuration();
    let here = pose(&model, &q0, "link6");
    // 3 mm and 0.02 rad away, tolerances 5 mm and 0.03 rad: met at the initial guess.
    let mut t = PoseTarget::new("link6");
    t.target_transform = pose_from_xyz_rpy(
        (here.translation.vector + Vector3::new(0.003, 0.0, 0.0)).into(),
        [0.0; 3],
    );
    t.target_transform.rotation = here.rotation * Rotation3::from_euler_angles(0.02, 0.0, 0.0);
    t.position_tolerance = 0.005;
    t.orientation_tolerance = 0.03;
    let mut d = DistanceBounds::new("link6");
    let dist = here.translation.vector.norm();
    d.bounds = [dist - 0.01, dist + 0.01];
    let mut gik = GikSolver::new(model.clone(), Algorithm::Bfgs, IkParams::bfgs()).unwrap();
    let (sol, v) = gik.solve_constraints(&[t.into(), d.into()], &q0).unwrap();
    assert_eq!(sol.report.status, IkStatus::Success);
    assert_eq!(sol.report.iterations, 0);
    assert_eq!(sol.config, q0);
    assert_eq!(sol.report.pose_error_norm, 0.0);
    assert_eq!(v[0].violation, 0.0);
    assert_eq!(v[1].violation, 0.0);
    // Tighter than the offset: violated by the excess, 3 mm - 1 mm = 2 mm (position only).
    let mut t2 = PoseTarget::new("link6");
    t2.target_transform = Pose::from_parts(
        (here.translation.vector + Vector3::new(0.003, 0.0, 0.0)).into(),
        here.rotation,
    );
    t2.position_tolerance = 0.001;
    t2.weights = [1.0, 1.0];
    let mut p = IkParams::bfgs();
    p.max_iterations = 0;
    gik.set_params(p).unwrap();
    let (_, v) = gik.solve_constraints(&[t2.into()], &q0).unwrap();
    assert!((v[0].violation - 0.002).abs() < 1e-12, "{v:?}");
}

// --- bad input ---------------------------------------------------------------------------------------

#[test]
fn bad_constraints_are_one_clear_error() {
    let model = mover6();
    let mut gik = GikSolver::new(model.clone(), Algorithm::Bfgs, IkParams::bfgs()).unwrap();
    let q0 = model.home_configuration();
    let mut msg = |set: Vec<Constraint>| {
        let e = gik.solve_constraints(&set, &q0).unwrap_err();
        let s = e.to_string();
        assert_eq!(s.lines().count(), 1, "{s}");
        (e, s)
    };
    let (e, _) = msg(vec![]);
    assert_eq!(e, Error::NoConstraints);

    let mut d = DistanceBounds::new("link6");
    d.bounds = [0.4, 0.3];
    let (_, s) = msg(vec![Aiming::new("link6").into(), d.into()]);
    assert!(
        s.starts_with("constraints[1] (distance_bounds), bounds:"),
        "{s}"
    );
    assert!(s.contains("greater than max"), "{s}");

    let mut c = CartesianBounds::new("link6");
    c.bounds[2] = [f64::NAN, 1.0];
    let (_, s) = msg(vec![c.into()]);
    assert!(s.contains("cartesian_bounds") && s.contains("NaN"), "{s}");

    let mut p = PositionTarget::new("link6");
    p.target_position = [0.0, f64::NAN, 0.0];
    let (_, s) = msg(vec![p.into()]);
    assert!(s.contains("target_position"), "{s}");

    let mut a = Aiming::new("link6");
    a.reference_body = Some("link9".into());
    let (_, s) = msg(vec![a.into()]);
    assert!(s.contains("reference_body") && s.contains("'link9'"), "{s}");

    let (_, s) = msg(vec![PoseTarget::new("base_link").into()]);
    assert!(s.contains("end_effector") && s.contains("base"), "{s}");

    let mut j = JointBounds::new(&model);
    j.bounds.push([0.0, 1.0]);
    let (_, s) = msg(vec![j.into()]);
    assert!(s.contains("expected 6 rows"), "{s}");

    let mut j = JointBounds::new(&model);
    j.bounds[2] = [10.0, 11.0]; // outside joint3's limits
    let (_, s) = msg(vec![j.into()]);
    assert!(s.contains("joint3"), "{s}");

    let mut t = PoseTarget::new("link6");
    t.position_tolerance = -1.0;
    let (_, s) = msg(vec![t.into()]);
    assert!(s.contains("position_tolerance"), "{s}");

    let mut o = OrientationTarget::new("link6");
    o.target_orientation = [0.0; 4];
    let (_, s) = msg(vec![o.into()]);
    assert!(s.contains("target_orientation"), "{s}");

    // The initial guess is checked too.
    let e = gik
        .solve_constraints(&[Aiming::new("link6").into()], &[0.0; 3])
        .unwrap_err();
    assert!(matches!(e, Error::ConfigLength { .. }));
}

// --- through the one IK interface ------------------------------------------------------------------

#[test]
fn a_pose_goal_through_the_trait_is_one_pose_target() {
    let model = mover6();
    let body = model.frame("link6").unwrap();
    let mut solvers: Vec<Box<dyn IkSolver>> = vec![
        Box::new(GikSolver::new(model.clone(), Algorithm::Bfgs, IkParams::bfgs()).unwrap()),
        Box::new(
            GikSolver::new(
                model.clone(),
                Algorithm::LevenbergMarquardt,
                IkParams::levenberg_marquardt(),
            )
            .unwrap(),
        ),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..10 {
        let q = model.random_configuration(&mut rng);
        let target = pose(&model, &q, "link6");
        for ik in solvers.iter_mut() {
            let sol = ik
                .solve(body, &target, &Weights::LAB, &model.home_configuration())
                .unwrap();
            assert_eq!(sol.report.status, IkStatus::Success);
            let miss = armlab::ik::pose_error_norm(
                &target,
                &pose(&model, &sol.config, "link6"),
                &Weights::LAB,
            );
            assert!(miss < 1e-6, "{miss}");
            assert!((miss - sol.report.pose_error_norm).abs() < 1e-9);
        }
    }
    // The base is refused as through every solver.
    assert!(solvers[0]
        .solve(FrameId::BASE, &Pose::identity(), &Weights::ONES, &[0.0; 6])
        .is_err());
}

// --- no allocation per solve -----------------------------------------------------------------------

#[test]
fn solve_constraints_into_allocates_nothing() {
    let model = mover6();
    let q = [0.3, 0.2, -0.4, 0.5, 0.6, -0.7];
    let mut aim = Aiming::new("link6");
    aim.target_point = [0.5, 0.2, 0.05];
    let mut boxed = CartesianBounds::new("link6");
    boxed.bounds = [[0.15, 0.25], [-0.05, 0.05], [0.35, 0.45]];
    let mut far = PositionTarget::new("link4");
    far.target_position = [2.0, 0.0, 0.0]; // unreachable: restarts
    let mut t = PoseTarget::new("link6");
    t.target_transform = pose(&model, &q, "link6");
    t.reference_body = Some("link1".into());
    t.target_transform = rel(&model, &q, "link6", Some("link1"));
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let guesses: Vec<Vec<f64>> = (0..20)
        .map(|_| model.random_configuration(&mut rng))
        .collect();
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let mut p = IkParams::for_algorithm(alg);
        p.max_iterations = 300;
        let mut gik = GikSolver::new(model.clone(), alg, p).unwrap();
        let mut out = IkSolution::new(model.nq());
        let mut v = ConstraintViolations::with_capacity(4);
        let mut restarts = 0;
        for set in [
            vec![aim.clone().into(), boxed.clone().into()],
            vec![far.clone().into(), t.clone().into()],
        ] {
            let set: Vec<Constraint> = set;
            gik.set_constraints(&set).unwrap();
            let before = allocations();
            for g in &guesses {
                gik.solve_constraints_into(g, &mut out, &mut v).unwrap();
                restarts += out.report.num_random_restarts;
            }
            let after = allocations();
            assert_eq!(after - before, 0, "{alg:?}: {} allocations", after - before);
        }
        assert!(restarts > 0);
        // Through the trait as well.
        let body = model.frame("link6").unwrap();
        let target = pose(&model, &q, "link6");
        IkSolver::solve_into(&mut gik, body, &target, &Weights::ONES, &q, &mut out).unwrap();
        let before = allocations();
        for g in &guesses {
            IkSolver::solve_into(&mut gik, body, &target, &Weights::ONES, g, &mut out).unwrap();
        }
        assert_eq!(allocations() - before, 0);
    }
}
