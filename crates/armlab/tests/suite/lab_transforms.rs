//! The lab's transforms (Tasks 1-3) reproduced by independent means: planar trigonometry for the
//! Task 1 arm, and the URDF geometry walked point to point for the Mover6.

use armlab::robots;
use armlab::spatial::Tform;
use std::f64::consts::FRAC_PI_2;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// A planar pose (x, y, heading) as a 4x4 transform, written out by hand.
fn planar(x: f64, y: f64, th: f64) -> Tform {
    let (s, c) = th.sin_cos();
    #[rustfmt::skip]
    let t = Tform::new(
        c, -s, 0.0, x,
        s,  c, 0.0, y,
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0);
    t
}

fn assert_close(a: &Tform, b: &Tform, tol: f64, what: &str) {
    let d = (a - b).abs().max();
    assert!(d < tol, "{what}: differs by {d}\n{a}\n{b}");
}

/// Task 1 at home (45, 30, 0, 45 deg), by planar trigonometry:
/// - body1 sits at (0.25, 0.25) with heading 45;
/// - body2: 1 along body1's x, heading 45 + 30 = 75;
/// - body3: (0.6, -0.1) in body2's frame, heading 75 - 90 + 0 = -15;
/// - body4: 1 along body3's x, heading -15 + 45 = 30;
/// - endeffector = body4.
fn task1_by_hand() -> Vec<(&'static str, Tform)> {
    let (x1, y1, h1) = (0.25, 0.25, deg(45.0));
    let h2 = h1 + deg(30.0);
    let (x2, y2) = (x1 + h1.cos(), y1 + h1.sin());
    // (0.6, -0.1) rotated by body2's heading.
    let (x3, y3) = (
        x2 + 0.6 * h2.cos() + 0.1 * h2.sin(),
        y2 + 0.6 * h2.sin() - 0.1 * h2.cos(),
    );
    let h3 = h2 - FRAC_PI_2;
    let (x4, y4) = (x3 + h3.cos(), y3 + h3.sin());
    let h4 = h3 + deg(45.0);
    vec![
        ("body1", planar(x1, y1, h1)),
        ("body2", planar(x2, y2, h2)),
        ("body3", planar(x3, y3, h3)),
        ("body4", planar(x4, y4, h4)),
        ("endeffector", planar(x4, y4, h4)),
    ]
}

#[test]
fn task1_tree_matches_the_lab() {
    let tree = robots::lab_task1().unwrap();
    assert_eq!(tree.num_bodies(), 5);
    let model = tree.compile().unwrap();
    assert_eq!(model.nq(), 4);
    let home = model.home_configuration();
    let want = [45.0, 30.0, 0.0, 45.0].map(deg);
    for (a, b) in home.iter().zip(want) {
        assert!((a - b).abs() < 1e-15);
    }
}

#[test]
fn task1_and_task2a_base_to_every_body_at_home() {
    let model = robots::lab_task1().unwrap().compile().unwrap();
    let mut ws = model.workspace();
    let q = model.home_configuration();
    for (body, hand) in task1_by_hand() {
        let t = model.get_transform(&mut ws, &q, body, None).unwrap();
        assert_close(&t, &hand, 1e-12, body);
    }
    // The end effector: heading 30 deg, nothing moves in z.
    let t = model
        .get_transform(&mut ws, &q, "endeffector", None)
        .unwrap();
    assert!((t[(0, 0)] - deg(30.0).cos()).abs() < 1e-12);
    assert_eq!(t[(2, 3)], 0.0);
}

#[test]
fn task2b_body1_to_end_effector() {
    // Pose of the end effector expressed in body1: inv(T_base_body1) * T_base_ee, by hand in
    // the plane: rotate the offset by -45 deg; heading 30 - 45 = -15 deg.
    let hand = task1_by_hand();
    let (t1, tee) = (hand[0].1, hand[4].1);
    let (dx, dy) = (tee[(0, 3)] - t1[(0, 3)], tee[(1, 3)] - t1[(1, 3)]);
    let (s, c) = deg(45.0).sin_cos();
    let want = planar(c * dx + s * dy, -s * dx + c * dy, deg(-15.0));
    let model = robots::lab_task1().unwrap().compile().unwrap();
    let mut ws = model.workspace();
    let q = model.home_configuration();
    let t = model
        .get_transform(&mut ws, &q, "endeffector", Some("body1"))
        .unwrap();
    assert_close(&t, &want, 1e-12, "T_body1_endeffector");
}

#[test]
fn task2d_pairwise_products_equal_the_overall_transform_both_ways() {
    let model = robots::lab_task1().unwrap().compile().unwrap();
    let mut ws = model.workspace();
    let chain = ["base", "body1", "body2", "body3", "body4", "endeffector"];
    for seed in 0..20 {
        let q = model.random_configuration_seeded(seed);
        let overall = model
            .get_transform(&mut ws, &q, "endeffector", Some("base"))
            .unwrap();
        let mut walk = Tform::identity();
        for w in chain.windows(2) {
            walk *= model.get_transform(&mut ws, &q, w[1], Some(w[0])).unwrap();
        }
        assert_close(&walk, &overall, 1e-12, "forward walk");
        // End effector to base: the inverse walk, child frames expressed in their children.
        let back = model
            .get_transform(&mut ws, &q, "base", Some("endeffector"))
            .unwrap();
        let mut walk = Tform::identity();
        for w in chain.windows(2).rev() {
            walk *= model.get_transform(&mut ws, &q, w[0], Some(w[1])).unwrap();
        }
        assert_close(&walk, &back, 1e-12, "inverse walk");
        assert_close(&(back * overall), &Tform::identity(), 1e-12, "inverse");
    }
}

/// Task 3: base_link -> link6 at home, walked point to point from the URDF rows. Only joint3's
/// origin rotates (pitch t = 1.57079632679 about y), so every later offset `(x, 0, z)` in link3..5
/// turns into base coordinates `(x cos t + z sin t, 0, -x sin t + z cos t)`.
#[test]
fn task3_mover6_home_by_hand() {
    #[allow(clippy::approx_constant)]
    let t: f64 = 1.57079632679;
    let (s, c) = t.sin_cos();
    let z3 = 0.130 + 0.0625 + 0.190; // link3's origin height
    let offsets = [(-0.06, 0.0), (0.0, 0.290), (0.0, 0.055)]; // link4, link5, link6 (x, z)
    let (mut x, mut z) = (0.0, z3);
    for (ox, oz) in offsets {
        x += ox * c + oz * s;
        z += -ox * s + oz * c;
    }
    #[rustfmt::skip]
    let hand = Tform::new(
        c, 0.0, s, x,
        0.0, 1.0, 0.0, 0.0,
        -s, 0.0, c, z,
        0.0, 0.0, 0.0, 1.0);
    for tree in [
        robots::mover6().unwrap(),
        robots::mover6_description().unwrap(),
    ] {
        let model = tree.compile().unwrap();
        let mut ws = model.workspace();
        let q = model.home_configuration();
        let tf = model.get_transform(&mut ws, &q, "link6", None).unwrap();
        assert_close(&tf, &hand, 1e-12, "mover6 home");
    }
    // In round numbers: 0.345 m forward, 0.4425 m up, the tool z axis along base x.
    assert!((x - 0.345).abs() < 1e-9 && (z - 0.4425).abs() < 1e-9);
}

#[test]
fn mover6_has_the_driver_limits() {
    let model = robots::mover6().unwrap().compile().unwrap();
    assert_eq!(model.nq(), 6);
    assert!((model.lower_limits()[1] - deg(-50.0)).abs() < 1e-15);
    assert!((model.upper_limits()[2] - deg(75.0)).abs() < 1e-15);
    assert!((model.max_velocities()[5].unwrap() - deg(100.0)).abs() < 1e-15);
    let unbounded = robots::mover6_description().unwrap().compile().unwrap();
    assert!(unbounded.lower_limits().iter().all(|v| v.is_infinite()));
}
