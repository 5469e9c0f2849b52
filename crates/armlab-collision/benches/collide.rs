//! Collision checking of the Panda (example-robot-data, with its SRDF) in a table-top scene of
//! 20 boxes and cylinders: the fast first-collision check, MATLAB's exhaustive check with
//! distances, every pair's distance, and a certified motion check.
//!
//! Needs conformance/.venv (scripts/setup.d/30-urdf.sh). Writes the scene and the
//! configurations to target/collide-bench-scene.json, which
//! crates/armlab-collision/benches/pin_collide.py times Pinocchio's computeCollisions and
//! computeDistances on (the same convex geometry, the same pairs).

// criterion_group! generates undocumented items.
#![allow(missing_docs)]

use armlab::spatial::Pose;
use armlab_collision::{CollisionOptions, CollisionShape as S, MotionOptions, World, WorldObject};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Rotation3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn share() -> Option<PathBuf> {
    let lib = root().join("conformance/.venv/lib");
    std::fs::read_dir(lib).ok()?.flatten().find_map(|e| {
        let p = e.path().join("site-packages/cmeel.prefix/share");
        p.join("example-robot-data/robots/panda_description")
            .is_dir()
            .then_some(p)
    })
}

/// The table-top scene: a table under the arm (its top 2 cm below the base), and on and
/// around it boxes and cylinders (seeded).
fn scene() -> Vec<WorldObject> {
    let at = |x: f64, y: f64, z: f64, yaw: f64| {
        Pose::from_parts(
            Translation3::new(x, y, z),
            Rotation3::from_axis_angle(&Vector3::z_axis(), yaw),
        )
    };
    let mut objs = vec![WorldObject::new(
        S::Box {
            x: 1.6,
            y: 1.6,
            z: 0.04,
        },
        at(0.0, 0.0, -0.04, 0.0),
    )];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20);
    while objs.len() < 20 {
        let (x, y): (f64, f64) = (rng.random_range(-0.75..0.75), rng.random_range(-0.75..0.75));
        if (x * x + y * y).sqrt() < 0.3 {
            continue; // leave room for the arm's base
        }
        let h = rng.random_range(0.05..0.4);
        let shape = if objs.len() % 2 == 0 {
            S::Box {
                x: rng.random_range(0.04..0.2),
                y: rng.random_range(0.04..0.2),
                z: h,
            }
        } else {
            S::Cylinder {
                radius: rng.random_range(0.02..0.08),
                length: h,
            }
        };
        objs.push(WorldObject::new(
            shape,
            at(x, y, h / 2.0, rng.random_range(-3.0..3.0)),
        ));
    }
    objs
}

fn bench(c: &mut Criterion) {
    let Some(share) = share() else {
        eprintln!("conformance/.venv has no example-robot-data: run scripts/setup.d/30-urdf.sh");
        return;
    };
    let d = share.join("example-robot-data/robots/panda_description");
    let mut sp = armlab_urdf::SearchPath::new();
    sp.push(&share);
    let opts = armlab_urdf::ImportOptions {
        search_path: sp,
        source_name: None,
    };
    let r = armlab_collision::load(
        &d.join("urdf/panda.urdf"),
        Some(&d.join("srdf/panda.srdf")),
        &opts,
    )
    .unwrap();
    let (model, gm) = (&r.model, &r.geometry);
    let objs = scene();
    let world = World::new(&objs).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let qs: Vec<Vec<f64>> = (0..256)
        .map(|_| model.random_configuration(&mut rng))
        .collect();
    let mut gd = gm.data();
    let first = CollisionOptions::default();
    let colliding = qs
        .iter()
        .filter(|q| gm.collides(&mut gd, q, &world, &first).unwrap().any())
        .count();
    eprintln!(
        "panda: {} geometries, {} self pairs, {} world objects; {colliding} of {} configurations collide",
        gm.num_geometries(),
        gm.self_pairs().count(),
        world.len(),
        qs.len()
    );
    write_scene(&share, &objs, model, &qs);

    let mut k = 0;
    c.bench_function("panda collides (first collision, self + world)", |b| {
        b.iter(|| {
            k = (k + 1) % qs.len();
            black_box(gm.collides(&mut gd, &qs[k], &world, &first).unwrap())
        })
    });
    let ex = CollisionOptions {
        exhaustive: true,
        ..Default::default()
    };
    c.bench_function("panda check_collision (exhaustive, with distances)", |b| {
        b.iter(|| {
            k = (k + 1) % qs.len();
            black_box(gm.check_collision(&mut gd, &qs[k], &world, &ex).unwrap())
        })
    });
    c.bench_function("panda distances (every pair)", |b| {
        b.iter(|| {
            k = (k + 1) % qs.len();
            black_box(gm.distances(&mut gd, &qs[k], &world, false).unwrap().len())
        })
    });
    let mo = MotionOptions::default();
    c.bench_function("panda check_motion (0.01 rad, certified)", |b| {
        b.iter(|| {
            k = (k + 1) % qs.len();
            let j = (k + 1) % qs.len();
            black_box(
                gm.check_motion(&mut gd, &qs[k], &qs[j], &world, &mo)
                    .unwrap(),
            )
        })
    });
}

fn write_scene(share: &Path, objs: &[WorldObject], model: &armlab::Model, qs: &[Vec<f64>]) {
    let mut world = String::from("[");
    for (i, o) in objs.iter().enumerate() {
        let (kind, dims) = match o.shape {
            S::Box { x, y, z } => ("Box", vec![x, y, z]),
            S::Cylinder { radius, length } => ("Cylinder", vec![radius, length]),
            _ => unreachable!(),
        };
        let m = o.pose.to_homogeneous();
        let flat: Vec<String> = (0..16)
            .map(|k| format!("{:e}", m[(k / 4, k % 4)]))
            .collect();
        let dims: Vec<String> = dims.iter().map(|v| format!("{v:e}")).collect();
        world.push_str(&format!(
            "{}{{\"kind\":\"{kind}\",\"dims\":[{}],\"pose\":[{}]}}",
            if i > 0 { "," } else { "" },
            dims.join(","),
            flat.join(",")
        ));
    }
    world.push(']');
    // Every joint by name (the mimic finger too).
    let mut configs = Vec::new();
    for q in qs {
        let mut parts = Vec::new();
        for f in 1..model.num_frames() {
            let id = model.frame(&model.frame_names()[f]).unwrap();
            let Some(j) = model.joint_name(id) else {
                continue;
            };
            let v = if let Some(k) = model.q_index(id) {
                q[k]
            } else if let Some((k, mul, off)) = model.mimic_of(id) {
                mul * q[k] + off
            } else {
                continue;
            };
            parts.push(format!("\"{j}\":{v:e}"));
        }
        configs.push(format!("{{{}}}", parts.join(",")));
    }
    let d = share.join("example-robot-data/robots/panda_description");
    let text = format!(
        "{{\"urdf\":\"{}\",\"srdf\":\"{}\",\"package_dirs\":[\"{}\"],\"world\":{world},\"configs\":[{}]}}",
        d.join("urdf/panda.urdf").display(),
        d.join("srdf/panda.srdf").display(),
        share.display(),
        configs.join(",")
    );
    let out = root().join("target/collide-bench-scene.json");
    let _ = std::fs::write(out, text);
}

criterion_group!(benches, bench);
criterion_main!(benches);
