//! Misuse is a typed error that names what is wrong; nothing panics.

use armlab::{Error, Model};

fn mover6() -> Model {
    armlab::robots::mover6().unwrap().compile().unwrap()
}

#[test]
fn unknown_names() {
    let m = mover6();
    let mut ws = m.workspace();
    let q = m.home_configuration();
    let e = m.get_transform(&mut ws, &q, "link7", None).unwrap_err();
    assert!(matches!(&e, Error::UnknownBody { name, .. } if name == "link7"));
    assert!(e.to_string().contains("link6"), "lists known names: {e}");
    assert!(matches!(
        m.joint_index("joint9"),
        Err(Error::UnknownJoint { .. })
    ));
    assert!(matches!(
        m.geometric_jacobian(&mut ws, &q, "base_link"),
        Err(Error::BaseNotABody(..))
    ));
}

#[test]
fn bad_configurations() {
    let m = mover6();
    let mut ws = m.workspace();
    assert_eq!(
        m.forward_kinematics(&mut ws, &[0.0; 5]).unwrap_err(),
        Error::ConfigLength {
            expected: 6,
            got: 5
        }
    );
    let mut q = m.home_configuration();
    q[2] = f64::NAN;
    let e = m.forward_kinematics(&mut ws, &q).unwrap_err();
    assert!(matches!(&e, Error::NonFiniteConfig { joint, .. } if joint == "joint3"));
    q[2] = f64::INFINITY;
    assert!(m.forward_kinematics(&mut ws, &q).is_err());
}

#[test]
fn out_of_limits_is_computed_and_reported() {
    let m = mover6();
    let mut q = m.home_configuration();
    q[1] = 2.0; // joint2's upper limit is 60 deg
    assert!(m.forward_kinematics(&mut m.workspace(), &q).is_ok());
    let v = m.limit_violations(&q);
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].joint, "joint2");
}

#[test]
fn workspace_of_another_model_is_refused() {
    let a = mover6();
    let b = mover6();
    let mut ws = a.workspace();
    assert!(matches!(
        b.forward_kinematics(&mut ws, &b.home_configuration()),
        Err(Error::ForeignWorkspace)
    ));
}

#[test]
fn named_configurations() {
    let m = mover6();
    let q = m.config_from_named(&[("joint3", 0.5)]).unwrap();
    assert_eq!(q[2], 0.5);
    assert_eq!(m.config_to_named(&q)[2], ("joint3".to_string(), 0.5));
    assert!(m.config_from_named(&[("nope", 0.5)]).is_err());
}

#[test]
fn random_configurations_follow_the_toolbox_rule() {
    let m = mover6();
    for s in 0..200 {
        let q = m.random_configuration_seeded(s);
        assert!(m.limit_violations(&q).is_empty());
    }
    assert_eq!(
        m.random_configuration_seeded(7),
        m.random_configuration_seeded(7)
    );
    assert_ne!(
        m.random_configuration_seeded(7),
        m.random_configuration_seeded(8)
    );
    // Unbounded joints: standard normal samples, so not all within +-pi but finite and spread.
    let u = armlab::robots::mover6_description()
        .unwrap()
        .compile()
        .unwrap();
    let mut sum2 = 0.0;
    let n = 2000;
    for s in 0..n {
        let q = u.random_configuration_seeded(s);
        sum2 += q.iter().map(|v| v * v).sum::<f64>();
    }
    let var = sum2 / (6 * n) as f64;
    assert!((var - 1.0).abs() < 0.1, "variance of N(0,1) samples: {var}");
}
