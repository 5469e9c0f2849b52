//! Dynamics per call: inverse dynamics (RNEA), mass matrix (CRBA) and forward dynamics (ABA) on
//! UR5, Panda and xArm7 from example-robot-data (their URDFs from the Pinocchio venv,
//! conformance/.venv, made by scripts/setup.d/30-urdf.sh; an arm whose URDF is missing is
//! skipped with a note), and on the Mover6 with unit masses. Each call takes the next of 1,000
//! random states. Pinocchio C++'s times for the same arms are rows of scripts/bench-peers.sh.

// criterion's macros generate undocumented items.
#![allow(missing_docs)]

use armlab::Model;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};

fn erd() -> Option<PathBuf> {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../conformance/.venv/lib");
    std::fs::read_dir(lib).ok()?.flatten().find_map(|e| {
        let p = e
            .path()
            .join("site-packages/cmeel.prefix/share/example-robot-data/robots");
        p.is_dir().then_some(p)
    })
}

fn arms() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    let mut m6 = armlab::robots::mover6().unwrap();
    for b in m6
        .body_names()
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    {
        let mut body = m6.body_mut(&b).unwrap();
        body.set_mass(1.0).unwrap();
        body.set_center_of_mass([0.02, 0.01, 0.05]).unwrap();
        body.set_inertia([0.01, 0.01, 0.01, 0.0, 0.0, 0.0]).unwrap();
    }
    m6.set_gravity([0.0, 0.0, -9.81]).unwrap();
    out.push(("mover6".to_string(), m6.compile().unwrap()));
    let Some(dir) = erd() else {
        eprintln!("note: no example-robot-data in conformance/.venv (scripts/setup.d/30-urdf.sh): UR5, Panda and xArm7 skipped");
        return out;
    };
    for (name, path) in [
        ("ur5", "ur_description/urdf/ur5_robot.urdf"),
        ("panda", "panda_description/urdf/panda.urdf"),
        ("xarm7", "xarm_description/urdf/xarm7.urdf"),
    ] {
        let mut tree = armlab_urdf::import_file(dir.join(path), &Default::default())
            .unwrap()
            .tree;
        tree.set_gravity([0.0, 0.0, -9.81]).unwrap();
        out.push((name.to_string(), tree.compile().unwrap()));
    }
    out
}

fn bench(c: &mut Criterion) {
    for (name, model) in arms() {
        let n = model.nq();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let states: Vec<[Vec<f64>; 3]> = (0..1000)
            .map(|_| {
                let q = model.random_configuration(&mut rng);
                let mut r = || (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
                [q, r(), r()]
            })
            .collect();
        let mut ws = model.workspace();
        let mut g = c.benchmark_group(format!("dynamics/{name}"));
        let mut i = 0;
        g.bench_function("inverse_dynamics", |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                let s = &states[i];
                black_box(
                    model
                        .inverse_dynamics(&mut ws, black_box(&s[0]), Some(&s[1]), Some(&s[2]), None)
                        .unwrap()[0],
                );
            })
        });
        g.bench_function("mass_matrix", |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                black_box(
                    model
                        .mass_matrix(&mut ws, black_box(&states[i][0]))
                        .unwrap()[(0, 0)],
                );
            })
        });
        g.bench_function("forward_dynamics", |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                let s = &states[i];
                black_box(
                    model
                        .forward_dynamics(&mut ws, black_box(&s[0]), Some(&s[1]), &s[2], None)
                        .unwrap()[0],
                );
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
