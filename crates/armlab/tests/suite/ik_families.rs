//! Closed-form IK of the families added for issue 14 (item 4):
//!
//! - chains that are of the spherical-wrist family only to the precision of their description
//!   (axes that meet or stand perpendicular to 1e-5 .. 1e-9, `pi/2` written as `1.5708`):
//!   solved on the nominal geometry, each solution polished by Newton's method on the true
//!   chain;
//! - the three-parallel family (UR3, UR5, UR10, UR5e, built here from their published DH
//!   parameters; the URDFs of `example-robot-data` are tested in `armlab-urdf`'s suite).
//!
//! Every solution is checked with the model's own `forward_kinematics` (not the solver's
//! error fields), entry by entry of the 4x4 matrices.

use armlab::ik::analytic::{
    AnalyticSolver, Arrangement, Elbow, Shoulder, Solution, Unsupported, Wrist, EXACT_TOL,
    FAMILY_TOL,
};
use armlab::ik::{IkSolver, IkStatus, Weights};
use armlab::spatial::{angdiff, pose_from_xyz_rpy, wrap_to_pi, Pose};
use armlab::{Joint, Model, RigidBody, RigidBodyTree};
use rand::SeedableRng;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::alloc::allocations;
use crate::common::{pose_diff, pose_of};

/// Whether the solution equals the chain part of `q`, joint by joint, modulo 2 pi.
fn same_config(solver: &AnalyticSolver, sol: &Solution, q: &[f64], tol: f64) -> bool {
    let idx = solver.q_indices();
    (0..6).all(|k| angdiff(sol.q[k], q[idx[k]]).abs() < tol)
}

/// One row of a serial chain: body, joint (`None`: fixed), origin xyz and rpy in the parent.
pub type Row<'a> = (&'a str, Option<([f64; 3], f64)>, [f64; 3], [f64; 3]);

/// A serial chain from the base `base`, each body the child of the one before; revolute
/// joints `j1`, `j2`, ... with the given axis and symmetric limits, fixed joints `fix<k>`.
pub fn serial(rows: &[Row]) -> Model {
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut parent = "base".to_string();
    let mut n = 0;
    for (k, (name, joint, xyz, rpy)) in rows.iter().enumerate() {
        let mut b = RigidBody::new(*name).unwrap();
        let mut j = match joint {
            Some((axis, lim)) => {
                n += 1;
                let mut j = Joint::revolute(format!("j{n}"), *axis).unwrap();
                j.set_position_limits(-lim, *lim).unwrap();
                j
            }
            None => Joint::fixed(format!("fix{k}")).unwrap(),
        };
        j.set_transforms(pose_from_xyz_rpy(*xyz, *rpy), Pose::identity());
        b.set_joint(j);
        t.add_body(b, &parent).unwrap();
        parent = name.to_string();
    }
    t.compile().unwrap()
}

/// The Puma-like arm of `ik_analytic` (tilted mount, shoulder and elbow offsets, a tool
/// flange), with its wrist perturbed by `eps`: axis 5 tilted by `eps` rad towards axis 4
/// (joint 5's frame turned `eps` about x), axis 6 tilted by `eps` about y, and joint 6's
/// origin moved `0.2 eps` m off the axes' common point.
pub fn puma_perturbed(eps: f64) -> Model {
    let z = [0.0, 0.0, 1.0];
    let y = [0.0, 1.0, 0.0];
    serial(&[
        ("mount", None, [0.1, -0.2, 0.05], [0.1, -0.2, 0.3]),
        ("l1", Some((z, 2.8)), [0.0, 0.0, 0.67], [0.0; 3]),
        ("l2", Some((y, 2.0)), [0.0, 0.24, 0.0], [0.0; 3]),
        ("l3", Some((y, 2.5)), [0.4318, -0.09, 0.0], [0.0; 3]),
        ("l4", Some((z, 4.6)), [0.0203, 0.0, 0.2], [0.0; 3]),
        ("l5", Some((y, 1.9)), [0.0, 0.0, 0.2318], [eps, 0.0, 0.0]),
        ("l6", Some((z, 4.6)), [0.2 * eps, 0.0, 0.0], [0.0, eps, 0.0]),
        ("tool", None, [0.01, 0.02, 0.1], [0.3, 0.2, 0.1]),
    ])
}

/// The Mover6 with its wrist written the way descriptions round `pi/2`: joint 5 turns about
/// the z axis of a frame at rpy `(1.5708, 0, 0)` (about `-y`, but `3.7e-6` rad off
/// perpendicular to axis 4), and joint 6 sits at `(0, 0.055, 0)` in that frame with rpy
/// `(-1.5708, 0, 0)` back (its axis `2e-7` m off axis 4).
fn mover6_rounded() -> Model {
    /// `pi/2` as descriptions write it, on purpose.
    #[allow(clippy::approx_constant)]
    const ROUNDED_PI_2: f64 = 1.5708;
    let mut t = armlab::robots::mover6().unwrap();
    let mut j = t.body("link5").unwrap().joint().clone();
    j.set_axis([0.0, 0.0, 1.0]).unwrap();
    j.set_transforms(
        pose_from_xyz_rpy([0.0, 0.0, 0.29], [ROUNDED_PI_2, 0.0, 0.0]),
        Pose::identity(),
    );
    t.replace_joint("link5", j).unwrap();
    let mut j = t.body("link6").unwrap().joint().clone();
    j.set_transforms(
        pose_from_xyz_rpy([0.0, 0.055, 0.0], [-ROUNDED_PI_2, 0.0, 0.0]),
        Pose::identity(),
    );
    t.replace_joint("link6", j).unwrap();
    t.compile().unwrap()
}

/// `n` random configurations: the original is among the solutions (to `orig_tol`), every
/// solution reproduces the pose by the model's FK to `fk_tol` and reports the errors of the
/// true chain (each at most `residual`, and the model's FK's own errors at most that too);
/// the names of one pose's solutions differ; within the limits first, then by distance.
/// Returns how many poses had 8 solutions.
#[allow(clippy::too_many_arguments)]
fn round_trips(
    model: &Model,
    body: &str,
    seed: u64,
    n: usize,
    orig_tol: f64,
    fk_tol: f64,
    residual: f64,
) -> usize {
    let solver = AnalyticSolver::new(model.clone(), body).unwrap();
    let mut ws = model.workspace();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let home = model.home_configuration();
    let mut with_8 = 0;
    for i in 0..n {
        let q = model.random_configuration(&mut rng);
        let target = pose_of(model, &mut ws, &q, body);
        let q0 = if i % 2 == 0 {
            home.clone()
        } else {
            model.random_configuration(&mut rng)
        };
        let sols = solver.solve_all(&mut ws, &target, &q0).unwrap();
        with_8 += usize::from(sols.len() == 8);
        assert!(
            sols.as_slice()
                .iter()
                .any(|s| same_config(&solver, s, &q, orig_tol)),
            "config {i} {q:?} not among {:#?}",
            sols.as_slice()
        );
        for s in &sols {
            let full = solver.config(s, &q0);
            let p = pose_of(model, &mut ws, &full, body);
            let d = pose_diff(&p, &target);
            assert!(d <= fk_tol, "config {i}: {s:?} misses by {d:e}");
            assert!(
                s.position_error <= residual && s.orientation_error <= residual,
                "config {i}: {s:?}"
            );
            let e = armlab::ik::pose_error(&target, &p);
            let n3 = |v: &[f64]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!(
                n3(&e[..3]) <= residual && n3(&e[3..]) <= residual,
                "config {i}: {e:?}"
            );
            assert_eq!(s.within_limits, model.limit_violations(&full).is_empty());
        }
        for (a, s) in sols.as_slice().iter().enumerate() {
            for t in &sols.as_slice()[a + 1..] {
                assert_ne!(s.branch, t.branch, "config {i}: two solutions named alike");
            }
        }
        for w in sols.as_slice().windows(2) {
            assert!(
                (w[0].within_limits && !w[1].within_limits)
                    || (w[0].within_limits == w[1].within_limits && w[0].distance <= w[1].distance)
            );
        }
    }
    with_8
}

// ---------------------------------------------------------------------------------------
// Near-spherical wrists: the nominal geometry, then Newton on the true chain.

/// Wrists perturbed by 1e-5 and 1e-9 rad (Puma-like) and written with `1.5708` (Mover6): each
/// is accepted, solved through its nominal geometry and polished; 1000 random poses each,
/// every solution within 1e-10 by the model's FK with a reported residual below 1e-12, and
/// the original configuration among the solutions.
#[test]
fn near_spherical_wrists_are_polished_to_the_true_chain() {
    for (label, model, body) in [
        ("puma 1e-5", puma_perturbed(1e-5), "tool"),
        ("puma 1e-9", puma_perturbed(1e-9), "tool"),
        ("mover6 1.5708", mover6_rounded(), "link6"),
    ] {
        let solver = AnalyticSolver::new(model.clone(), body).unwrap();
        assert_eq!(solver.arrangement(), Arrangement::TwoParallel, "{label}");
        assert!(solver.polished(), "{label}");
        let dev = solver.nominal_deviation();
        assert!(dev > EXACT_TOL && dev <= FAMILY_TOL, "{label}: {dev:e}");
        let with_8 = round_trips(&model, body, 31, 1000, 1e-8, 1e-10, 1e-12);
        assert!(with_8 >= 900, "{label}: {with_8} of 1000 with 8 solutions");
    }
}

/// Without the polish the 1e-5 wrist would miss: the nominal geometry's solution of a pose
/// is off by about 1e-6 (so the polish does the work, and the test above measures it).
#[test]
fn the_nominal_geometry_alone_misses_the_true_pose() {
    let model = puma_perturbed(1e-5);
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let q = model.random_configuration_seeded(3);
    let target = pose_of(&model, &mut ws, &q, "tool");
    // The unperturbed arm's solution (the nominal geometry is the unperturbed arm, to 1e-5)
    // against the perturbed arm's FK.
    let ideal = AnalyticSolver::new(puma_perturbed(0.0), "tool").unwrap();
    assert!(!ideal.polished());
    let sols = ideal
        .solve_all(&mut ideal.model().workspace(), &target, &q)
        .unwrap();
    let nearest = sols.nearest_any().unwrap();
    let miss = pose_diff(
        &pose_of(&model, &mut ws, &ideal.config(nearest, &q), "tool"),
        &target,
    );
    assert!(miss > 1e-7, "{miss:e}");
    let polished = solver.solve_all(&mut ws, &target, &q).unwrap();
    let best = polished.nearest_any().unwrap();
    let d = pose_diff(
        &pose_of(&model, &mut ws, &solver.config(best, &q), "tool"),
        &target,
    );
    assert!(d < 1e-12, "{d:e}");
}

/// Exact chains are solved as they are: no nominal geometry, no polish (the Mover6's
/// results stay what they were).
#[test]
fn exact_chains_are_not_polished() {
    for (model, body) in [
        (
            armlab::robots::mover6().unwrap().compile().unwrap(),
            "link6",
        ),
        (puma_perturbed(0.0), "tool"),
        (ur(UR5), "tool"),
    ] {
        let s = AnalyticSolver::new(model, body).unwrap();
        assert!(
            !s.polished() && s.nominal_deviation() <= EXACT_TOL,
            "{body}"
        );
    }
}

/// Beyond the family's tolerance (1e-3 rad, 10x `FAMILY_TOL`) the wrist is of no family, with
/// the measured miss: the chain goes to the general search.
#[test]
fn wrists_beyond_the_tolerance_are_of_no_family_with_the_miss() {
    let s = AnalyticSolver::new(puma_perturbed(1e-3), "tool").unwrap();
    assert_eq!(s.arrangement(), Arrangement::GeneralSearch);
    let reason = s.closed_form_refusal().unwrap();
    // Joint 6 is 0.2 eps = 2e-4 m off the point where axes 4 and 5 meet.
    assert!(
        matches!(reason, Unsupported::NotSphericalWrist { miss, .. } if (miss - 2e-4).abs() < 1e-9),
        "{reason:?}"
    );
    let msg = reason.to_string();
    assert!(msg.contains("2.000e-4 m"), "{msg}");
}

/// The polished solve through the IK interface and without allocation.
#[test]
fn polished_solves_through_the_interface_without_allocating() {
    let model = puma_perturbed(1e-5);
    let mut solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let q = model.random_configuration_seeded(9);
    let target = pose_of(&model, &mut ws, &q, "tool");
    let home = model.home_configuration();
    let before = allocations();
    let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
    let unverified = solver.solve_all_unverified(&target, &home).unwrap();
    assert_eq!(allocations(), before);
    assert_eq!(sols.len(), unverified.len());
    for (a, b) in sols.as_slice().iter().zip(unverified.as_slice()) {
        assert_eq!((a.q, a.branch), (b.q, b.branch));
        assert!(b.position_error.is_nan());
    }
    let sol = solver
        .solve(model.frame("tool").unwrap(), &target, &Weights::ONES, &q)
        .unwrap();
    assert_eq!(sol.report.status, IkStatus::Success);
    let d = pose_diff(&pose_of(&model, &mut ws, &sol.config, "tool"), &target);
    assert!(d < 1e-12 && sol.report.pose_error_norm < 1e-12, "{d:e}");
}

// ---------------------------------------------------------------------------------------
// Three parallel axes: the UR family.

/// Standard DH parameters `(d1, a2, a3, d4, d5, d6)` of a UR arm (alpha = pi/2, 0, 0, pi/2,
/// -pi/2, 0), as Universal Robots publishes them.
pub type UrDh = [f64; 6];
pub const UR5: UrDh = [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823];
const UR10: UrDh = [0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922];
const UR3: UrDh = [0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819];
const UR5E: UrDh = [0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996];

/// A UR arm from its DH table: joint `k` turns about the z axis of DH frame `k - 1`, each
/// link's fixed part `Tz(d) Tx(a) Rx(alpha)`; the flange `tool` is DH frame 6. Limits
/// +-2 pi, as on the real arms.
pub fn ur(dh: UrDh) -> Model {
    let [d1, a2, a3, d4, d5, d6] = dh;
    let z = [0.0, 0.0, 1.0];
    let link = |a: f64, d: f64, alpha: f64| ([a, 0.0, d], [alpha, 0.0, 0.0]);
    let fixed = [
        link(0.0, d1, FRAC_PI_2),
        link(a2, 0.0, 0.0),
        link(a3, 0.0, 0.0),
        link(0.0, d4, FRAC_PI_2),
        link(0.0, d5, -FRAC_PI_2),
        link(0.0, d6, 0.0),
    ];
    let lim = TAU;
    serial(&[
        ("l1", Some((z, lim)), [0.0; 3], [0.0; 3]),
        ("l2", Some((z, lim)), fixed[0].0, fixed[0].1),
        ("l3", Some((z, lim)), fixed[1].0, fixed[1].1),
        ("l4", Some((z, lim)), fixed[2].0, fixed[2].1),
        ("l5", Some((z, lim)), fixed[3].0, fixed[3].1),
        ("l6", Some((z, lim)), fixed[4].0, fixed[4].1),
        ("tool", None, fixed[5].0, fixed[5].1),
    ])
}

/// The DH model's FK against the DH product written out here (`Rz(q) Tz(d) Tx(a) Rx(alpha)`
/// per joint), so the UR models below are the published arms.
#[test]
fn ur_models_are_their_dh_tables() {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    for dh in [UR5, UR10, UR3, UR5E] {
        let model = ur(dh);
        let mut ws = model.workspace();
        let [d1, a2, a3, d4, d5, d6] = dh;
        let table = [
            (0.0, d1, FRAC_PI_2),
            (a2, 0.0, 0.0),
            (a3, 0.0, 0.0),
            (0.0, d4, FRAC_PI_2),
            (0.0, d5, -FRAC_PI_2),
            (0.0, d6, 0.0),
        ];
        for seed in 0..50 {
            let q = model.random_configuration_seeded(seed);
            let mut t = Isometry3::identity();
            for (k, &(a, d, alpha)) in table.iter().enumerate() {
                t *= Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[k]),
                ) * Isometry3::translation(0.0, 0.0, d)
                    * Isometry3::translation(a, 0.0, 0.0)
                    * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
            }
            let got = pose_of(&model, &mut ws, &q, "tool");
            assert!(
                (got.to_homogeneous() - t.to_homogeneous()).abs().max() < 1e-14,
                "{dh:?}"
            );
        }
    }
}

/// 10,000 random configurations of the UR5 (and of the UR10, UR3, UR5e): every solution by
/// the model's FK to 1e-9, the original among them, names distinct; most poses have all 8
/// branches.
#[test]
fn ur_round_trips() {
    for (label, dh, seed) in [
        ("UR5", UR5, 41),
        ("UR10", UR10, 42),
        ("UR3", UR3, 43),
        ("UR5e", UR5E, 44),
    ] {
        let model = ur(dh);
        let s = AnalyticSolver::new(model.clone(), "tool").unwrap();
        assert_eq!(s.arrangement(), Arrangement::ThreeParallel, "{label}");
        let with_8 = round_trips(&model, "tool", seed, 10_000, 1e-7, 1e-9, 1e-9);
        // About 2 in 3 to 3 in 4 random poses have all 8 (7,707 on the UR5, 6,847 on the UR3);
        // the others genuinely have fewer
        // (`ur5_fewer_than_8_solutions_miss_nothing_numeric_ik_finds`).
        eprintln!("{label}: {with_8} of 10,000 random poses with 8 solutions");
        assert!(
            with_8 >= 6_000,
            "{label}: {with_8} of 10,000 with 8 solutions"
        );
    }
}

/// The UR5's branch names against the model's own frames: the origins of l2, l3, l4 lie on
/// axes 2, 3, 4, l6's origin where axes 5 and 6 meet. Shoulder front: that point on the side
/// of axis 1 the arm reaches to at zero; elbow up: axis 3 above the line from axis 2 to axis
/// 4 in the arm's plane; wrist not flipped: `q5` in `[0, pi]` (axis 6 is parallel to axis 2
/// at zero, so `beta5 = 0`).
#[test]
fn ur5_branch_names_match_the_geometry() {
    let model = ur(UR5);
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let f = |n: &str| model.frame(n).unwrap();
    let kin0 = model.forward_kinematics(&mut ws, &home).unwrap();
    let (b0, h1, h2) = (
        kin0.pose(f("l6")).translation.vector,
        kin0.pose(f("l1")).rotation * nalgebra::Vector3::z(),
        kin0.pose(f("l2")).rotation * nalgebra::Vector3::z(),
    );
    let mut front0 = h1.cross(&h2).normalize();
    if front0.dot(&b0) < 0.0 {
        front0 = -front0;
    }
    let mut seen = std::collections::HashSet::new();
    for seed in 0..300 {
        let q = model.random_configuration_seeded(seed);
        let target = pose_of(&model, &mut ws, &q, "tool");
        for s in &solver.solve_all(&mut ws, &target, &home).unwrap() {
            seen.insert(s.branch);
            let full = solver.config(s, &home);
            let kin = model.forward_kinematics(&mut ws, &full).unwrap();
            let p = |n: &str| kin.pose(f(n)).translation.vector;
            // Joint 1 turns the zero configuration's front about the base z.
            let front = kin.pose(f("l1")).rotation * front0;
            assert_eq!(
                s.branch.shoulder == Shoulder::Front,
                front.dot(&p("l6")) >= 0.0,
                "{s:?}"
            );
            let axis2 = kin.pose(f("l2")).rotation * nalgebra::Vector3::z();
            let plane = |v: nalgebra::Vector3<f64>| v - axis2 * axis2.dot(&v);
            let (dl, de) = (plane(p("l4") - p("l2")), plane(p("l3") - p("l2")));
            let n = de - dl * (dl.dot(&de) / dl.norm_squared());
            assert_eq!(s.branch.elbow == Elbow::Up, n.z > 0.0, "{s:?}");
            assert_eq!(
                s.branch.wrist == Wrist::NotFlipped,
                wrap_to_pi(s.q[4]) >= 0.0,
                "{s:?}"
            );
        }
    }
    assert_eq!(seen.len(), 8, "every branch name occurs");
}

/// Every angle of every solution is finite, and every solution reaches the target.
fn all_reach(model: &Model, solver: &AnalyticSolver, target: &Pose, q0: &[f64]) -> usize {
    let mut ws = model.workspace();
    let sols = solver.solve_all(&mut ws, target, q0).unwrap();
    for s in &sols {
        assert!(s.q.iter().all(|v| v.is_finite()), "{s:?}");
        let p = pose_of(model, &mut ws, &solver.config(s, q0), "tool");
        assert!(
            pose_diff(&p, target) < 1e-9,
            "{s:?}: {:e}",
            pose_diff(&p, target)
        );
    }
    sols.len()
}

/// UR5 singularities. Wrist aligned (`q5 = 0` or `pi`: axis 6 parallel to axes 2 to 4): a
/// continuum in `q2 + q3 + q4 +- q6`; the representative keeps `q6` of the reference (the
/// generating configuration comes back when it is the reference), one wrist for each of the
/// generating shoulder's two elbows.
/// Elbow stretched (`q3 = 0`) or folded (`q3 = pi`): that branch's two elbows merge. Shoulder boundary: the
/// point where axes 5 and 6 meet at exactly the shoulder offset `d4` from axis 1. Out of
/// reach, and that point on axis 1 (unreachable with `d4 > 0`): no solution. No NaN anywhere.
#[test]
fn ur5_singularities() {
    let model = ur(UR5);
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    for q5 in [0.0, PI] {
        for q in [
            [0.3, -1.1, 0.9, 0.4, q5, -0.7],
            [-2.0, -0.4, -1.6, 2.2, q5, 1.3],
        ] {
            let target = pose_of(&model, &mut ws, &q, "tool");
            // The generating shoulder's two elbows are aligned (one wrist each); the other
            // shoulder sees axis 6 at another angle to axis 2 (two wrists each).
            let sols = solver.solve_all(&mut ws, &target, &q).unwrap();
            let aligned: Vec<&Solution> = sols
                .as_slice()
                .iter()
                .filter(|s| s.singular.wrist_aligned)
                .collect();
            assert_eq!(aligned.len(), 2, "{q:?}: {:#?}", sols.as_slice());
            assert!(aligned.iter().all(|s| s.singular.is_continuum()
                && s.branch.shoulder == aligned[0].branch.shoulder
                && angdiff(s.q[5], q[5]).abs() < 1e-12));
            assert!(aligned.iter().any(|s| same_config(&solver, s, &q, 1e-9)));
            let n = all_reach(&model, &solver, &target, &q);
            assert!(n == 4 || n == 6, "{n}");
            // From home: q6 = 0 kept, the rest follows.
            assert_eq!(all_reach(&model, &solver, &target, &home), n);
            let s = solver.solve_all(&mut ws, &target, &home).unwrap();
            assert!(s
                .as_slice()
                .iter()
                .filter(|s| s.singular.wrist_aligned)
                .all(|s| s.q[5].abs() < 1e-12));
        }
    }
    for q3 in [0.0, PI] {
        let q = [0.5, -0.8, q3, 0.3, 1.1, -0.4];
        let target = pose_of(&model, &mut ws, &q, "tool");
        // The generating shoulder and wrist see the elbow stretched (one solution for the
        // two elbows); the other three pairs carry axis 4's origin elsewhere.
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        let s: Vec<&Solution> = sols
            .as_slice()
            .iter()
            .filter(|s| s.singular.elbow_stretched)
            .collect();
        assert_eq!(s.len(), 1, "{:#?}", sols.as_slice());
        assert!(same_config(&solver, s[0], &q, 1e-6), "{:?}", s[0]);
        assert!(all_reach(&model, &solver, &target, &home) <= 7);
    }
    // Shoulder boundary: the point b where axes 5 and 6 meet is l6's origin; put it at the
    // distance d4 from axis 1 (the z axis), any orientation. b in the flange's frame is
    // (0, 0, -d6) (the flange is d6 along axis 6 from b).
    let d4 = UR5[3];
    let d6 = UR5[5];
    for (t, z) in [(0.4, 0.3), (2.5, -0.1)] {
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, t);
        let b = nalgebra::Vector3::new(d4 * f64::cos(t), d4 * f64::sin(t), z);
        let p = b - r * nalgebra::Vector3::new(0.0, 0.0, -d6);
        let target = Pose::from_parts(p.into(), r);
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        assert!(!sols.is_empty());
        assert!(sols.as_slice().iter().all(|s| s.singular.shoulder_boundary));
        assert!(all_reach(&model, &solver, &target, &home) <= 4);
    }
    // Out of reach, and b on axis 1.
    for p in [[3.0, 0.0, 0.5], [0.0, 0.0, 0.4]] {
        let target = Pose::from_parts(
            nalgebra::Vector3::from(p).into(),
            nalgebra::Rotation3::identity(),
        );
        let b_on_axis = Pose::from_parts(
            (nalgebra::Vector3::from(p) + nalgebra::Vector3::new(0.0, 0.0, d6)).into(),
            nalgebra::Rotation3::identity(),
        );
        for t in [target, b_on_axis] {
            assert_eq!(all_reach(&model, &solver, &t, &home), 0);
        }
    }
}

/// The UR5 through the one IK interface (the nearest solution within the limits, checked)
/// and without allocating.
#[test]
fn ur5_through_the_interface_without_allocating() {
    let model = ur(UR5);
    let mut solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    for seed in 0..50 {
        let q = model.random_configuration_seeded(seed);
        let target = pose_of(&model, &mut ws, &q, "tool");
        let before = allocations();
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        let unverified = solver.solve_all_unverified(&target, &home).unwrap();
        assert_eq!(allocations(), before);
        assert_eq!(sols.len(), unverified.len());
        let sol = solver
            .solve(model.frame("tool").unwrap(), &target, &Weights::ONES, &q)
            .unwrap();
        assert_eq!(sol.report.status, IkStatus::Success);
        let d = pose_diff(&pose_of(&model, &mut ws, &sol.config, "tool"), &target);
        assert!(d < 1e-9, "{d:e}");
        // From the generating configuration, the nearest solution is that configuration.
        let b = sol.branch.unwrap();
        assert!(b.distance < 1e-7, "{b:?}");
    }
}

/// The family's rules, each broken once: of no family (the general search takes the chain),
/// the reason naming the joints and the measured numbers.
#[test]
fn three_parallel_rules_broken_name_the_joints() {
    let base = ur(UR5);
    let tree = |f: &dyn Fn(&mut RigidBodyTree)| {
        let mut t = base.description().clone();
        f(&mut t);
        t.compile().unwrap()
    };
    // Joint 6's frame turned 0.01 rad more about its x: axis 6 tilts towards axis 5.
    let m = tree(&|t| {
        let mut j = t.body("l6").unwrap().joint().clone();
        let p = *j.joint_to_parent() * pose_from_xyz_rpy([0.0; 3], [0.01, 0.0, 0.0]);
        j.set_transforms(p, Pose::identity());
        t.replace_joint("l6", j).unwrap();
    });
    let why = |m: Model| {
        let s = AnalyticSolver::new(m, "tool").unwrap();
        assert_eq!(s.arrangement(), Arrangement::GeneralSearch);
        s.closed_form_refusal().unwrap().to_string()
    };
    let r = why(m);
    assert!(
        r.contains("'j6'") && r.contains("perpendicular") && r.contains("cosine"),
        "{r}"
    );
    // Axis 4 tilted 0.01 rad: axes 2, 3, 4 not parallel, no spherical wrist either.
    let m = tree(&|t| {
        let mut j = t.body("l4").unwrap().joint().clone();
        let p = *j.joint_to_parent() * pose_from_xyz_rpy([0.0; 3], [0.01, 0.0, 0.0]);
        j.set_transforms(p, Pose::identity());
        t.replace_joint("l4", j).unwrap();
    });
    let r = why(m);
    assert!(r.contains("do not meet in one point"), "{r}");
}

/// Poses with fewer than 8 solutions are genuine: on 100 such UR5 poses, the numeric solver
/// (Levenberg-Marquardt) from 20 random guesses each finds no configuration reaching the pose
/// (to 1e-9) that the closed form lacks.
#[test]
fn ur5_fewer_than_8_solutions_miss_nothing_numeric_ik_finds() {
    use armlab::ik::{new_solver, Algorithm, IkParams};
    use rand::Rng;
    let model = std::sync::Arc::new(ur(UR5));
    let tool = model.frame("tool").unwrap();
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let params = IkParams::levenberg_marquardt();
    let mut num = new_solver(model.clone(), Algorithm::LevenbergMarquardt, params, tool).unwrap();
    let mut ws = model.workspace();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(77);
    let home = model.home_configuration();
    let (mut poses, mut found) = (0, 0);
    while poses < 100 {
        let q = model.random_configuration(&mut rng);
        let target = pose_of(&model, &mut ws, &q, "tool");
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        if sols.len() == 8 {
            continue;
        }
        poses += 1;
        for _ in 0..20 {
            let g: Vec<f64> = (0..6).map(|_| rng.random_range(-PI..PI)).collect();
            let r = num.solve(tool, &target, &Weights::ONES, &g).unwrap();
            let p = pose_of(&model, &mut ws, &r.config, "tool");
            if pose_diff(&p, &target) > 1e-9 {
                continue;
            }
            found += 1;
            assert!(
                sols.as_slice()
                    .iter()
                    .any(|s| (0..6).all(|k| angdiff(s.q[k], r.config[k]).abs() < 1e-4)),
                "{q:?}: numeric {:?} not among {:#?}",
                r.config,
                sols.as_slice()
            );
        }
    }
    assert!(found > 200, "{found} numeric solutions compared");
}
