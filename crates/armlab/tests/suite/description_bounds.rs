//! Description values the library accepts must not make it choke later (issue #18): limits
//! whose span overflows `f64`, axes of any finite length, inertias that are not physical,
//! shapes too large to draw; and numbers in messages printed short.

use armlab::error::Short;
use armlab::ik::gik::{GikSolver, PositionTarget};
use armlab::ik::{new_solver, Algorithm, IkParams, Weights};
use armlab::spatial::pose_from_xyz_rpy;
use armlab::tree::{Geometry, Shape, MAX_SHAPE_SIZE};
use armlab::{Error, Joint, RigidBody, RigidBodyTree};
use nalgebra::Matrix3;
use std::sync::Arc;

const HUGE: f64 = 9e307;

/// A revolute joint then a prismatic joint, both with limits `[-HUGE, HUGE]` (span 1.8e308,
/// past `f64::MAX`).
fn huge_limits_tree() -> RigidBodyTree {
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut b1 = RigidBody::new("l1").unwrap();
    let mut j1 = Joint::revolute("j1", [0.0, 0.0, 1.0]).unwrap();
    j1.set_position_limits(-HUGE, HUGE).unwrap();
    b1.set_joint(j1);
    t.add_body(b1, "base").unwrap();
    let mut b2 = RigidBody::new("l2").unwrap();
    let mut j2 = Joint::prismatic("j2", [1.0, 0.0, 0.0]).unwrap();
    j2.set_position_limits(-HUGE, HUGE).unwrap();
    b2.set_joint(j2);
    t.add_body(b2, "l1").unwrap();
    t
}

#[test]
fn random_configurations_within_limits_whose_span_overflows() {
    let model = huge_limits_tree().compile().unwrap();
    // The home of a [-a, a] joint is its midpoint 0 (a + a would overflow to inf).
    assert_eq!(model.home_configuration(), vec![0.0, 0.0]);
    let mut spread = 0.0f64;
    for seed in 0..200 {
        let q = model.random_configuration_seeded(seed);
        for v in &q {
            assert!(v.is_finite() && (-HUGE..=HUGE).contains(v), "{v}");
            spread = spread.max(v.abs());
        }
    }
    // Uniform over [-9e307, 9e307]: 400 draws all within 1e306 of 0 has probability ~1e-800.
    assert!(spread > 1e306, "{spread}");
}

#[test]
fn ik_and_gik_restart_within_limits_whose_span_overflows() {
    let model = Arc::new(huge_limits_tree().compile().unwrap());
    let l2 = model.frame("l2").unwrap();
    // Unreachable along z (the arm moves in the x-y plane): every restart is drawn.
    let target = pose_from_xyz_rpy([0.0, 0.0, 1.0], [0.0; 3]);
    for alg in [Algorithm::Bfgs, Algorithm::LevenbergMarquardt] {
        let mut p = IkParams::for_algorithm(alg);
        p.max_iterations = 200;
        let mut ik = new_solver(model.clone(), alg, p.clone(), l2).unwrap();
        let s = ik
            .solve(l2, &target, &Weights::ONES, &model.home_configuration())
            .unwrap();
        assert!(s.report.num_random_restarts > 0, "{alg:?}: {:?}", s.report);
        assert!(s.config.iter().all(|v| v.is_finite()), "{:?}", s.config);
        let mut gik = GikSolver::new(model.clone(), alg, p).unwrap();
        let mut c = PositionTarget::new("l2");
        c.target_position = [0.0, 0.0, 1.0];
        let (sol, _) = gik
            .solve_constraints(&[c.into()], &model.home_configuration())
            .unwrap();
        assert!(sol.config.iter().all(|v| v.is_finite()), "{:?}", sol.config);
    }
}

#[test]
fn axes_of_any_finite_length_are_directions() {
    for (axis, want) in [
        ([1e-200, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.0, -1e-300, 0.0], [0.0, -1.0, 0.0]),
        ([3e-320, 4e-320, 0.0], [0.6, 0.8, 0.0]),
        ([3e300, 0.0, 4e300], [0.6, 0.0, 0.8]),
        (
            [f64::MAX, f64::MAX, 0.0],
            [0.5f64.sqrt(), 0.5f64.sqrt(), 0.0],
        ),
    ] {
        let j = Joint::revolute("j", axis).unwrap();
        let a = j.axis().unwrap();
        // Subnormal inputs (3e-320) carry only a few significant bits: 1e-3 is their precision.
        for k in 0..3 {
            assert!((a[k] - want[k]).abs() < 1e-3, "{axis:?} -> {a:?}");
        }
        assert!((a.norm() - 1.0).abs() < 1e-15, "{axis:?} -> {a:?}");
    }
    for bad in [[0.0; 3], [f64::NAN, 1.0, 0.0], [f64::INFINITY, 0.0, 0.0]] {
        assert!(matches!(
            Joint::revolute("j", bad),
            Err(Error::ZeroAxis { .. })
        ));
    }
}

#[test]
fn inertias_that_are_not_physical_are_told_apart() {
    use armlab::tree::inertia_is_physical;
    // Negative moment; products larger than the moments ([[1, 2], [2, 1]] has eigenvalue -1);
    // non-finite.
    assert!(!inertia_is_physical(&[-1.0, 1.0, 1.0, 0.0, 0.0, 0.0]));
    assert!(!inertia_is_physical(&[1.0, 1.0, 1.0, 0.0, 0.0, 2.0]));
    assert!(!inertia_is_physical(&[f64::NAN, 1.0, 1.0, 0.0, 0.0, 0.0]));
    assert!(!inertia_is_physical(&[0.0, 0.0, 0.0, 1e-9, 0.0, 0.0]));
    // Physical: zero, a thin rod (one zero eigenvalue), diag(1, 2, 3) rotated 45 deg about z
    // ([[1.5, -0.5], [-0.5, 1.5]], Izz 3), huge and tiny scales of one.
    assert!(inertia_is_physical(&[0.0; 6]));
    assert!(inertia_is_physical(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]));
    assert!(inertia_is_physical(&[1.5, 1.5, 3.0, 0.0, 0.0, -0.5]));
    assert!(inertia_is_physical(&[1e300, 1e300, 1e300, 0.0, 0.0, 9e299]));
    assert!(inertia_is_physical(&[
        1e-300, 1e-300, 1e-300, 0.0, 0.0, 9e-301
    ]));
    // Rounding in a file (the eigenvalue -1e-9 of a unit block) is tolerated.
    assert!(inertia_is_physical(&[1.0, 1.0, 1e-9, 0.0, 0.0, 1.0 + 1e-9]));
    // Bodies keep what they are given (as Pinocchio does); a negative mass is refused.
    let mut b = RigidBody::new("arm").unwrap();
    b.set_inertia([-1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
    let e = b.set_mass(-1.0).unwrap_err();
    assert!(e.to_string().starts_with("body 'arm': mass"), "{e}");
    let e = b
        .set_inertia([f64::INFINITY, 1.0, 1.0, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert!(e.to_string().starts_with("body 'arm': inertia"), "{e}");
    // The parallel-axis shift of a point mass m at c: I_o = m (|c|^2 I - c c^T), physical.
    b.set_inertial_about_com(2.0, [0.5, 0.0, 0.0], &Matrix3::identity(), [0.0; 6])
        .unwrap();
    assert!(inertia_is_physical(&b.inertia()));
}

#[test]
fn shapes_too_large_to_draw_are_refused() {
    let mut b = RigidBody::new("l").unwrap();
    let g = |shape| Geometry::new(shape, armlab::spatial::Pose::identity());
    let e = b
        .add_visual(g(Shape::Sphere { radius: 1e308 }))
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "body 'l': sphere radius 1e308 must be positive and at most 1000000 m"
    );
    assert!(b
        .add_visual(g(Shape::Box {
            size: [1.0, 2e6, 1.0]
        }))
        .is_err());
    assert!(b
        .add_collision(g(Shape::Cylinder {
            radius: 0.1,
            length: f64::INFINITY
        }))
        .is_err());
    assert!(b
        .add_visual(g(Shape::Mesh {
            filename: "m.stl".into(),
            resolved: None,
            scale: [1e7, 1.0, 1.0]
        }))
        .is_err());
    b.add_visual(g(Shape::Sphere {
        radius: MAX_SHAPE_SIZE,
    }))
    .unwrap();
}

#[test]
fn numbers_in_messages_are_short() {
    assert_eq!(Short(1e308).to_string(), "1e308");
    assert_eq!(Short(-2.5e-12).to_string(), "-2.5e-12");
    assert_eq!(Short(0.25).to_string(), "0.25");
    assert_eq!(Short(1e15).to_string(), "1000000000000000");
    assert_eq!(Short(f64::INFINITY).to_string(), "inf");
    let mut j = Joint::revolute("j", [0.0, 0.0, 1.0]).unwrap();
    let e = j.set_position_limits(1e308, -1e308).unwrap_err();
    assert_eq!(
        e.to_string(),
        "joint 'j': position limits [1e308, -1e308] must be non-decreasing numbers"
    );
}
