//! Every closed-form solution of one Mover6 pose: armlab against the `ik-geo` crate (IK-Geo,
//! Elias and Wen 2022, `spherical_two_parallel`) on the same 10,000 poses, which both solve
//! completely (80,000 solutions each, counted before timing). Each call takes the next pose,
//! as the peer-bench kit's protocol does: a short cycle would let the branch predictor learn
//! the poses and flatter both.
//!
//! - `armlab/solve`: [`AnalyticSolver::solve`]: all branches, each checked by forward
//!   kinematics (the chain's product of exponentials from the solve's sines and cosines, with
//!   the true position and orientation errors; a miss over 1e-6 drops the branch), moved by
//!   `2 pi` into the joint limits where it can be, named, marked within/outside the limits
//!   and sorted by distance from the reference. Returned in a fixed-size array.
//! - `armlab/solve_unverified`: the same without the forward-kinematics check.
//! - `armlab/solve_unverified+model_fk_check`: `solve_unverified`, then each solution checked
//!   by the model's forward kinematics instead of the chain's product of exponentials: the
//!   alternative to keeping a second FK kernel in the closed form (see `docs/ik-analytic.md`).
//! - `ik-geo/ik`: `Robot::ik`: all branches as raw angles in `(-pi, pi]` with a flag for
//!   least-squares (inexact) ones, in a `Vec`. It checks nothing by forward kinematics, and
//!   does no limits, naming or sorting: the same solutions, less work than `armlab/solve`.
//!
//! - `general_6r/armlab/solve`: the general search for a 6R chain of no closed-form family
//!   (a seeded random chain, 16 poses): every solution it finds, each polished and checked.
//!
//! Run: `cargo bench -p armlab --bench analytic`.
//!
//! Instruction counts (repeatable where wall times are not, on a shared machine): with
//! `ARMLAB_ANALYTIC_LOOP=VARIANT:N` (`solve`, `unverified` or `ik-geo`) the binary skips
//! criterion, checks the solutions as above, and runs that variant `N` times over the 10,000 poses;
//! under `valgrind --tool=callgrind`, `(count at N) - (count at 0)` over `10,000 N` is the count
//! per pose.

// criterion's macros generate undocumented functions.
#![allow(missing_docs)]

use armlab::ik::analytic::AnalyticSolver;
use armlab::spatial::Pose;
use criterion::{black_box, Criterion};
use ik_geo::nalgebra as na32;
use ik_geo::robot::IKSolver;

const POSES: usize = 10_000;

fn bench(c: &mut Criterion) {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    let body = solver.body();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let poses: Vec<Pose> = (0..POSES as u64)
        .map(|s| {
            let q = model.random_configuration_seeded(1000 + s);
            *model.forward_kinematics(&mut ws, &q).unwrap().pose(body)
        })
        .collect();

    // The same chain for ik-geo: axes h_i and offsets p_i between consecutive joint origins at
    // the zero configuration, p_0 from the base, p_6 from the wrist centre to the flange; its
    // tool frame is the base's orientation at zero, so its targets are R_d R_M^T.
    let zero = vec![0.0; 6];
    let kin = model.forward_kinematics(&mut ws, &zero).unwrap();
    let names = ["link1", "link2", "link3", "link4", "link5", "link6"];
    let mut h = na32::Matrix3x6::<f64>::zeros();
    let mut pts = Vec::new();
    for (k, n) in names.iter().enumerate() {
        let (axis, origin) = kin.joint_axis_world(model.frame(n).unwrap());
        h.set_column(k, &na32::Vector3::new(axis.x, axis.y, axis.z));
        pts.push(origin);
    }
    let m = *kin.pose(body);
    let wc = solver.wrist_center();
    let v = |x: nalgebra::Vector3<f64>| na32::Vector3::new(x.x, x.y, x.z);
    let p = ik_geo::inverse_kinematics::auxiliary::Matrix3x7::from_columns(&[
        v(pts[0]),
        v(pts[1] - pts[0]),
        v(pts[2] - pts[1]),
        v(wc - pts[2]),
        na32::Vector3::zeros(),
        na32::Vector3::zeros(),
        v(m.translation.vector - wc),
    ]);
    let robot = ik_geo::robot::spherical_two_parallel(h, p);
    let rm_t = m.rotation.matrix().transpose();
    let geo_targets: Vec<(na32::Matrix3<f64>, na32::Vector3<f64>)> = poses
        .iter()
        .map(|t| {
            let r = t.rotation.matrix() * rm_t;
            (
                na32::Matrix3::from_fn(|i, j| r[(i, j)]),
                v(t.translation.vector),
            )
        })
        .collect();

    // Same poses, same answers: both find every branch of every pose, and each exact ik-geo
    // solution is one of armlab's (modulo 2 pi).
    let (mut ours, mut theirs) = (0, 0);
    for (t, g) in poses.iter().zip(&geo_targets) {
        let sols = solver.solve_all(&mut ws, t, &home).unwrap();
        ours += sols.len();
        for (q, _) in robot.ik(g.0, g.1).iter().filter(|(_, ls)| !ls) {
            theirs += 1;
            let found = sols
                .as_slice()
                .iter()
                .any(|s| (0..6).all(|k| armlab::spatial::angdiff(s.q[k], q[k]).abs() < 1e-6));
            assert!(found, "ik-geo solution {q:?} not among armlab's");
        }
    }
    assert_eq!(ours, theirs);
    eprintln!(
        "solutions over {POSES} poses: armlab {ours}, ik-geo {theirs} (exact ones), the same"
    );

    if let Ok(spec) = std::env::var("ARMLAB_ANALYTIC_LOOP") {
        let (variant, n) = spec.split_once(':').expect("VARIANT:N");
        let n: usize = n.parse().expect("N");
        let mut count = 0;
        for _ in 0..n {
            for (t, g) in poses.iter().zip(&geo_targets) {
                count += match variant {
                    "solve" => {
                        black_box(solver.solve_all(&mut ws, black_box(t), &home).unwrap()).len()
                    }
                    "unverified" => {
                        black_box(solver.solve_all_unverified(black_box(t), &home).unwrap()).len()
                    }
                    "ik-geo" => black_box(robot.ik(black_box(g.0), black_box(g.1))).len(),
                    _ => panic!("variant: solve, unverified or ik-geo"),
                };
            }
        }
        eprintln!("{variant}: {count} solutions in {n} rounds of {POSES} poses");
        return;
    }

    let mut g = c.benchmark_group("mover6_all_solutions");
    let mut i = 0;
    g.bench_function("armlab/solve", |b| {
        b.iter(|| {
            i = (i + 1) % POSES;
            black_box(
                solver
                    .solve_all(&mut ws, black_box(&poses[i]), &home)
                    .unwrap(),
            )
        })
    });
    let mut i = 0;
    g.bench_function("ik-geo/ik", |b| {
        b.iter(|| {
            i = (i + 1) % POSES;
            let (r, t) = geo_targets[i];
            black_box(robot.ik(black_box(r), black_box(t)))
        })
    });
    let mut i = 0;
    g.bench_function("armlab/solve_unverified", |b| {
        b.iter(|| {
            i = (i + 1) % POSES;
            black_box(
                solver
                    .solve_all_unverified(black_box(&poses[i]), &home)
                    .unwrap(),
            )
        })
    });
    // The alternative to the chain's own check: every solution of `solve_unverified` checked
    // by the model's forward kinematics (all frames) and the same two errors (`|p_d - p|` and
    // the rotation angle `2 asin(|R_d - R|_F / sqrt 8)`), into a preallocated configuration.
    let qi = solver.q_indices();
    let mut q = home.clone();
    let mut i = 0;
    g.bench_function("armlab/solve_unverified+model_fk_check", |b| {
        b.iter(|| {
            i = (i + 1) % POSES;
            let t = black_box(&poses[i]);
            let sols = solver.solve_all_unverified(t, &home).unwrap();
            let mut worst = 0.0f64;
            for s in sols.as_slice() {
                for k in 0..6 {
                    q[qi[k]] = s.q[k];
                }
                let x = *model.forward_kinematics(&mut ws, &q).unwrap().pose(body);
                let dp = (t.translation.vector - x.translation.vector).norm();
                let f = (t.rotation.matrix() - x.rotation.matrix()).norm();
                let dr = 2.0 * (f / 8f64.sqrt()).min(1.0).asin();
                worst = worst.max(dp).max(dr);
            }
            black_box((sols, worst))
        })
    });
    g.finish();
}

/// A 6R chain of no closed-form family: each joint's frame at an offset and orientation
/// drawn from a seeded generator (coordinates in `[-0.3, 0.3]` m, roll, pitch and yaw in
/// `[-pi, pi]`), about a drawn unit axis; no two axes meet or are parallel.
fn general_chain(seed: u64) -> armlab::Model {
    use armlab::{Joint, RigidBody, RigidBodyTree};
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut v = |r: f64| -> [f64; 3] { std::array::from_fn(|_| rng.random_range(-r..r)) };
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut parent = "base".to_string();
    for k in 0..7 {
        let name = if k < 6 {
            format!("l{}", k + 1)
        } else {
            "tool".into()
        };
        let (xyz, rpy, a) = (v(0.3), v(std::f64::consts::PI), v(1.0));
        let mut b = RigidBody::new(&name).unwrap();
        let mut j = if k < 6 {
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let mut j = Joint::revolute(format!("j{}", k + 1), a.map(|x| x / n)).unwrap();
            j.set_position_limits(-std::f64::consts::PI, std::f64::consts::PI)
                .unwrap();
            j
        } else {
            Joint::fixed("flange").unwrap()
        };
        j.set_transforms(
            armlab::spatial::pose_from_xyz_rpy(xyz, rpy),
            Pose::identity(),
        );
        b.set_joint(j);
        t.add_body(b, &parent).unwrap();
        parent = name;
    }
    t.compile().unwrap()
}

/// The general search ([`armlab::ik::analytic::Arrangement::GeneralSearch`]) on one such
/// chain: every solution it finds of one pose, 16 poses in turn (`general_6r/armlab/solve`).
fn bench_general(c: &mut Criterion) {
    let model = general_chain(7);
    let solver = AnalyticSolver::new(model.clone(), "tool").unwrap();
    assert!(solver.may_miss_solutions());
    let body = solver.body();
    let mut ws = model.workspace();
    let home = model.home_configuration();
    let poses: Vec<Pose> = (0..16)
        .map(|s| {
            let q = model.random_configuration_seeded(2000 + s);
            *model.forward_kinematics(&mut ws, &q).unwrap().pose(body)
        })
        .collect();
    let found: usize = poses
        .iter()
        .map(|t| solver.solve_all(&mut ws, t, &home).unwrap().len())
        .sum();
    eprintln!(
        "general 6R: {found} solutions found over {} poses",
        poses.len()
    );
    let mut g = c.benchmark_group("general_6r");
    g.sample_size(20);
    let mut i = 0;
    g.bench_function("armlab/solve", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            black_box(
                solver
                    .solve_all(&mut ws, black_box(&poses[i]), &home)
                    .unwrap(),
            )
        })
    });
    g.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    if std::env::var("ARMLAB_ANALYTIC_LOOP").is_err() {
        bench_general(&mut c);
    }
    c.final_summary();
}
