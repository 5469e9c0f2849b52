//! The general search of the closed-form solver ([`Arrangement::GeneralSearch`], issue 14
//! item 4): 6R chains of no closed-form family, solved by a search over two joints with the
//! other four in closed form.
//!
//! Every solution is checked with the model's own `forward_kinematics` (not the solver's
//! error fields), entry by entry of the 4x4 matrices; completeness is measured as the fraction
//! of targets whose generating configuration is among the solutions.

use armlab::ik::analytic::{AnalyticSolver, Arrangement, Solution, Solutions, Unsupported};
use armlab::ik::{new_solver, Algorithm, IkParams, IkStatus, IkWarning, Weights};
use armlab::spatial::{angdiff, pose_from_xyz_rpy, Pose};
use armlab::{Error, Model, RigidBodyTree};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

use crate::alloc::allocations;
use crate::common::{pose_diff, pose_of};
use crate::ik_families::{puma_perturbed, serial, ur, Row, UR5};

/// A random 6R chain: each joint's frame at a random offset (each coordinate in
/// `[-0.3, 0.3]` m) and orientation (roll, pitch, yaw in `[-pi, pi]`) from the one before,
/// turning about a random axis of its frame, limits `+-pi`; a tool at a random offset. No two
/// axes meet or are parallel (checked: the least distance of two non-parallel axes and the
/// least angle of two axes are reported by [`general_position`]).
fn random_chain(rng: &mut impl Rng) -> Model {
    let names = ["l1", "l2", "l3", "l4", "l5", "l6", "tool"];
    let mut v = |r: f64| -> [f64; 3] { std::array::from_fn(|_| rng.random_range(-r..r)) };
    let rows: Vec<Row> = names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let xyz = v(0.3);
            let rpy = v(PI);
            let a = v(1.0);
            let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-3);
            let joint = (k < 6).then_some((a.map(|x| x / norm), PI));
            (*n, joint, xyz, rpy)
        })
        .collect();
    serial(&rows)
}

/// The least angle between two axes of the chain (radians) and the least distance between
/// two consecutive axes (metres), at the zero configuration.
fn general_position(model: &Model) -> (f64, f64) {
    let mut ws = model.workspace();
    let kin = model.forward_kinematics(&mut ws, &[0.0; 6]).unwrap();
    let lines: Vec<_> = ["l1", "l2", "l3", "l4", "l5", "l6"]
        .iter()
        .map(|b| {
            let (h, o) = kin.joint_axis_world(model.frame(b).unwrap());
            (h.normalize(), o)
        })
        .collect();
    let mut angle = f64::INFINITY;
    let mut dist = f64::INFINITY;
    for a in 0..6 {
        for b in a + 1..6 {
            let (ha, oa) = lines[a];
            let (hb, ob) = lines[b];
            let n = ha.cross(&hb);
            angle = angle.min(n.norm().asin().min(PI - n.norm().asin()));
            if b == a + 1 {
                dist = dist.min((ob - oa).dot(&n.normalize()).abs());
            }
        }
    }
    (angle, dist)
}

/// Whether the solution equals the chain part of `q`, joint by joint, modulo 2 pi.
fn same_config(solver: &AnalyticSolver, sol: &Solution, q: &[f64], tol: f64) -> bool {
    let idx = solver.q_indices();
    (0..6).all(|k| angdiff(sol.q[k], q[idx[k]]).abs() < tol)
}

/// The checks every searched pose passes: flagged as possibly incomplete, every solution
/// reproduces the target by the model's FK to 1e-9 (entries of the 4x4 matrices), the
/// solutions are distinct, named `1 .. n of n` once each, within the limits first then by
/// distance.
fn check_searched(
    model: &Model,
    solver: &AnalyticSolver,
    body: &str,
    target: &Pose,
    q0: &[f64],
    sols: &Solutions,
) {
    let mut ws = model.workspace();
    assert!(sols.may_miss_solutions());
    let n = sols.len();
    let mut seen = vec![false; n];
    for (i, s) in sols.as_slice().iter().enumerate() {
        let p = pose_of(model, &mut ws, &solver.config(s, q0), body);
        let d = pose_diff(&p, target);
        assert!(d <= 1e-9, "{s:?} misses by {d:e}");
        assert!(s.position_error <= 1e-10 && s.orientation_error <= 1e-10);
        let r = s
            .branch
            .search
            .expect("a searched solution is named by the search");
        assert_eq!(usize::from(r.found), n);
        assert!(!seen[usize::from(r.index) - 1], "{r:?} twice");
        seen[usize::from(r.index) - 1] = true;
        assert!(s.branch.to_string().contains("may miss"), "{}", s.branch);
        for t in &sols.as_slice()[..i] {
            assert!((0..6).any(|k| angdiff(s.q[k], t.q[k]).abs() > 1e-6));
            assert!(
                (t.within_limits, t.distance) <= (s.within_limits, s.distance)
                    || (t.within_limits && !s.within_limits)
            );
        }
    }
}

/// One round trip: the target made by the model's FK of `q` at `body`, solved from `q0`, every
/// solution checked ([`check_searched`]). Returns whether `q` is among the solutions and how
/// many there are.
fn searched_round_trip(
    model: &Model,
    solver: &AnalyticSolver,
    ws: &mut armlab::Workspace,
    body: &str,
    q: &[f64],
    q0: &[f64],
) -> (bool, usize) {
    let target = pose_of(model, ws, q, body);
    let sols = solver.solve_all(ws, &target, q0).unwrap();
    check_searched(model, solver, body, &target, q0, &sols);
    let found = sols
        .as_slice()
        .iter()
        .any(|s| same_config(solver, s, q, 1e-6));
    (found, sols.len())
}

/// Round trips on `chains` random chains, `per` targets each made by the model's FK of random
/// configurations within the limits: every solution checked ([`check_searched`]). Returns
/// (targets, targets whose generating configuration was found, solutions).
fn round_trips(seed: u64, chains: usize, per: usize) -> (usize, usize, usize) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (mut total, mut hit, mut nsol) = (0, 0, 0);
    for _ in 0..chains {
        let model = random_chain(&mut rng);
        let (angle, dist) = general_position(&model);
        assert!(angle > 1e-3 && dist > 1e-4, "{angle} {dist}");
        let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
        assert_eq!(solver.arrangement(), Arrangement::GeneralSearch);
        assert!(solver.may_miss_solutions() && solver.closed_form_refusal().is_some());
        let mut ws = model.workspace();
        for i in 0..per {
            let q = model.random_configuration(&mut rng);
            let q0 = if i % 2 == 0 {
                model.home_configuration()
            } else {
                model.random_configuration(&mut rng)
            };
            let (found, n) = searched_round_trip(&model, &solver, &mut ws, "tool", &q, &q0);
            total += 1;
            nsol += n;
            hit += usize::from(found);
        }
    }
    (total, hit, nsol)
}

/// 200 targets on 20 random chains in general position (no two axes meet or are parallel).
/// Measured: the generating configuration found for 200 of 200 targets, 4.31 solutions per
/// target (on 400 targets of 40 chains of another draw: 398, 99.5%); the floor is 97%.
#[test]
fn general_6r_round_trips_find_the_generating_configuration() {
    let (total, hit, nsol) = round_trips(7, 20, 10);
    let rate = hit as f64 / total as f64;
    eprintln!(
        "general 6R: generating configuration found for {hit} of {total} targets, {:.2} solutions per target",
        nsol as f64 / total as f64
    );
    assert!(rate >= 0.97, "{hit} of {total}");
    assert!(nsol as f64 / total as f64 >= 3.0, "{nsol} solutions");
}

/// Chains just beyond a family's tolerance (the closed form's refusals) are taken by the
/// search: a Puma-like arm with its wrist 1e-3 off spherical, and a UR5 with axis 4 tilted
/// 0.01 rad. Both have axes 2 and 3 parallel, which the search solves as such (joints 1
/// and 6 searched, joints 2 to 4 in closed form at each grid point). Measured: the
/// generating configuration found for 47 of 50 (Puma-like) and 50 of 50 (UR5); the floor is
/// 44.
#[test]
fn chains_beyond_a_family_go_to_the_search() {
    let tilted_ur5 = {
        let mut t: RigidBodyTree = ur(UR5).description().clone();
        let mut j = t.body("l4").unwrap().joint().clone();
        let p = *j.joint_to_parent() * pose_from_xyz_rpy([0.0; 3], [0.01, 0.0, 0.0]);
        j.set_transforms(p, Pose::identity());
        t.replace_joint("l4", j).unwrap();
        t.compile().unwrap()
    };
    for (model, want) in [
        (puma_perturbed(1e-3), "do not meet in one point"),
        (tilted_ur5, "do not meet in one point"),
    ] {
        let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
        assert_eq!(solver.arrangement(), Arrangement::GeneralSearch);
        let why = solver.closed_form_refusal().unwrap().to_string();
        assert!(why.contains(want), "{why}");
        let mut ws = model.workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut hit = 0;
        for _ in 0..50 {
            let q = model.random_configuration(&mut rng);
            let home = model.home_configuration();
            let (found, _) = searched_round_trip(&model, &solver, &mut ws, "tool", &q, &home);
            hit += usize::from(found);
        }
        eprintln!("{why}: generating configuration found for {hit} of 50");
        assert!(hit >= 44, "{why}: {hit} of 50");
    }
}

/// The families keep their own closed form: a UR5 and a Mover6 target is not sent to the
/// search (their solutions have the family's names, all of them, and no warning).
#[test]
fn families_keep_their_own_path() {
    let mover6 = armlab::robots::mover6().unwrap().compile().unwrap();
    for (model, body, arrangement) in [
        (ur(UR5), "tool", Arrangement::ThreeParallel),
        (mover6, "link6", Arrangement::TwoParallel),
    ] {
        let model = std::sync::Arc::new(model);
        let solver = AnalyticSolver::new(model.clone(), body).unwrap();
        assert_eq!(solver.arrangement(), arrangement);
        assert!(!solver.may_miss_solutions() && solver.closed_form_refusal().is_none());
        let mut ws = model.workspace();
        let q = model.random_configuration_seeded(5);
        let target = pose_of(&model, &mut ws, &q, body);
        let sols = solver
            .solve_all(&mut ws, &target, &model.home_configuration())
            .unwrap();
        assert!(!sols.may_miss_solutions() && sols.len() == 8);
        assert!(sols.as_slice().iter().all(|s| s.branch.search.is_none()));
        let frame = model.frame(body).unwrap();
        let mut ik =
            new_solver(model.clone(), Algorithm::Analytic, IkParams::bfgs(), frame).unwrap();
        let sol = ik
            .solve(frame, &target, &Weights::ONES, &model.home_configuration())
            .unwrap();
        assert!(sol.warnings.is_empty(), "{:?}", sol.warnings);
        assert!(sol.branch.unwrap().branch.search.is_none());
    }
}

/// Through the one IK interface: a general chain is accepted by the analytic solver; the
/// answer is a search solution (named so), with the warning that the search may miss
/// solutions, and reproduces the target by the model's FK.
#[test]
fn general_chain_through_the_interface() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let model = std::sync::Arc::new(random_chain(&mut rng));
    let tool = model.frame("tool").unwrap();
    let mut ik = new_solver(model.clone(), Algorithm::Analytic, IkParams::bfgs(), tool).unwrap();
    assert_eq!(ik.algorithm(), Algorithm::Analytic);
    let mut ws = model.workspace();
    let mut answered = 0;
    for _ in 0..10 {
        let q = model.random_configuration(&mut rng);
        let target = pose_of(&model, &mut ws, &q, "tool");
        let home = model.home_configuration();
        let sol = ik.solve(tool, &target, &Weights::ONES, &home).unwrap();
        let Some(IkWarning::SearchMayMissSolutions { found }) = sol.warnings.first().copied()
        else {
            panic!("{:?}", sol.warnings)
        };
        assert!(found >= 1, "the generating configuration at least");
        if let Some(b) = sol.branch {
            assert!(b.branch.search.is_some());
            assert_eq!(sol.report.status, IkStatus::Success);
            let d = pose_diff(&pose_of(&model, &mut ws, &sol.config, "tool"), &target);
            assert!(d <= 1e-9, "{d:e}");
            answered += 1;
        }
    }
    assert!(answered >= 8, "{answered}");
}

/// No panic on bad input: a NaN target is an error; a target out of reach gives no solution
/// (flagged as possibly incomplete); a chain whose axes are all parallel (no family, and the
/// search's inner problem degenerate) is refused with both reasons.
#[test]
fn bad_targets_and_degenerate_chains() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let model = random_chain(&mut rng);
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let mut nan = Pose::identity();
    nan.translation.vector.x = f64::NAN;
    assert!(matches!(
        solver.solve_all(&mut ws, &nan, &home),
        Err(Error::NonFinite { .. })
    ));
    let far = pose_from_xyz_rpy([50.0, 0.0, 0.0], [0.0; 3]);
    let sols = solver.solve_all(&mut ws, &far, &home).unwrap();
    assert!(sols.is_empty() && sols.may_miss_solutions());

    let z = [0.0, 0.0, 1.0];
    let rows: Vec<Row> = (0..6)
        .map(|k| {
            (
                ["l1", "l2", "l3", "l4", "l5", "l6"][k],
                Some((z, PI)),
                [0.2, 0.0, 0.0],
                [0.0; 3],
            )
        })
        .chain(std::iter::once(("tool", None, [0.1, 0.0, 0.0], [0.0; 3])))
        .collect();
    let planar = serial(&rows);
    match AnalyticSolver::new(planar, "tool") {
        Err(Error::NoClosedForm {
            reason: Unsupported::SearchDegenerate { family, why },
            ..
        }) => {
            assert!(!family.to_string().is_empty() && why.contains("degenerate"));
        }
        other => panic!("{other:?}"),
    }
}

/// Against an independent count: on 40 targets of 10 random chains, the numeric solver
/// (Levenberg-Marquardt) from 40 random guesses each; every distinct configuration it finds
/// reaching the target (to 1e-9 by FK) is looked for among the search's solutions. Measured:
/// the search has all 124 distinct solutions LM found, and 166 in all (4.15 per target, LM
/// 3.1); the floor is 95%.
#[test]
fn general_6r_has_what_numeric_ik_finds() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    // LM stops at its solution tolerance (1e-6 by default): asked for 1e-12 here, so that a
    // converged answer is a solution to 1e-9 by FK.
    let mut params = IkParams::levenberg_marquardt();
    params.solution_tolerance = 1e-12;
    let (mut numeric, mut missed, mut ours) = (0, 0, 0);
    for _ in 0..10 {
        let model = std::sync::Arc::new(random_chain(&mut rng));
        let tool = model.frame("tool").unwrap();
        let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
        let mut num = new_solver(
            model.clone(),
            Algorithm::LevenbergMarquardt,
            params.clone(),
            tool,
        )
        .unwrap();
        let mut ws = model.workspace();
        for _ in 0..4 {
            let q = model.random_configuration(&mut rng);
            let target = pose_of(&model, &mut ws, &q, "tool");
            let sols = solver
                .solve_all(&mut ws, &target, &model.home_configuration())
                .unwrap();
            ours += sols.len();
            let mut distinct: Vec<Vec<f64>> = Vec::new();
            for _ in 0..40 {
                let g = model.random_configuration(&mut rng);
                let r = num.solve(tool, &target, &Weights::ONES, &g).unwrap();
                let p = pose_of(&model, &mut ws, &r.config, "tool");
                let same = |a: &[f64], b: &[f64]| (0..6).all(|k| angdiff(a[k], b[k]).abs() < 1e-4);
                if pose_diff(&p, &target) > 1e-9 || distinct.iter().any(|d| same(d, &r.config)) {
                    continue;
                }
                numeric += 1;
                if !sols.as_slice().iter().any(|s| same(&s.q, &r.config)) {
                    missed += 1;
                }
                distinct.push(r.config.clone());
            }
        }
    }
    eprintln!(
        "general 6R vs LM: {} of {numeric} distinct numeric solutions found by the search; {ours} search solutions in all",
        numeric - missed
    );
    assert!(numeric > 80, "{numeric}");
    assert!(
        (numeric - missed) as f64 >= 0.95 * numeric as f64,
        "{missed} of {numeric} missed"
    );
}

/// The SO-100 arm of `example-robot-data` (`so_arm_description/urdf/so100.urdf`) to its jaw:
/// the five arm joints and the gripper's hinge make a real 6R chain of no family (axes 2, 3
/// and 4 parallel, but the hinge misses the wrist roll's axis by 2 cm). Joint origins, axes
/// and limits as in that file (its `1.57079` and `3.14158` kept as written).
fn so100_to_jaw() -> Model {
    use armlab::{Joint, RigidBody};
    /// Joint, child body, origin xyz and rpy, axis, limits.
    type JointRow<'a> = (&'a str, &'a str, [f64; 3], [f64; 3], [f64; 3], (f64, f64));
    #[allow(clippy::approx_constant)]
    let rows: [JointRow; 6] = [
        (
            "shoulder_pan",
            "shoulder",
            [0.0, -0.0452, 0.0165],
            [1.57079, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            (-2.0, 2.0),
        ),
        (
            "shoulder_lift",
            "upper_arm",
            [0.0, 0.1025, 0.0306],
            [-1.8, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            (0.0, 3.5),
        ),
        (
            "elbow_flex",
            "lower_arm",
            [0.0, 0.11257, 0.028],
            [1.57079, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            (-3.14158, 0.0),
        ),
        (
            "wrist_flex",
            "wrist",
            [0.0, 0.0052, 0.1349],
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            (-2.5, 1.2),
        ),
        (
            "wrist_roll",
            "gripper",
            [0.0, -0.0601, 0.0],
            [0.0, 1.57079, 0.0],
            [0.0, 1.0, 0.0],
            (-3.14158, 3.14158),
        ),
        (
            "gripper",
            "jaw",
            [-0.0202, -0.0244, 0.0],
            [0.0, 3.14158, 0.0],
            [0.0, 0.0, 1.0],
            (-0.2, 2.0),
        ),
    ];
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut parent = "base";
    for (joint, body, xyz, rpy, axis, (lo, hi)) in rows {
        let mut b = RigidBody::new(body).unwrap();
        let mut j = Joint::revolute(joint, axis).unwrap();
        j.set_position_limits(lo, hi).unwrap();
        j.set_transforms(pose_from_xyz_rpy(xyz, rpy), Pose::identity());
        b.set_joint(j);
        t.add_body(b, parent).unwrap();
        parent = body;
    }
    t.compile().unwrap()
}

/// A real description: the SO-100 to its jaw is solved by the search (the closed form says
/// why not: the hinge misses the roll axis by 2.020e-2 m). Measured: the generating
/// configuration found for 100 of 100 targets; the floor is 95.
#[test]
fn so100_to_its_jaw_by_the_search() {
    let model = so100_to_jaw();
    let solver = AnalyticSolver::new(model.clone(), "jaw").unwrap();
    assert_eq!(solver.arrangement(), Arrangement::GeneralSearch);
    let why = solver.closed_form_refusal().unwrap().to_string();
    assert!(
        why.contains("'wrist_roll' and 'gripper' do not meet") && why.contains("2.020e-2 m"),
        "{why}"
    );
    let mut ws = model.workspace();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(100);
    let (mut hit, mut n) = (0, 0);
    for _ in 0..100 {
        let q = model.random_configuration(&mut rng);
        let home = model.home_configuration();
        let (found, k) = searched_round_trip(&model, &solver, &mut ws, "jaw", &q, &home);
        n += k;
        hit += usize::from(found);
    }
    eprintln!("SO-100 to its jaw: generating configuration found for {hit} of 100, {n} solutions");
    assert!(hit >= 95, "{hit} of 100");
}

/// Bounded work and memory: one solve of the search allocates once (the grid's roots),
/// whatever the pose, and a family's solve (the Mover6's) not at all.
#[test]
fn the_search_allocates_once_per_solve() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let model = random_chain(&mut rng);
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    for i in 0..5 {
        let q = model.random_configuration(&mut rng);
        let target = if i == 4 {
            pose_from_xyz_rpy([50.0, 0.0, 0.0], [0.0; 3])
        } else {
            pose_of(&model, &mut ws, &q, "tool")
        };
        let before = allocations();
        let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
        assert_eq!(allocations() - before, 1, "{} solutions", sols.len());
    }
    let mover6 = armlab::robots::mover6().unwrap().compile().unwrap();
    let m6 = AnalyticSolver::new(mover6.clone(), "link6").unwrap();
    let mut ws6 = mover6.workspace();
    let target = pose_of(
        &mover6,
        &mut ws6,
        &[0.3, -0.2, 0.4, 0.5, 0.6, -0.7],
        "link6",
    );
    let home6 = mover6.home_configuration();
    let before = allocations();
    let sols = m6.solve_all(&mut ws6, &target, &home6).unwrap();
    assert_eq!((allocations() - before, sols.len()), (0, 8));
}
