//! The Panda of example-robot-data with its SRDF (from conformance/.venv, which
//! scripts/setup.d/30-urdf.sh makes): coal/Pinocchio agreement, bounding-sphere containment,
//! the broad phase, and the certified motion check.

use armlab::spatial::Pose;
use armlab_collision::{
    CollisionOptions, CollisionShape as S, LoadedRobot, MotionOptions, Target, World, WorldObject,
};
use nalgebra::{Point3, Rotation3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The example-robot-data share directory, or `None` (then the test is skipped, unless
/// scripts/test.sh's ARMLAB_REQUIRE_PEERS says the setup made it).
pub fn share_dir() -> Option<PathBuf> {
    let lib = root().join("conformance/.venv/lib");
    let found = std::fs::read_dir(&lib).ok().and_then(|rd| {
        rd.flatten()
            .map(|e| e.path().join("site-packages/cmeel.prefix/share"))
            .find(|p| {
                p.join("example-robot-data/robots/panda_description")
                    .is_dir()
            })
    });
    if found.is_none() {
        assert!(
            std::env::var_os("ARMLAB_REQUIRE_PEERS").is_none(),
            "{} has no example-robot-data (scripts/setup.d/30-urdf.sh failed?)",
            lib.display()
        );
        eprintln!(
            "\n\n*** SKIPPED: conformance/.venv has no example-robot-data, so collision checking \
             was NOT compared with coal on the Panda: run scripts/setup.d/30-urdf.sh ***\n"
        );
    }
    found
}

pub fn panda(share: &Path) -> LoadedRobot {
    let d = share.join("example-robot-data/robots/panda_description");
    let mut sp = armlab_urdf::SearchPath::new();
    sp.push(share);
    let opts = armlab_urdf::ImportOptions {
        search_path: sp,
        source_name: None,
    };
    armlab_collision::load(
        &d.join("urdf/panda.urdf"),
        Some(&d.join("srdf/panda.srdf")),
        &opts,
    )
    .unwrap()
}

fn pose(rng: &mut impl Rng, lo: [f64; 3], hi: [f64; 3]) -> Pose {
    let t = Translation3::new(
        rng.random_range(lo[0]..hi[0]),
        rng.random_range(lo[1]..hi[1]),
        rng.random_range(lo[2]..hi[2]),
    );
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let r = Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(axis + Vector3::new(0.0, 0.0, 1e-3)),
        rng.random_range(-3.0..3.0),
    );
    Pose::from_parts(t, r)
}

/// A random world of `n` boxes, cylinders, spheres and capsules around the arm.
pub fn random_world(rng: &mut impl Rng, n: usize) -> Vec<WorldObject> {
    (0..n)
        .map(|k| {
            let a = rng.random_range(0.03..0.25);
            let b = rng.random_range(0.03..0.25);
            let c = rng.random_range(0.03..0.25);
            let shape = match k % 4 {
                0 => S::Box { x: a, y: b, z: c },
                1 => S::Cylinder {
                    radius: a / 2.0,
                    length: b,
                },
                2 => S::Sphere { radius: a / 2.0 },
                _ => S::Capsule {
                    radius: a / 3.0,
                    length: b,
                },
            };
            WorldObject::new(shape, pose(rng, [-0.8, -0.8, -0.1], [0.8, 0.8, 1.2]))
        })
        .collect()
}

fn world_json(objs: &[WorldObject]) -> Value {
    Value::Array(
        objs.iter()
            .map(|o| {
                let (kind, dims) = match o.shape {
                    S::Box { x, y, z } => ("Box", vec![x, y, z]),
                    S::Sphere { radius } => ("Sphere", vec![radius]),
                    S::Cylinder { radius, length } => ("Cylinder", vec![radius, length]),
                    S::Capsule { radius, length } => ("Capsule", vec![radius, length]),
                    S::Mesh { .. } => unreachable!(),
                };
                let m = o.pose.to_homogeneous();
                let flat: Vec<f64> = (0..4)
                    .flat_map(|r| (0..4).map(move |c| (r, c)))
                    .map(|(r, c)| m[(r, c)])
                    .collect();
                json!({"kind": kind, "dims": dims, "pose": flat})
            })
            .collect(),
    )
}

/// Every joint's value by name, mimic joints included (Pinocchio treats them as joints).
fn named_q(model: &armlab::Model, q: &[f64]) -> Value {
    let mut m = serde_json::Map::new();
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
        m.insert(j.to_string(), json!(v));
    }
    Value::Object(m)
}

#[test]
fn panda_agrees_with_coal() {
    let Some(share) = share_dir() else { return };
    let py = root().join("conformance/.venv/bin/python");
    let r = panda(&share);
    let (model, gm) = (&r.model, &r.geometry);
    let names = gm.frame_names();
    // The root link's collision mesh is kept on the base (frame 0).
    assert_eq!(names[0], "panda_link0");
    assert!(gm.geometries().iter().any(|g| g.frame == 0));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20261225);
    let mut gd = gm.data();
    let mut cases = Vec::new();
    let mut kinds = Vec::new();
    let mut ours = Vec::new();
    for _ in 0..40 {
        let q = model.random_configuration(&mut rng);
        let nw = rng.random_range(10..=30);
        let objs = random_world(&mut rng, nw);
        let world = World::new(&objs).unwrap();
        let d = gm.distances(&mut gd, &q, &world, false).unwrap().to_vec();
        let pairs: Vec<Value> = d
            .iter()
            .map(|p| {
                let b = match p.b {
                    Target::Frame(f) => names[f].clone(),
                    Target::World(k) => format!("world:{k}"),
                };
                json!([names[p.a], b])
            })
            .collect();
        // The booleans of the fast check and of MATLAB's check agree with the distances.
        let any_self = d
            .iter()
            .any(|p| matches!(p.b, Target::Frame(_)) && p.distance < 0.0);
        let any_world = d
            .iter()
            .any(|p| matches!(p.b, Target::World(_)) && p.distance < 0.0);
        let ex = CollisionOptions {
            exhaustive: true,
            ..Default::default()
        };
        let fast = gm.collides(&mut gd, &q, &world, &ex).unwrap();
        let full = gm.check_collision(&mut gd, &q, &world, &ex).unwrap();
        let near = d.iter().any(|p| p.distance.abs() < 1e-6);
        if !near {
            assert_eq!(
                (fast.self_colliding, fast.world_colliding),
                (any_self, any_world)
            );
            assert_eq!(
                (full.self_colliding, full.world_colliding),
                (any_self, any_world)
            );
        }
        kinds.push(objs.iter().map(|o| o.shape.kind()).collect::<Vec<_>>());
        cases.push(json!({"q": named_q(model, &q), "world": world_json(&objs), "pairs": pairs}));
        ours.push(d);
    }
    let job = json!({"urdf": share.join("example-robot-data/robots/panda_description/urdf/panda.urdf"),
        "package_dirs": [share], "cases": cases});
    let mut child = std::process::Command::new(&py)
        .arg(root().join("crates/armlab-collision/tests/coal_peer.py"))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("run the coal peer");
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(job.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "coal peer failed");
    let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (mut compared, mut colliding, mut worst) = (0, 0, 0.0f64);
    let mut bad = Vec::new();
    let mut unconverged = 0;
    for (c, d) in ours.iter().enumerate() {
        let t = theirs[c].as_array().unwrap();
        assert_eq!(t.len(), d.len());
        for (p, tp) in d.iter().zip(t) {
            let td = tp["distance"].as_f64().unwrap();
            let thit = tp["collide"].as_bool().unwrap();
            let what = format!("case {c} {} vs {}", tp["a"], tp["b"]);
            if p.distance.abs() >= 1e-4 && td.abs() >= 1e-4 {
                assert_eq!(
                    p.distance < 0.0,
                    thit,
                    "{what}: armlab {} coal {td}",
                    p.distance
                );
            }
            if p.distance > 1e-4 {
                let e = (p.distance - td).abs();
                // Where coal stopped short, its own duality gap (along its direction) proves
                // the distance lies in [coal - gap, coal]: armlab must lie there.
                let coal_gap = tp["gap"].as_f64().unwrap_or(0.0);
                let in_coal_interval =
                    p.distance <= td + 1e-9 && p.distance >= td - coal_gap - 1e-9;
                if e > 1e-5 && in_coal_interval {
                    unconverged += 1;
                } else if e <= 1e-5 {
                    worst = worst.max(e);
                } else {
                    worst = worst.max(e);
                    bad.push(format!(
                        "{what} ({}): armlab {} coal {td} ({e:.1e}), coal's gap {}",
                        kinds[c][match p.b {
                            Target::World(k) => k,
                            _ => 0,
                        }],
                        p.distance,
                        tp["gap"]
                    ));
                }
                compared += 1;
            }
            colliding += usize::from(thit);
        }
    }
    assert!(
        bad.is_empty(),
        "{} of {compared}:\n{}",
        bad.len(),
        bad.join("\n")
    );
    eprintln!(
        "panda vs coal: {compared} distances agree to 1e-5 m (worst {worst:.2e} m; {unconverged} \
         where coal's GJK stopped short and armlab lies inside the interval coal's own duality gap \
         proves), {colliding} colliding pairs"
    );
    assert!(unconverged * 100 < compared);
    assert!(compared > 1000 && colliding > 20, "{compared} {colliding}");
}

#[test]
fn spheres_contain_the_panda_hulls() {
    let Some(share) = share_dir() else { return };
    let gm = panda(&share).geometry;
    let mut checked = 0;
    for f in 0..gm.num_frames() {
        let frame = gm.frame_sphere_local(f);
        for (hull, c, r) in gm.hull_vertices(f) {
            for v in &hull {
                assert!(
                    (v - c).norm() <= r + 1e-12,
                    "frame {f}: vertex outside its sphere"
                );
                // And inside the frame's sphere.
                let (fc, fr) = frame.unwrap();
                assert!((v - fc).norm() <= fr + 1e-12);
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked}");
}

#[test]
fn the_broad_phase_changes_no_answer() {
    let Some(share) = share_dir() else { return };
    let r = panda(&share);
    let gm = &r.geometry;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut gd = gm.data();
    let o = CollisionOptions {
        ignore_self: true,
        exhaustive: true,
        margin: 0.0,
    };
    for _ in 0..200 {
        let q = r.model.random_configuration(&mut rng);
        let objs = random_world(&mut rng, 25);
        let world = World::new(&objs).unwrap();
        let st = gm.collides(&mut gd, &q, &world, &o).unwrap();
        // Without the tree: each object alone.
        let mut any = false;
        for ob in &objs {
            let w1 = World::new(std::slice::from_ref(ob)).unwrap();
            let d = gm.distances(&mut gd, &q, &w1, true).unwrap();
            any |= d.iter().any(|p| p.distance < 0.0);
            if d.iter().any(|p| p.distance.abs() < 1e-7) {
                any = st.world_colliding; // touching: either answer is right
            }
        }
        assert_eq!(st.world_colliding, any);
    }
}

#[test]
fn certified_motion_bounds_the_travel_and_misses_nothing() {
    let Some(share) = share_dir() else { return };
    let r = panda(&share);
    let (model, gm) = (&r.model, &r.geometry);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut gd = gm.data();
    let mut free_count = 0;
    for _ in 0..30 {
        let q0 = model.random_configuration(&mut rng);
        let q1 = model.random_configuration(&mut rng);
        let objs = random_world(&mut rng, 10);
        let world = World::new(&objs).unwrap();
        let opts = MotionOptions {
            resolution: 0.05,
            ..Default::default()
        };
        let m = gm.check_motion(&mut gd, &q0, &q1, &world, &opts).unwrap();
        // The travel bound holds: no hull vertex moves farther than max_travel along one step
        // (measured along 50 sub-steps of the first step).
        let n = (m.total_samples - 1) as f64;
        let mut prev: Option<Vec<Vector3<f64>>> = None;
        let mut path = vec![0.0; 0];
        for s in 0..=50 {
            let t = s as f64 / 50.0 / n;
            let q: Vec<f64> = q0.iter().zip(&q1).map(|(a, b)| a + t * (b - a)).collect();
            gm.update(&mut gd, &q).unwrap();
            let pts: Vec<Vector3<f64>> = (0..gm.num_frames())
                .flat_map(|f| {
                    let tf = *gd.frame_pose(f);
                    gm.hull_vertices(f)
                        .into_iter()
                        .flat_map(|(v, _, _)| v)
                        .map(move |v| (tf * Point3::from(v)).coords)
                })
                .collect();
            if let Some(p) = &prev {
                if path.is_empty() {
                    path = vec![0.0; pts.len()];
                }
                for (k, (a, b)) in p.iter().zip(&pts).enumerate() {
                    path[k] += (a - b).norm();
                }
            }
            prev = Some(pts);
        }
        let longest = path.iter().copied().fold(0.0, f64::max);
        assert!(
            longest <= m.max_travel + 1e-12,
            "{longest} > {}",
            m.max_travel
        );
        if m.free {
            free_count += 1;
            // Certified free: a fine uncertified sampling finds nothing either.
            let fine = MotionOptions {
                resolution: 0.002,
                certified: false,
                ignore_self: false,
            };
            assert!(
                gm.check_motion(&mut gd, &q0, &q1, &world, &fine)
                    .unwrap()
                    .free
            );
        }
    }
    assert!(free_count >= 3, "{free_count}");
}
