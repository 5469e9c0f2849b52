//! Round trips of the rotation representations on random inputs, including the edge cases
//! (gimbal lock, angle pi) mixed in on purpose.

use armlab::spatial::*;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -PI..PI,
        1 => Just(FRAC_PI_2),
        1 => Just(-FRAC_PI_2),
        1 => Just(PI),
        1 => Just(0.0),
    ]
}

fn seq() -> impl Strategy<Value = EulerSequence> {
    (0usize..12).prop_map(|i| EulerSequence::ALL[i])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn euler_round_trip(a in angle(), b in angle(), c in angle(), s in seq()) {
        let r = eul2rotm([a, b, c], s);
        let back = rotm2eul(&r, s);
        prop_assert!((eul2rotm(back, s) - r).abs().max() < 1e-9);
        let q = eul2quat([a, b, c], s);
        prop_assert!((quat2rotm(q) - r).abs().max() < 1e-12);
        let e2 = quat2eul(q, s);
        prop_assert!((eul2rotm(e2, s) - r).abs().max() < 1e-9);
    }

    #[test]
    fn quaternion_and_axis_angle_round_trip(
        x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0, th in angle()
    ) {
        prop_assume!(x * x + y * y + z * z > 1e-6);
        let r = axang2rotm([x, y, z, th]);
        // Orthonormal with det +1.
        prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).abs().max() < 1e-14);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
        let q = rotm2quat(&r);
        prop_assert!(q[0] >= 0.0);
        prop_assert!((quat2rotm(q) - r).abs().max() < 1e-14);
        let aa = rotm2axang(&r);
        prop_assert!((axang2rotm(aa) - r).abs().max() < 1e-12);
        prop_assert!((aa[3] - th.abs()).abs() < 1e-9 || (aa[3] - (2.0 * PI - th.abs())).abs() < 1e-9);
        let t = trvec2tform([x, y, z]) * rotm2tform(&r);
        prop_assert!((tform2rotm(&t) - r).abs().max() == 0.0);
        prop_assert_eq!(tform2trvec(&t), nalgebra::Vector3::new(x, y, z));
        let p = tform_to_pose(&t, "t").unwrap();
        prop_assert!((pose_to_tform(&p) - t).abs().max() == 0.0);
    }

    #[test]
    fn rpy_matches_urdf_convention(r in angle(), p in angle(), y in angle()) {
        // URDF: fixed-axis roll about X, then pitch about Y, then yaw about Z.
        let m = rpy2rotm([r, p, y]);
        prop_assert!((m - rotz(y) * roty(p) * rotx(r)).abs().max() < 1e-15);
        prop_assert!((rpy2rotm(rotm2rpy(&m)) - m).abs().max() < 1e-9);
    }
}
