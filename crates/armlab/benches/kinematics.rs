//! FK and Jacobian of the Mover6: armlab against the `k` crate, same model, same configurations.
//!
//! Groups `fk` and `jacobian`, functions `armlab` and `k`. armlab's FK computes every frame; k's
//! computes the end link only (`end_transform`), which favours k. Each call takes the next of
//! 10,000 random configurations within the limits, as the peer-bench kit's protocol does (a
//! short cycle lets the branch predictor learn the angles' quadrants and flatters the time).

// criterion's macros generate undocumented items.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};

#[path = "peers/k_mover6.rs"]
mod k_mover6;

fn configs(n: usize) -> Vec<Vec<f64>> {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    (0..n as u64)
        .map(|s| model.random_configuration_seeded(s))
        .collect()
}

fn bench(c: &mut Criterion) {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let mut ws = model.workspace();
    let link6 = model.frame("link6").unwrap();
    let qs = configs(10_000);
    let chain = k_mover6::k_mover6();

    // Same answer first: the two models agree.
    for q in qs.iter().step_by(10) {
        let kin = model.forward_kinematics(&mut ws, q).unwrap();
        let a = kin.pose(link6).to_homogeneous();
        chain.set_joint_positions_unchecked(q);
        let b = chain.end_transform().to_homogeneous();
        for r in 0..4 {
            for col in 0..4 {
                assert!(
                    (a[(r, col)] - b[(r, col)]).abs() < 1e-9,
                    "armlab and k disagree"
                );
            }
        }
    }

    let mut g = c.benchmark_group("fk");
    let mut i = 0;
    g.bench_function("armlab", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            let kin = model
                .forward_kinematics(&mut ws, black_box(&qs[i]))
                .unwrap();
            black_box(kin.pose(link6).translation.x);
        })
    });
    let mut i = 0;
    g.bench_function("k", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            chain.set_joint_positions_unchecked(black_box(&qs[i]));
            black_box(chain.end_transform().translation.x);
        })
    });
    g.finish();

    let mut g = c.benchmark_group("jacobian");
    let mut i = 0;
    g.bench_function("armlab", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            let mut kin = model
                .forward_kinematics(&mut ws, black_box(&qs[i]))
                .unwrap();
            black_box(kin.jacobian(link6, armlab::JacobianFrame::Base)[(0, 0)]);
        })
    });
    let mut i = 0;
    g.bench_function("k", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            chain.set_joint_positions_unchecked(black_box(&qs[i]));
            black_box(k::jacobian(&chain)[(0, 0)]);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
