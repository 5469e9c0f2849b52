//! Closed-form IK: which family a chain is of, and the chains it refuses (or hands to the
//! general search) with the reason, measured on the chain.

use armlab::ik::analytic::{AnalyticSolver, Unsupported};
use armlab::spatial::{pose_from_xyz_rpy, Pose};
use armlab::{Error, Joint, Model, RigidBody, RigidBodyTree};

use crate::ik_analytic::mover6;

fn reason(r: Result<AnalyticSolver, Error>) -> Unsupported {
    match r {
        Err(Error::NoClosedForm { reason, .. }) => reason,
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// Why a chain is of no closed-form family, for a chain the solver then takes to the general
/// search (since issue 14: a 6R chain of no family is no longer refused).
fn searched(r: Result<AnalyticSolver, Error>) -> Unsupported {
    let s = r.unwrap();
    assert_eq!(
        s.arrangement(),
        armlab::ik::analytic::Arrangement::GeneralSearch
    );
    assert!(s.may_miss_solutions());
    s.closed_form_refusal()
        .expect("a searched chain says why no family applies")
        .clone()
}

/// A UR5-like arm (axes 2, 3, 4 parallel, offsets in the wrist) with joint 6's origin
/// `j6_x` along x off axis 5. It has no spherical wrist; on axis 5 (`j6_x = 0`) it is of the
/// three-parallel family (solved since issue 14, round trips in `ik_families`), off it not.
fn ur_like(j6_x: f64) -> Model {
    let mut t = RigidBodyTree::new("base").unwrap();
    let rows: [(&str, [f64; 3], [f64; 3]); 6] = [
        ("j1", [0.0, 0.0, 1.0], [0.0, 0.0, 0.089]),
        ("j2", [0.0, 1.0, 0.0], [0.0, 0.136, 0.0]),
        ("j3", [0.0, 1.0, 0.0], [0.0, -0.12, 0.425]),
        ("j4", [0.0, 1.0, 0.0], [0.0, 0.0, 0.392]),
        ("j5", [0.0, 0.0, 1.0], [0.0, 0.093, 0.0]),
        ("j6", [0.0, 1.0, 0.0], [j6_x, 0.0, 0.095]),
    ];
    let mut parent = "base".to_string();
    for (k, (name, axis, xyz)) in rows.iter().enumerate() {
        let mut b = RigidBody::new(format!("l{}", k + 1)).unwrap();
        let mut j = Joint::revolute(*name, *axis).unwrap();
        j.set_transforms(pose_from_xyz_rpy(*xyz, [0.0; 3]), Pose::identity());
        b.set_joint(j);
        t.add_body(b, &parent).unwrap();
        parent = format!("l{}", k + 1);
    }
    t.compile().unwrap()
}

/// The UR-like arm is solved by the three-parallel family; with axis 6 moved 0.01 m off axis
/// 5 it is in no family (it goes to the general search), and the reason names the joints
/// and the measured miss.
#[test]
fn ur_like_arm_is_three_parallel_and_off_axis_is_searched() {
    let s = AnalyticSolver::new(ur_like(0.0), "l6").unwrap();
    assert_eq!(
        s.arrangement(),
        armlab::ik::analytic::Arrangement::ThreeParallel
    );
    let model = ur_like(0.01);
    let r = searched(AnalyticSolver::new(model.clone(), "l6"));
    match &r {
        Unsupported::ThreeParallelAxesMiss { miss, .. } => assert!((miss - 0.01).abs() < 1e-12),
        other => panic!("{other:?}"),
    }
    let msg = r.to_string();
    assert!(
        msg.contains("'j5' and 'j6' do not meet") && msg.contains("1.000e-2 m"),
        "{msg}"
    );
}

/// The Mover6 up to link5 has five joints.
#[test]
fn five_joint_chain_is_refused() {
    let model = mover6();
    let r = reason(AnalyticSolver::new(model.clone(), "link5"));
    assert!(
        matches!(r, Unsupported::JointCount { found: 5, .. }),
        "{r:?}"
    );
    assert!(AnalyticSolver::new(model.clone(), "link5")
        .unwrap_err()
        .to_string()
        .contains("joint1, joint2, joint3, joint4, joint5"));
}

/// A prismatic joint in place of joint 3 (refused); and axes 2 and 3 made perpendicular
/// (another family, then no family: the general search, with the reason).
#[test]
fn other_chains_are_refused_or_searched_with_a_reason() {
    let base = armlab::robots::mover6().unwrap();
    let mut t = base.clone();
    let mut j = Joint::prismatic("joint3", [0.0, 0.0, 1.0]).unwrap();
    j.set_transforms(
        *t.body("link3").unwrap().joint().joint_to_parent(),
        Pose::identity(),
    );
    t.replace_joint("link3", j).unwrap();
    let m = t.compile().unwrap();
    assert_eq!(
        reason(AnalyticSolver::new(m.clone(), "link6")),
        Unsupported::Prismatic {
            joint: "joint3".into()
        }
    );

    // Joint 3 about x: axes 2 and 3 perpendicular, but axes 1 and 2 still meet (on the base
    // axis at z = 0.1925), so it is the other solved arrangement. With joint 2 moved 0.05 m
    // off the base axis as well, axes 1 and 2 miss each other: no family.
    let mut t = base.clone();
    let mut j = t.body("link3").unwrap().joint().clone();
    j.set_axis([1.0, 0.0, 0.0]).unwrap();
    t.replace_joint("link3", j).unwrap();
    let m = t.compile().unwrap();
    let s = AnalyticSolver::new(m.clone(), "link6").unwrap();
    assert_eq!(
        s.arrangement(),
        armlab::ik::analytic::Arrangement::TwoIntersecting
    );
    let mut j = t.body("link2").unwrap().joint().clone();
    j.set_transforms(
        pose_from_xyz_rpy([0.05, 0.0, 0.0625], [0.0; 3]),
        Pose::identity(),
    );
    t.replace_joint("link2", j).unwrap();
    let m = t.compile().unwrap();
    let r = searched(AnalyticSolver::new(m.clone(), "link6"));
    assert!(matches!(r, Unsupported::Arrangement { .. }), "{r:?}");
    assert!(r.to_string().contains("do not intersect"), "{r}");

    // Joint 5 turned about x instead of y: axes 4 and 5 parallel (both along link4's... x
    // here is link3's pitched z, the same line as axis 4).
    let mut t = base;
    let mut j = t.body("link5").unwrap().joint().clone();
    j.set_axis([0.0, 0.0, 1.0]).unwrap();
    t.replace_joint("link5", j).unwrap();
    let m = t.compile().unwrap();
    let r = searched(AnalyticSolver::new(m.clone(), "link6"));
    assert!(matches!(r, Unsupported::WristAxesParallel { .. }), "{r:?}");
}
