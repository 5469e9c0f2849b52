//! Closed-form IK: round trips on random configurations of two arms, every kind of singularity,
//! branch names checked against the geometry of the model's own frames (which chain is of
//! which family, and the refusals: `ik_refusals`).
//!
//! Pose checks use the public `forward_kinematics` (not the solver's own error fields) and
//! compare the 4x4 matrices entry by entry.

use armlab::ik::analytic::{AnalyticSolver, Elbow, Shoulder, Solution, Wrist};
use armlab::spatial::{angdiff, pose_from_xyz_rpy, wrap_to_pi, Pose};
use armlab::{Error, Joint, Model, RigidBody, RigidBodyTree};
use rand::SeedableRng;

use crate::alloc::allocations;
use crate::common::{pose_diff, pose_of};

pub(crate) fn mover6() -> Model {
    armlab::robots::mover6().unwrap().compile().unwrap()
}

/// A Puma-560-like arm with offsets, built here with the tree API: a tilted fixed mount (so no
/// axis is a principal axis of the base), a shoulder offset of 0.15 m along axis 2 (0.24 then
/// -0.09), an elbow offset (0.0203 m), a spherical wrist, a fixed flange with an offset and a
/// rotation, and joints 4 and 6 with limits wider than 2 pi.
fn puma_like() -> Model {
    let mut t = RigidBodyTree::new("world").unwrap();
    let mut add = |name: &str, parent: &str, joint: Joint, xyz: [f64; 3], rpy: [f64; 3]| {
        let mut b = RigidBody::new(name).unwrap();
        let mut j = joint;
        j.set_transforms(pose_from_xyz_rpy(xyz, rpy), Pose::identity());
        b.set_joint(j);
        t.add_body(b, parent).unwrap();
    };
    let rev = |n: &str, axis: [f64; 3], lim: f64| {
        let mut j = Joint::revolute(n, axis).unwrap();
        j.set_position_limits(-lim, lim).unwrap();
        j
    };
    add(
        "mount",
        "world",
        Joint::fixed("mount_fix").unwrap(),
        [0.1, -0.2, 0.05],
        [0.1, -0.2, 0.3],
    );
    add(
        "l1",
        "mount",
        rev("j1", [0.0, 0.0, 1.0], 2.8),
        [0.0, 0.0, 0.67],
        [0.0; 3],
    );
    add(
        "l2",
        "l1",
        rev("j2", [0.0, 1.0, 0.0], 2.0),
        [0.0, 0.24, 0.0],
        [0.0; 3],
    );
    add(
        "l3",
        "l2",
        rev("j3", [0.0, 1.0, 0.0], 2.5),
        [0.4318, -0.09, 0.0],
        [0.0; 3],
    );
    add(
        "l4",
        "l3",
        rev("j4", [0.0, 0.0, 1.0], 4.6),
        [0.0203, 0.0, 0.2],
        [0.0; 3],
    );
    add(
        "l5",
        "l4",
        rev("j5", [0.0, 1.0, 0.0], 1.9),
        [0.0, 0.0, 0.2318],
        [0.0; 3],
    );
    add(
        "l6",
        "l5",
        rev("j6", [0.0, 0.0, 1.0], 4.6),
        [0.0; 3],
        [0.0; 3],
    );
    add(
        "tool",
        "l6",
        Joint::fixed("flange").unwrap(),
        [0.01, 0.02, 0.1],
        [0.3, 0.2, 0.1],
    );
    t.compile().unwrap()
}

/// Whether `sol` equals the chain part of `q` modulo 2 pi (at an aligned wrist, only the sum or
/// difference of q4 and q6 is fixed: compare that).
fn same_config(solver: &AnalyticSolver, sol: &Solution, q: &[f64], tol: f64) -> bool {
    let idx = solver.q_indices();
    let d = |k: usize| angdiff(sol.q[k], q[idx[k]]).abs();
    if sol.singular.wrist_aligned {
        let same_dir = wrap_to_pi(q[idx[4]]).abs() < 1.0;
        let comb = |a: f64, b: f64| if same_dir { a + b } else { a - b };
        [0, 1, 2, 4].iter().all(|&k| d(k) < tol)
            && angdiff(comb(sol.q[3], sol.q[5]), comb(q[idx[3]], q[idx[5]])).abs() < tol
    } else {
        (0..6).all(|k| d(k) < tol)
    }
}

/// 10,000 random configurations: the original is among the solutions and every solution
/// reproduces the pose to 1e-9; the branch names of one pose are all different.
fn round_trips(model: &Model, body: &str, seed: u64, min_with_8: usize) {
    let solver = AnalyticSolver::new(model.clone(), body).unwrap();
    let mut ws = model.workspace();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let home = model.home_configuration();
    let mut counts = [0usize; 9];
    for i in 0..10_000 {
        let q = model.random_configuration(&mut rng);
        let target = pose_of(model, &mut ws, &q, body);
        let q0 = if i % 2 == 0 {
            home.clone()
        } else {
            model.random_configuration(&mut rng)
        };
        let sols = solver.solve_all(&mut ws, &target, &q0).unwrap();
        counts[sols.len()] += 1;
        assert!(
            sols.as_slice()
                .iter()
                .any(|s| same_config(&solver, s, &q, 1e-7)),
            "config {i} {q:?} not among {:#?}",
            sols.as_slice()
        );
        for s in &sols {
            let full = solver.config(s, &q0);
            let p = pose_of(model, &mut ws, &full, body);
            assert!(
                pose_diff(&p, &target) < 1e-9,
                "config {i}: {s:?} misses by {}",
                pose_diff(&p, &target)
            );
            let v = model.limit_violations(&full);
            assert_eq!(s.within_limits, v.is_empty(), "{s:?} {v:?}");
        }
        for (a, s) in sols.as_slice().iter().enumerate() {
            for t in &sols.as_slice()[a + 1..] {
                assert_ne!(s.branch, t.branch, "config {i}: two solutions named alike");
            }
        }
        // Within the limits first, then by distance.
        for w in sols.as_slice().windows(2) {
            assert!(
                (w[0].within_limits && !w[1].within_limits)
                    || (w[0].within_limits == w[1].within_limits && w[0].distance <= w[1].distance)
            );
        }
    }
    // Generic poses have all 8 branches.
    assert!(counts[8] >= min_with_8, "solution counts {counts:?}");
}

#[test]
fn mover6_round_trips() {
    round_trips(&mover6(), "link6", 1, 9_000);
}

#[test]
fn puma_like_round_trips() {
    round_trips(&puma_like(), "tool", 2, 9_000);
}

/// An arm whose axes 1 and 2 intersect and axes 2 and 3 are perpendicular (the other solved
/// arrangement): joint 3 turns about x, 0.05 forward and 0.3 up from the shoulder.
fn intersecting_shoulder() -> Model {
    let mut t = RigidBodyTree::new("base").unwrap();
    let rows: [(&str, [f64; 3], [f64; 3]); 6] = [
        ("j1", [0.0, 0.0, 1.0], [0.0, 0.0, 0.35]),
        ("j2", [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]),
        ("j3", [1.0, 0.0, 0.0], [0.05, 0.0, 0.3]),
        ("j4", [0.0, 0.0, 1.0], [0.0, 0.1, 0.05]),
        ("j5", [0.0, 1.0, 0.0], [0.0, 0.0, 0.25]),
        ("j6", [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]),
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
    let mut tool = RigidBody::new("tool").unwrap();
    let mut j = Joint::fixed("flange").unwrap();
    j.set_transforms(
        pose_from_xyz_rpy([0.02, 0.0, 0.08], [0.1, 0.2, 0.3]),
        Pose::identity(),
    );
    tool.set_joint(j);
    t.add_body(tool, "l6").unwrap();
    t.compile().unwrap()
}

#[test]
fn intersecting_shoulder_round_trips() {
    let model = intersecting_shoulder();
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    assert_eq!(
        solver.arrangement(),
        armlab::ik::analytic::Arrangement::TwoIntersecting
    );
    // Not every pose has all 8 here (the q3 equation has fewer roots near the reach's edges).
    round_trips(&model, "tool", 3, 1_000);
}

/// The branch names against the model's own frames (not the solver's internals): for the
/// Mover6, link2's origin is on axis 2 (the shoulder), link3's on axis 3 (the elbow), link5's at
/// the wrist centre; link1's x axis is the direction the arm faces.
#[test]
fn mover6_branch_names_match_the_geometry() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let f = |n: &str| model.frame(n).unwrap();
    for seed in 0..300 {
        let q = model.random_configuration_seeded(seed);
        let target = pose_of(&model, &mut ws, &q, "link6");
        for s in &solver.solve_all(&mut ws, &target, &home).unwrap() {
            let full = solver.config(s, &home);
            let kin = model.forward_kinematics(&mut ws, &full).unwrap();
            let (l1, sh, el, wc) = (
                kin.pose(f("link1")),
                kin.pose(f("link2")),
                kin.pose(f("link3")),
                kin.pose(f("link5")),
            );
            let front = (wc.translation.vector - l1.translation.vector)
                .dot(&l1.rotation.matrix().column(0));
            assert_eq!(s.branch.shoulder == Shoulder::Front, front >= 0.0, "{s:?}");
            let dl = wc.translation.vector - sh.translation.vector;
            let de = el.translation.vector - sh.translation.vector;
            let n = de - dl * (dl.dot(&de) / dl.norm_squared());
            assert_eq!(s.branch.elbow == Elbow::Up, n.z > 0.0, "{s:?}");
            assert_eq!(
                s.branch.wrist == Wrist::NotFlipped,
                wrap_to_pi(s.q[4]) >= 0.0,
                "{s:?}"
            );
        }
    }
}

#[test]
fn mover6_home_is_elbow_up_front_and_a_wrist_continuum() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let target = pose_of(&model, &mut ws, &home, "link6");
    let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
    let best = sols.nearest().unwrap();
    assert!(best.distance < 1e-12, "{best:?}");
    assert_eq!(
        (best.branch.shoulder, best.branch.elbow),
        (Shoulder::Front, Elbow::Up)
    );
    assert!(best.singular.wrist_aligned && best.singular.is_continuum());
}

/// Wrist aligned: q5 = 0 on the Mover6 puts axes 4 and 6 on one line. The solution of that
/// branch is flagged, only q4 + q6 matches the original, and of that continuum it is the member
/// within the limits nearest the reference `(q4_ref, q6_ref)` (issue #14): checked against a
/// brute-force scan of the continuum.
#[test]
fn wrist_aligned_continuum() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    for (k, q) in [
        [0.3, 0.2, -0.5, 0.7, 0.0, -0.4],
        [-1.0, -0.6, 0.9, -1.2, 0.0, 1.5],
    ]
    .iter()
    .enumerate()
    {
        let target = pose_of(&model, &mut ws, q, "link6");
        for q4_ref in [0.0, 1.0, -2.0] {
            let mut q0 = model.home_configuration();
            q0[3] = q4_ref;
            let sols = solver.solve_all(&mut ws, &target, &q0).unwrap();
            let s = sols
                .as_slice()
                .iter()
                .find(|s| same_config(&solver, s, q, 1e-9))
                .unwrap_or_else(|| panic!("case {k}: {:#?}", sols.as_slice()));
            assert!(s.singular.wrist_aligned, "{s:?}");
            assert!(angdiff(s.q[3] + s.q[5], q[3] + q[5]).abs() < 1e-9);
            let (lo, hi) = (model.lower_limits(), model.upper_limits());
            assert!((3..6)
                .step_by(2)
                .all(|k| s.q[k] >= lo[k] && s.q[k] <= hi[k]));
            // Every member q4 on a 1e-4 rad grid, q6 = sum - q4 + 2 pi k within the limits.
            let dist = |a: f64, b: f64| (a - q4_ref).powi(2) + (b - q0[5]).powi(2);
            let sum = q[3] + q[5];
            let mut scan = f64::INFINITY;
            let steps = ((hi[3] - lo[3]) / 1e-4) as usize;
            for i in 0..=steps {
                let a = lo[3] + i as f64 * 1e-4;
                for k in -2..=2 {
                    let b = sum - a + std::f64::consts::TAU * f64::from(k);
                    if b >= lo[5] && b <= hi[5] {
                        scan = scan.min(dist(a, b));
                    }
                }
            }
            let got = dist(s.q[3], s.q[5]);
            assert!(
                got <= scan + 1e-6,
                "case {k}, q4_ref {q4_ref}: {got} > {scan}"
            );
            for s in &sols {
                let p = pose_of(&model, &mut ws, &solver.config(s, &q0), "link6");
                assert!(pose_diff(&p, &target) < 1e-9);
            }
        }
    }
}

/// Shoulder over the base axis: a target whose wrist centre is on axis 1 (x = y = 0). The
/// Mover6's wrist centre is link6's origin minus 0.055 m along link6's z (joint6's origin is
/// 0.055 along link5's z and joint6 turns about z). q1 is then free: it keeps the reference's.
#[test]
fn shoulder_on_axis_continuum() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let r = armlab::spatial::rpy2rotm([0.4, -0.3, 1.1]);
    let wc = nalgebra::Vector3::new(0.0, 0.0, 0.6);
    let p = wc + r * nalgebra::Vector3::new(0.0, 0.0, 0.055);
    let target = Pose::from_parts(p.into(), nalgebra::Rotation3::from_matrix_unchecked(r));
    for q1_ref in [0.0, 0.7, -1.9] {
        let mut q0 = model.home_configuration();
        q0[0] = q1_ref;
        let sols = solver.solve_all(&mut ws, &target, &q0).unwrap();
        assert!(!sols.is_empty());
        for s in &sols {
            assert!(
                s.singular.shoulder_on_axis && s.singular.is_continuum(),
                "{s:?}"
            );
            assert!(angdiff(s.q[0], q1_ref).abs() < 1e-12);
            let pose = pose_of(&model, &mut ws, &solver.config(s, &q0), "link6");
            assert!(pose_diff(&pose, &target) < 1e-9);
        }
        // Two elbows times two wrists.
        assert_eq!(sols.len(), 4);
    }
}

/// Elbow stretched: the forearm's line from axis 3 to the wrist centre is (0.29, 0, 0.06) in
/// link3's axes at q3 = 0 (joint5 0.29 along link3's z, now +x, and joint4 0.06 up), and the
/// upper arm points up; q3 = -atan2(0.29, 0.06) turns the forearm onto the upper arm's line.
/// The two elbow branches merge: 2 shoulders x 2 wrists.
#[test]
fn elbow_stretched() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let q = [0.4, 0.3, -(0.29f64.atan2(0.06)), 0.5, 0.6, -0.2];
    let target = pose_of(&model, &mut ws, &q, "link6");
    let home = model.home_configuration();
    let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
    assert_eq!(sols.len(), 4, "{:#?}", sols.as_slice());
    assert!(sols.as_slice().iter().all(|s| s.singular.elbow_stretched));
    assert!(sols
        .as_slice()
        .iter()
        .any(|s| same_config(&solver, s, &q, 1e-7)));
    for s in &sols {
        let p = pose_of(&model, &mut ws, &solver.config(s, &home), "link6");
        assert!(pose_diff(&p, &target) < 1e-9);
    }
}

#[test]
fn out_of_reach_has_no_solution() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    // The Mover6 reaches about 0.19 + 0.296 + 0.055 m from its shoulder: 2 m is far out.
    let target = pose_from_xyz_rpy([2.0, 0.0, 0.5], [0.0; 3]);
    let sols = solver
        .solve_all(&mut ws, &target, &model.home_configuration())
        .unwrap();
    assert!(sols.is_empty() && sols.nearest().is_none());
}

/// Through the one IK interface the closed form answers the solution nearest the initial guess
/// (within the limits, or of all with `enforce_joint_limits` off): the nearest found here by
/// computing every solution's distance from the guess, on guesses inside and far outside the
/// limits. (The interface picks it without sorting the solutions.)
#[test]
fn the_interface_answers_the_nearest_solution() {
    use armlab::ik::{new_solver, Algorithm, IkParams, IkSolution, Weights};
    use rand::Rng;
    let model = std::sync::Arc::new(mover6());
    let mut ws = model.workspace();
    let body = model.frame("link6").unwrap();
    let solver = AnalyticSolver::new((*model).clone(), "link6").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
    let mut out = IkSolution::new(6);
    let weights = Weights::new([1.0; 6]).unwrap();
    for enforce in [true, false] {
        let params = IkParams {
            enforce_joint_limits: enforce,
            ..IkParams::for_algorithm(Algorithm::Analytic)
        };
        let mut ik = new_solver(model.clone(), Algorithm::Analytic, params, body).unwrap();
        let mut picked = 0;
        for _ in 0..300 {
            let q = model.random_configuration(&mut rng);
            let target = pose_of(&model, &mut ws, &q, "link6");
            let guess: Vec<f64> = (0..6).map(|_| rng.random_range(-5.0..5.0)).collect();
            ik.solve_into(body, &target, &weights, &guess, &mut out)
                .unwrap();
            let sols = solver.solve_all(&mut ws, &target, &guess).unwrap();
            let dist = |s: &Solution| -> f64 {
                s.q.iter()
                    .zip(&guess)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            };
            let best = sols
                .as_slice()
                .iter()
                .filter(|s| !enforce || s.within_limits)
                .map(|s| (dist(s), s))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let Some((_, best)) = best else {
                assert!(out.branch.is_none());
                continue;
            };
            picked += 1;
            assert_eq!(out.branch.map(|b| b.branch), Some(best.branch));
            assert!(same_config(&solver, best, &out.config, 1e-12));
        }
        assert!(picked > 250, "{picked} of 300 targets had a solution");
    }
}

#[test]
fn nearest_seeds_from_the_reference() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
    let target = pose_of(&model, &mut ws, &q, "link6");
    // From a guess close to q, the nearest solution is q itself.
    let guess = [0.35, -0.1, 0.3, 0.4, 0.7, -0.6];
    let s = solver.nearest(&mut ws, &target, &guess).unwrap().unwrap();
    assert!(same_config(&solver, &s, &q, 1e-9) && s.within_limits);
    let expected: f64 = q
        .iter()
        .zip(&guess)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    assert!((s.distance - expected).abs() < 1e-9);
}

#[test]
fn bad_inputs_are_errors() {
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let target = pose_from_xyz_rpy([0.3, 0.0, 0.3], [0.0; 3]);
    assert!(matches!(
        solver.solve_all(&mut ws, &target, &[0.0; 5]),
        Err(Error::ConfigLength { .. })
    ));
    assert!(matches!(
        solver.solve_all(&mut ws, &target, &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]),
        Err(Error::NonFiniteConfig { .. })
    ));
    let mut bad = target;
    bad.translation.vector.x = f64::INFINITY;
    assert!(matches!(
        solver.solve_all(&mut ws, &bad, &[0.0; 6]),
        Err(Error::NonFinite { .. })
    ));
    let other = mover6();
    let mut ws_other = other.workspace();
    assert!(solver.solve_all(&mut ws_other, &target, &[0.0; 6]).is_err());
    assert!(matches!(
        AnalyticSolver::new(model.clone(), "nope"),
        Err(Error::UnknownBody { .. })
    ));
}

#[test]
fn unverified_gives_the_same_solutions() {
    let model = puma_like();
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    for seed in 0..200 {
        let q = model.random_configuration_seeded(seed);
        let target = pose_of(&model, &mut ws, &q, "tool");
        let a = solver.solve_all(&mut ws, &target, &home).unwrap();
        let b = solver.solve_all_unverified(&target, &home).unwrap();
        assert_eq!(a.len(), b.len());
        for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
            assert_eq!(
                (x.q, x.branch, x.within_limits),
                (y.q, y.branch, y.within_limits)
            );
            assert!(y.position_error.is_nan() && x.position_error < 1e-9);
        }
    }
}

/// Shoulder boundary on the Puma-like arm: its wrist centre sits 0.15 m off the plane of axes
/// 1 and 2 (0.24 - 0.09 along axis 2), so it cannot come nearer axis 1 than 0.15 m; exactly
/// there the two shoulder branches merge. In the mount frame axis 1 is z through
/// (0, 0, 0.67); joint 6's origin is the wrist centre, and the tool is the fixed flange
/// (0.01, 0.02, 0.1; rpy 0.3, 0.2, 0.1) after link l6, whose orientation can be anything.
#[test]
fn shoulder_boundary_merges_the_shoulder_branches() {
    let model = puma_like();
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let mount = pose_from_xyz_rpy([0.1, -0.2, 0.05], [0.1, -0.2, 0.3]);
    let flange = pose_from_xyz_rpy([0.01, 0.02, 0.1], [0.3, 0.2, 0.1]);
    let home = model.home_configuration();
    for t in [0.3f64, 2.0] {
        let wc = nalgebra::Point3::new(0.15 * t.cos(), 0.15 * t.sin(), 0.67 + 0.5);
        let l6 = Pose::from_parts(
            (mount * wc).coords.into(),
            mount.rotation * nalgebra::Rotation3::from_euler_angles(0.2, -0.4, t),
        );
        let target = l6 * flange;
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        // One shoulder x two elbows x two wrists.
        assert_eq!(sols.len(), 4, "{:#?}", sols.as_slice());
        for s in &sols {
            assert!(s.singular.shoulder_boundary, "{s:?}");
            let p = pose_of(&model, &mut ws, &solver.config(s, &home), "tool");
            assert!(pose_diff(&p, &target) < 1e-9, "{}", pose_diff(&p, &target));
        }
    }
}

#[test]
fn solving_does_not_allocate() {
    for (model, body) in [
        (mover6(), "link6"),
        (puma_like(), "tool"),
        (intersecting_shoulder(), "tool"),
    ] {
        let solver = AnalyticSolver::new(model.clone(), body).unwrap();
        let mut ws = model.workspace();
        let q = model.random_configuration_seeded(7);
        let target = pose_of(&model, &mut ws, &q, body);
        let home = model.home_configuration();
        let before = allocations();
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        let unverified = solver.solve_all_unverified(&target, &home).unwrap();
        let nearest = solver.nearest(&mut ws, &target, &home).unwrap();
        assert_eq!(allocations(), before, "{body}");
        assert!(!sols.is_empty() && sols.len() == unverified.len());
        let _ = nearest;
        // The counter does count: a Vec allocates.
        let v = vec![1.0f64; 3];
        assert_eq!(allocations(), before + 1);
        drop(v);
    }
}

/// The forward kinematics every solution is checked with (the chain's own product of
/// exponentials) is an independent computation that agrees with the model's forward
/// kinematics (joint frames, fixed joints and all) at 10,000 random configurations per arm,
/// including angles far outside one turn.
#[test]
fn checking_kinematics_equal_the_models() {
    for (model, body) in [
        (mover6(), "link6"),
        (puma_like(), "tool"),
        (intersecting_shoulder(), "tool"),
    ] {
        let solver = AnalyticSolver::new(model.clone(), body).unwrap();
        let mut ws = model.workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let idx = solver.q_indices();
        let mut worst = 0.0f64;
        for i in 0..10_000 {
            let mut q = model.random_configuration(&mut rng);
            if i % 10 == 0 {
                for v in q.iter_mut() {
                    *v *= 7.0;
                }
            }
            let qc: [f64; 6] = std::array::from_fn(|k| q[idx[k]]);
            let by_model = pose_of(&model, &mut ws, &q, body);
            worst = worst.max(pose_diff(&solver.chain_pose(&qc), &by_model));
        }
        assert!(worst < 1e-12, "{body}: {worst:e}");
    }
}

/// At the wrist singularity (q5 = 0 on the Mover6, axes 4 and 6 aligned) only q4 + q6 is
/// fixed. A target made from joints within the limits must come back with a member of that
/// continuum within the limits, the one nearest the initial guess: before, a target from
/// (q4, q6) = (85, 92) degrees came back as (0, 177) and was refused.
#[test]
fn wrist_continuum_yields_a_member_within_the_limits_nearest_the_guess() {
    use rand::Rng;
    let model = mover6();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let (lo, hi) = (model.lower_limits().to_vec(), model.upper_limits().to_vec());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let deg = f64::to_radians;
    let mut cases = vec![[0.2, 0.1, -0.3, deg(85.0), 0.0, deg(92.0)]];
    for _ in 0..100 {
        let mut q: [f64; 6] = std::array::from_fn(|k| rng.random_range(lo[k]..hi[k]));
        q[4] = 0.0;
        cases.push(q);
    }
    for q in cases {
        let target = pose_of(&model, &mut ws, &q, "link6");
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        // The branch of the generating arm (q1..q3 and q5 as made): the aligned one.
        let s = sols
            .as_slice()
            .iter()
            .find(|s| same_config(&solver, s, &q, 1e-9))
            .unwrap_or_else(|| panic!("{q:?}: the generating branch is missing"));
        assert!(s.singular.wrist_aligned, "{s:?}");
        assert!(s.within_limits, "{q:?}: {s:?}");
        let c = solver.config(s, &home);
        assert!((0..6).all(|k| c[k] >= lo[k] && c[k] <= hi[k]), "{c:?}");
        let reached = pose_of(&model, &mut ws, &c, "link6");
        let d = pose_diff(&reached, &target);
        assert!(d < 1e-9, "{d}");
        // Of the continuum q4 + q6 = sum within the limits, the member nearest the guess
        // (home: q4 = q6 = 0), by a brute-force scan on a 1e-4 rad grid.
        let sum = q[3] + q[5];
        let dist = |a: f64, b: f64| (a - home[3]).powi(2) + (b - home[5]).powi(2);
        let mut scan = f64::INFINITY;
        let steps = ((hi[3] - lo[3]) / 1e-4) as usize;
        for i in 0..=steps {
            let a = lo[3] + i as f64 * 1e-4;
            for k in -2..=2 {
                let b = sum - a + std::f64::consts::TAU * f64::from(k);
                if b >= lo[5] && b <= hi[5] {
                    scan = scan.min(dist(a, b));
                }
            }
        }
        let got = dist(c[3], c[5]);
        assert!(got <= scan + 1e-6, "{q:?}: {got} > {scan}");
    }
}
