//! Hand-placed pairs of every two primitive types with distances worked out by hand.
//!
//! Each case puts shape A on a one-body robot (a fixed joint, so `q = []`) at a pose and shape
//! B in the world at another pose, and compares `distances` and the booleans of `collides` /
//! `check_collision` with the analytic distance.

use armlab::spatial::Pose;
use armlab_collision::{
    CollisionOptions, CollisionShape as S, GeometryModel, NoMeshes, Target, World, WorldObject,
};
use nalgebra::{Rotation3, Translation3, Vector3};

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(Translation3::new(x, y, z), Rotation3::identity())
}

fn rot(axis: Vector3<f64>, angle: f64, x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle),
    )
}

pub fn one_body_robot() -> armlab::Model {
    let mut tree = armlab::RigidBodyTree::new("base").unwrap();
    let body = armlab::RigidBody::new("body").unwrap();
    tree.add_body(body, "base").unwrap();
    tree.compile().unwrap()
}

/// The unit cube `[-h, h]^3` as mesh points, with an interior point.
fn cube_mesh(h: f64) -> S {
    let mut v = Vec::new();
    for x in [-h, h] {
        for y in [-h, h] {
            for z in [-h, h] {
                v.push([x, y, z]);
            }
        }
    }
    v.push([0.1 * h, 0.0, -0.2 * h]);
    S::Mesh { vertices: v }
}

fn tetra() -> S {
    S::Mesh {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
    }
}

/// Distance between A at `pa` (on the robot) and B at `pb` (world), with the booleans checked
/// against its sign.
fn dist(a: &S, pa: Pose, b: &S, pb: Pose) -> f64 {
    let model = one_body_robot();
    let mut gm = GeometryModel::new(&model, &NoMeshes).unwrap();
    gm.add_collision("body", a.clone(), pa).unwrap();
    let world = World::new(&[WorldObject::new(b.clone(), pb)]).unwrap();
    let mut gd = gm.data();
    let d = gm.distances(&mut gd, &[], &world, false).unwrap();
    assert_eq!(d.len(), 1);
    let p = d[0];
    assert_eq!((p.a, p.b), (1, Target::World(0)));
    if p.distance > 1e-9 {
        // The witness points are that far apart.
        assert!(((p.point_a - p.point_b).norm() - p.distance).abs() < 1e-7);
    }
    let st = gm
        .collides(&mut gd, &[], &world, &CollisionOptions::default())
        .unwrap();
    let full = gm
        .check_collision(&mut gd, &[], &world, &CollisionOptions::default())
        .unwrap();
    if p.distance.abs() > 1e-6 {
        assert_eq!(st.world_colliding, p.distance < 0.0, "{a:?} vs {b:?}");
        assert_eq!(full.world_colliding, p.distance < 0.0);
        // MATLAB layout: body 0, world 1, base 2.
        assert_eq!(gd.size(), 3);
        let s = gd.separation(0, 1);
        if p.distance < 0.0 {
            assert!(s.is_nan());
        } else {
            assert!((s - p.distance).abs() < 1e-7);
            assert_eq!(s, gd.separation(1, 0));
        }
        assert_eq!(gd.separation(0, 2), f64::INFINITY);
        assert_eq!(gd.separation(1, 1), f64::INFINITY);
    }
    p.distance
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() < 1e-7,
        "{what}: got {got}, analytic {want}"
    );
}

const BOX: S = S::Box {
    x: 0.2,
    y: 0.4,
    z: 0.6,
};
const BALL: S = S::Sphere { radius: 0.1 };
const CYL: S = S::Cylinder {
    radius: 0.1,
    length: 0.4,
};
const CAPS: S = S::Capsule {
    radius: 0.05,
    length: 0.3,
};

#[test]
fn sphere_sphere() {
    let b2 = S::Sphere { radius: 0.25 };
    close(
        dist(&BALL, at(0., 0., 0.), &b2, at(0.3, 0.4, 0.0)),
        0.5 - 0.35,
        "apart",
    );
    // Overlap by 0.05: signed distance -0.05 (penetration depth).
    close(
        dist(&BALL, at(0., 0., 0.), &b2, at(0.3, 0.0, 0.0)),
        -0.05,
        "overlap",
    );
}

#[test]
fn box_with_everything() {
    // Box half sizes (0.1, 0.2, 0.3).
    close(
        dist(&BOX, at(0., 0., 0.), &BALL, at(0.5, 0., 0.)),
        0.3,
        "sphere off +x face",
    );
    // Off the corner (0.1, 0.2, 0.3) by (0.3, 0.4, 0): 0.5 - 0.1.
    close(
        dist(&BOX, at(0., 0., 0.), &BALL, at(0.4, 0.6, 0.3)),
        0.4,
        "sphere off an edge",
    );
    let b2 = S::Box {
        x: 0.2,
        y: 0.2,
        z: 0.2,
    };
    // Gaps 0.3 in x and 0.4 in y between the boxes: corner to corner 0.5.
    close(
        dist(&BOX, at(0., 0., 0.), &b2, at(0.5, 0.7, 0.)),
        0.5,
        "box corner to box corner",
    );
    // Turned 45 degrees about z, a 0.2 cube's edge points at the box: reach 0.1 sqrt 2.
    close(
        dist(
            &BOX,
            at(0., 0., 0.),
            &b2,
            rot(Vector3::z(), 0.25 * std::f64::consts::PI, 0.5, 0., 0.),
        ),
        0.4 - 0.1 * 2f64.sqrt(),
        "box edge to box face",
    );
    // Cylinder along z beside the box's +y face.
    close(
        dist(&BOX, at(0., 0., 0.), &CYL, at(0., 0.5, 0.)),
        0.2,
        "cylinder side",
    );
    // The cylinder's end cap above the box's top face (z = 0.3): cap at 0.8 - 0.2.
    close(
        dist(&BOX, at(0., 0., 0.), &CYL, at(0., 0., 0.8)),
        0.3,
        "cylinder cap",
    );
    // Capsule along z above the box: tip at 0.9 - 0.15 - 0.05.
    close(
        dist(&BOX, at(0., 0., 0.), &CAPS, at(0., 0., 0.9)),
        0.4,
        "capsule tip",
    );
    // A capsule turned to lie along x, beside the +y face.
    close(
        dist(
            &BOX,
            at(0., 0., 0.),
            &CAPS,
            rot(Vector3::y(), std::f64::consts::FRAC_PI_2, 0., 0.5, 0.),
        ),
        0.25,
        "capsule side",
    );
    close(
        dist(&BOX, at(0., 0., 0.), &cube_mesh(0.1), at(0.0, 0.0, -0.7)),
        0.3,
        "mesh cube",
    );
    // Overlapping by 0.05 along x.
    close(
        dist(&BOX, at(0., 0., 0.), &BALL, at(0.15, 0., 0.)),
        -0.05,
        "sphere sunk in box",
    );
}

#[test]
fn cylinder_with_round_things() {
    // Along z: a sphere 0.5 out along x is 0.5 - 0.1 - 0.1 away; 0.5 up along z, 0.5 - 0.2 - 0.1.
    close(
        dist(&CYL, at(0., 0., 0.), &BALL, at(0.5, 0., 0.)),
        0.3,
        "sphere radial",
    );
    close(
        dist(&CYL, at(0., 0., 0.), &BALL, at(0., 0., 0.5)),
        0.2,
        "sphere on the axis",
    );
    // Off the rim (0.1, 0, 0.2) by (0.3, 0, 0.4): 0.5 - 0.1.
    close(
        dist(&CYL, at(0., 0., 0.), &BALL, at(0.4, 0., 0.6)),
        0.4,
        "sphere off the rim",
    );
    // Parallel cylinders 0.5 apart.
    close(
        dist(&CYL, at(0., 0., 0.), &CYL, at(0.3, 0.4, 0.1)),
        0.3,
        "parallel cylinders",
    );
    // Stacked end to end with a 0.1 gap.
    close(
        dist(&CYL, at(0., 0., 0.), &CYL, at(0., 0., 0.5)),
        0.1,
        "stacked cylinders",
    );
    // Capsule parallel to the cylinder.
    close(
        dist(&CYL, at(0., 0., 0.), &CAPS, at(0., 0.6, 0.)),
        0.45,
        "parallel capsule",
    );
    // Capsule along x crossing above the cap: its axis at z = 0.5, surface 0.45; cap at 0.2.
    close(
        dist(
            &CYL,
            at(0., 0., 0.),
            &CAPS,
            rot(Vector3::y(), std::f64::consts::FRAC_PI_2, 0., 0., 0.5),
        ),
        0.25,
        "capsule across the cap",
    );
    close(
        dist(&CYL, at(0., 0., 0.), &cube_mesh(0.1), at(0.0, 0.45, 0.0)),
        0.25,
        "mesh cube beside",
    );
    // Turned so its axis is x: a sphere 0.5 along x now meets the end cap at 0.2.
    close(
        dist(
            &CYL,
            rot(Vector3::y(), std::f64::consts::FRAC_PI_2, 0., 0., 0.),
            &BALL,
            at(0.5, 0., 0.),
        ),
        0.2,
        "turned cylinder",
    );
}

#[test]
fn capsules_and_meshes() {
    // Point to segment: the segment is z in [-0.15, 0.15]; a sphere at (0.3, 0, 0.55) is
    // (0.3, 0, 0.4) from the segment's top, 0.5 away; less the radii 0.05 and 0.1.
    close(
        dist(&CAPS, at(0., 0., 0.), &BALL, at(0.3, 0., 0.55)),
        0.35,
        "capsule-sphere",
    );
    // Two capsules crossing: one along z, one along x at y = 0.5: segments 0.5 apart.
    close(
        dist(
            &CAPS,
            at(0., 0., 0.),
            &CAPS,
            rot(Vector3::y(), std::f64::consts::FRAC_PI_2, 0., 0.5, 0.),
        ),
        0.4,
        "crossed capsules",
    );
    close(
        dist(&CAPS, at(0., 0., 0.), &cube_mesh(0.1), at(0.0, 0.0, 0.5)),
        0.2,
        "capsule-mesh",
    );
    // Tetrahedron: a sphere centred at (t, t, t) is (3t - 1) / sqrt 3 from the slanted face.
    let t = 1.0;
    close(
        dist(&tetra(), at(0., 0., 0.), &BALL, at(t, t, t)),
        (3.0 * t - 1.0) / 3f64.sqrt() - 0.1,
        "tetra-sphere",
    );
    // Two cube meshes with a 0.3 gap along y.
    close(
        dist(
            &cube_mesh(0.1),
            at(0., 0., 0.),
            &cube_mesh(0.2),
            at(0., 0.6, 0.),
        ),
        0.3,
        "mesh-mesh",
    );
    // A tetrahedron's corner (0, 0, 0) below a cube mesh whose bottom is at z = -0.2.
    close(
        dist(&tetra(), at(0., 0., 0.), &cube_mesh(0.1), at(0., 0., -0.3)),
        0.2,
        "tetra-mesh",
    );
    close(
        dist(&tetra(), at(0., 0., 0.), &CYL, at(-0.4, 0.0, 0.5)),
        0.3,
        "tetra-cylinder",
    );
}

#[test]
fn witness_points_lie_on_the_surfaces() {
    let model = one_body_robot();
    let mut gm = GeometryModel::new(&model, &NoMeshes).unwrap();
    gm.add_collision("body", BALL, at(0., 0., 0.)).unwrap();
    let world = World::new(&[WorldObject::new(BOX, at(1.0, 0., 0.))]).unwrap();
    let mut gd = gm.data();
    let d = gm.distances(&mut gd, &[], &world, false).unwrap()[0];
    close(d.distance, 0.8, "distance");
    assert!(
        (d.point_a - Vector3::new(0.1, 0., 0.)).norm() < 1e-7,
        "{:?}",
        d.point_a
    );
    assert!(
        (d.point_b - Vector3::new(0.9, 0., 0.)).norm() < 1e-7,
        "{:?}",
        d.point_b
    );
    gm.check_collision(&mut gd, &[], &world, &CollisionOptions::default())
        .unwrap();
    let [wa, wb] = gd.witness(0, 1);
    assert!((wa - d.point_a).norm() < 1e-9 && (wb - d.point_b).norm() < 1e-9);
    let [ba, bb] = gd.witness(1, 0);
    assert!((ba - d.point_b).norm() < 1e-9 && (bb - d.point_a).norm() < 1e-9);
}
