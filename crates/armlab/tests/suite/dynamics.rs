//! Rigid-body dynamics by identities and by hand: RNEA against the CRBA mass matrix, forward
//! dynamics against inverse dynamics, the mass matrix symmetric positive definite, external
//! wrenches against the geometric Jacobian, the centre of mass against FK and finite
//! differences, energy conserved along a finely integrated free swing, a pendulum by hand,
//! typed errors, and no allocation. (The comparison with Pinocchio is in armlab-cli's suite,
//! `dynamics_pinocchio`, which loads example-robot-data URDFs.)

use crate::alloc::allocations;
use armlab::dynamics::DynamicsError;
use armlab::spatial::{pose_from_xyz_rpy, Pose};
use armlab::{Error, Joint, Mimic, Model, RigidBody, RigidBodyTree};
use nalgebra::{DMatrix, DVector, Matrix3};
use rand::{Rng, SeedableRng};

/// A tree with every kind of joint and body: principal and general revolute axes, an
/// unbounded (continuous) joint, a prismatic joint, non-identity ChildToJoint, a branch, a
/// massive body welded to the base, a fixed massive tool, a massless moving body with massive
/// children, and (with `mimic`) a mimic joint.
fn mixed_tree(mimic: bool) -> RigidBodyTree {
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let mut add = |name: &str, parent: &str, mut j: Joint, jtp: Pose, ctj: Pose, mass: f64| {
        j.set_transforms(jtp, ctj);
        let mut b = RigidBody::new(name).unwrap();
        b.set_joint(j);
        if mass > 0.0 {
            let c = [
                rng.random_range(-0.1..0.1),
                rng.random_range(-0.1..0.1),
                rng.random_range(0.0..0.2),
            ];
            let d = [
                rng.random_range(0.01..0.05),
                rng.random_range(0.01..0.05),
                rng.random_range(0.01..0.05),
            ];
            let r = *pose_from_xyz_rpy([0.0; 3], [0.3, -0.2, 0.7])
                .rotation
                .matrix();
            b.set_inertial_about_com(mass, c, &r, [d[0], d[1], d[2], 0.001, -0.002, 0.003])
                .unwrap();
        } else {
            b.set_mass(0.0).unwrap();
            b.set_inertia([0.0; 6]).unwrap();
        }
        t.add_body(b, parent).unwrap();
    };
    let id = Pose::identity();
    let p = pose_from_xyz_rpy;
    add(
        "pedestal",
        "base",
        Joint::fixed("jp").unwrap(),
        p([0.1, 0.0, 0.05], [0.0; 3]),
        id,
        3.0,
    );
    let mut ja = Joint::revolute("ja", [0.0, 0.0, 1.0]).unwrap();
    ja.set_unbounded().unwrap();
    add("a", "pedestal", ja, p([0.0, 0.0, 0.2], [0.0; 3]), id, 2.0);
    add(
        "b",
        "a",
        Joint::revolute("jb", [0.0, 0.6, 0.8]).unwrap(),
        p([0.0, 0.1, 0.3], [0.3, -0.2, 0.1]),
        p([0.05, 0.0, 0.0], [0.0, 0.4, 0.0]),
        1.5,
    );
    add(
        "c",
        "b",
        Joint::prismatic("jc", [1.0, 0.0, 0.0]).unwrap(),
        p([0.2, 0.0, 0.0], [0.0; 3]),
        id,
        1.0,
    );
    add(
        "side",
        "a",
        Joint::revolute("js", [-1.0, 0.0, 0.0]).unwrap(),
        p([0.1, 0.2, 0.0], [0.0; 3]),
        id,
        0.7,
    );
    let mut jm = Joint::revolute("jm", [0.0, -1.0, 0.0]).unwrap();
    if mimic {
        jm.set_mimic(Some(Mimic {
            joint: "ja".into(),
            multiplier: -0.5,
            offset: 0.1,
        }))
        .unwrap();
    }
    add("d", "c", jm, p([0.0, 0.0, 0.1], [0.0, 0.7, 0.0]), id, 0.0);
    add(
        "e",
        "d",
        Joint::revolute("je", [0.0, 1.0, 0.0]).unwrap(),
        p([0.0, 0.0, 0.15], [0.0, 1.2, 0.0]),
        p([0.0, 0.01, 0.0], [0.1, 0.0, 0.0]),
        0.8,
    );
    add(
        "tool",
        "e",
        Joint::fixed("jt").unwrap(),
        p([0.0, 0.03, 0.1], [0.2, 0.0, 0.5]),
        id,
        0.4,
    );
    t.set_gravity([0.3, -0.2, -9.81]).unwrap();
    t
}

fn models() -> Vec<Model> {
    vec![
        mixed_tree(false).compile().unwrap(),
        mixed_tree(true).compile().unwrap(),
    ]
}

fn random_vec(rng: &mut impl Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-scale..scale)).collect()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs() / scale))
}

#[test]
fn rnea_is_mass_matrix_times_qdd_plus_velocity_product_plus_gravity() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for model in models() {
        let mut ws = model.workspace();
        let n = model.nq();
        for s in 0..20 {
            let q = model.random_configuration_seeded(s);
            let qd = random_vec(&mut rng, n, 2.0);
            let qdd = random_vec(&mut rng, n, 3.0);
            let tau = model
                .inverse_dynamics(&mut ws, &q, Some(&qd), Some(&qdd), None)
                .unwrap()
                .to_vec();
            let m = model.mass_matrix(&mut ws, &q).unwrap().clone();
            let c = model.velocity_product(&mut ws, &q, &qd).unwrap().to_vec();
            let g = model.gravity_torque(&mut ws, &q).unwrap().to_vec();
            let mq = &m * DVector::from_column_slice(&qdd);
            let sum: Vec<f64> = (0..n).map(|k| mq[k] + c[k] + g[k]).collect();
            assert!(max_rel(&tau, &sum) < 1e-12, "{tau:?} vs {sum:?}");
            // Each column of M from the RNEA: ID(q, 0, e_k) - ID(q, 0, 0).
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                let col = model
                    .inverse_dynamics(&mut ws, &q, None, Some(&e), None)
                    .unwrap()
                    .to_vec();
                let col: Vec<f64> = col.iter().zip(&g).map(|(a, b)| a - b).collect();
                let mk: Vec<f64> = m.column(k).iter().copied().collect();
                assert!(max_rel(&col, &mk) < 1e-12, "column {k}");
            }
            // velocityProduct = ID(q, qd, 0) - ID(q, 0, 0).
            let id_qd = model
                .inverse_dynamics(&mut ws, &q, Some(&qd), None, None)
                .unwrap()
                .to_vec();
            let diff: Vec<f64> = id_qd.iter().zip(&g).map(|(a, b)| a - b).collect();
            assert!(max_rel(&c, &diff) < 1e-12);
        }
    }
}

#[test]
fn the_mass_matrix_is_symmetric_positive_definite() {
    for model in models() {
        let mut ws = model.workspace();
        for s in 0..50 {
            let q = model.random_configuration_seeded(s);
            let m = model.mass_matrix(&mut ws, &q).unwrap().clone();
            assert_eq!(m, m.transpose(), "exactly symmetric");
            let eig = m.clone().symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "eigenvalues {eig}");
            // Kinetic energy from the Jacobians equals qd^T M qd / 2.
            let qd = DVector::from_fn(model.nq(), |k, _| ((k + s as usize) % 5) as f64 - 2.0);
            let ke = 0.5 * qd.dot(&(&m * &qd));
            assert!((ke - kinetic_energy(&model, &q, qd.as_slice())).abs() < 1e-12 * ke.max(1.0));
        }
    }
}

/// `sum_i (m_i |v_ci|^2 + w_i^T I_ci w_i) / 2` from the geometric Jacobians.
fn kinetic_energy(model: &Model, q: &[f64], qd: &[f64]) -> f64 {
    let mut ws = model.workspace();
    let qd = DVector::from_column_slice(qd);
    let mut ke = 0.0;
    for b in model.description().bodies() {
        let j = model.geometric_jacobian(&mut ws, q, b.name()).unwrap();
        let tw = &j * &qd;
        let x = *model
            .forward_kinematics(&mut ws, q)
            .unwrap()
            .pose(model.frame(b.name()).unwrap());
        let w = tw.fixed_rows::<3>(0).into_owned();
        let v0 = tw.fixed_rows::<3>(3).into_owned();
        let r = *x.rotation.matrix();
        let c = r * b.center_of_mass();
        let vc = v0 + w.cross(&c);
        let [xx, yy, zz, yz, xz, xy] = b.inertia_about_com();
        let ic = r * Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz) * r.transpose();
        ke += 0.5 * (b.mass() * vc.norm_squared() + w.dot(&(ic * w)));
    }
    ke
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    for model in models() {
        let mut ws = model.workspace();
        let n = model.nq();
        for s in 0..30 {
            let q = model.random_configuration_seeded(s);
            let qd = random_vec(&mut rng, n, 2.0);
            let qdd = random_vec(&mut rng, n, 3.0);
            let mut fext = vec![[0.0; 6]; model.num_bodies()];
            for row in fext.iter_mut().step_by(2) {
                *row = [0.1, -0.2, 0.3, 1.0, -2.0, 0.5];
            }
            let tau = model
                .inverse_dynamics(&mut ws, &q, Some(&qd), Some(&qdd), Some(&fext))
                .unwrap()
                .to_vec();
            let back = model
                .forward_dynamics(&mut ws, &q, Some(&qd), &tau, Some(&fext))
                .unwrap()
                .to_vec();
            assert!(max_rel(&back, &qdd) < 1e-9, "{back:?} vs {qdd:?}");
        }
    }
}

#[test]
fn external_wrenches_enter_through_the_transposed_jacobian() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for model in models() {
        let mut ws = model.workspace();
        let n = model.nq();
        for s in 0..10 {
            let q = model.random_configuration_seeded(s);
            let g = model.gravity_torque(&mut ws, &q).unwrap().to_vec();
            for body in ["a", "c", "e", "tool", "pedestal"] {
                let w: [f64; 6] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
                // In the body frame about its origin, through externalForce with q.
                let fext = model.external_force(&mut ws, body, &w, Some(&q)).unwrap();
                let tau = model
                    .inverse_dynamics(&mut ws, &q, None, None, Some(&fext))
                    .unwrap()
                    .to_vec();
                // Independently: J_body^T expressed in the body frame (body-frame Jacobian).
                let f = model.frame(body).unwrap();
                let mut kin = model.forward_kinematics(&mut ws, &q).unwrap();
                let jb = kin.jacobian(f, armlab::JacobianFrame::Body).clone();
                let jt = jb.transpose() * nalgebra::Vector6::from_column_slice(&w);
                let want: Vec<f64> = (0..n).map(|k| g[k] - jt[k]).collect();
                assert!(max_rel(&tau, &want) < 1e-12, "{body}: {tau:?} vs {want:?}");
                // Without q the same wrench counts about the base origin: a pure force through
                // the base origin along the first joint's axis (z) gives that joint no torque.
                let fz = model
                    .external_force(&mut ws, body, &[0.0, 0.0, 0.0, 0.0, 0.0, 5.0], None)
                    .unwrap();
                let t2 = model
                    .inverse_dynamics(&mut ws, &q, None, None, Some(&fz))
                    .unwrap()
                    .to_vec();
                // (Not through a mimic joint of ja: bodies below jm, when it is one.)
                let below_mimic = model.joint_index("jm").is_err() && matches!(body, "e" | "tool");
                let ka = model.joint_index("ja").unwrap();
                if !below_mimic {
                    assert!((t2[ka] - g[ka]).abs() < 1e-12, "{body}");
                }
            }
        }
    }
}

#[test]
fn center_of_mass_matches_fk_and_finite_differences() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for model in models() {
        let mut ws = model.workspace();
        for s in 0..10 {
            let q = model.random_configuration_seeded(s);
            let (c, j) = model.center_of_mass(&mut ws, &q).unwrap();
            let j = j.clone();
            // By hand: sum of m_i (p_i + R_i c_i) over every body, the one welded to the base
            // (pedestal) included.
            let mut h = nalgebra::Vector3::zeros();
            let mut m = 0.0;
            for b in model.description().bodies() {
                let x = *model
                    .forward_kinematics(&mut ws, &q)
                    .unwrap()
                    .pose(model.frame(b.name()).unwrap());
                h += (x.translation.vector + x.rotation * b.center_of_mass()) * b.mass();
                m += b.mass();
            }
            assert!((c - h / m).norm() < 1e-14);
            let qd = random_vec(&mut rng, model.nq(), 1.0);
            let eps = 1e-6;
            let at = |t: f64, ws: &mut armlab::Workspace| {
                let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + t * b).collect();
                model.center_of_mass(ws, &qt).unwrap().0
            };
            let fd = (at(eps, &mut ws) - at(-eps, &mut ws)) / (2.0 * eps);
            let jq = j * DVector::from_column_slice(&qd);
            assert!((fd - jq).norm() < 1e-8, "{fd} vs {jq}");
        }
    }
}

/// `qd^T M qd / 2 - m g . c`, the energy of a free swing.
fn energy(model: &Model, ws: &mut armlab::Workspace, q: &[f64], qd: &[f64]) -> f64 {
    let m = model.mass_matrix(ws, q).unwrap().clone();
    let v = DVector::from_column_slice(qd);
    let (c, _) = model.center_of_mass(ws, q).unwrap();
    0.5 * v.dot(&(&m * &v)) - model.total_mass() * model.gravity().dot(&c)
}

#[test]
#[allow(clippy::needless_range_loop)]
fn energy_is_conserved_along_a_free_swing() {
    for model in models() {
        let mut ws = model.workspace();
        let n = model.nq();
        let mut q = model.random_configuration_seeded(11);
        let mut qd = vec![0.5; n];
        let zero = vec![0.0; n];
        let e0 = energy(&model, &mut ws, &q, &qd);
        // RK4, 1 ms steps, 0.5 s.
        let h = 1e-3;
        let mut f = |q: &[f64], qd: &[f64]| {
            model
                .forward_dynamics(&mut ws, q, Some(qd), &zero, None)
                .unwrap()
                .to_vec()
        };
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * y).collect()
        };
        for _ in 0..500 {
            let k1v = qd.clone();
            let k1a = f(&q, &qd);
            let k2v = add(&qd, &k1a, h / 2.0);
            let k2a = f(&add(&q, &k1v, h / 2.0), &k2v);
            let k3v = add(&qd, &k2a, h / 2.0);
            let k3a = f(&add(&q, &k2v, h / 2.0), &k3v);
            let k4v = add(&qd, &k3a, h);
            let k4a = f(&add(&q, &k3v, h), &k4v);
            for k in 0..n {
                q[k] += h / 6.0 * (k1v[k] + 2.0 * k2v[k] + 2.0 * k3v[k] + k4v[k]);
                qd[k] += h / 6.0 * (k1a[k] + 2.0 * k2a[k] + 2.0 * k3a[k] + k4a[k]);
            }
        }
        let e1 = energy(&model, &mut ws, &q, &qd);
        assert!(
            (e1 - e0).abs() < 1e-7 * e0.abs().max(1.0),
            "energy {e0} -> {e1}"
        );
        // It did swing.
        assert!(qd.iter().any(|v| (v - 0.5).abs() > 0.1));
    }
}

#[test]
fn a_pendulum_by_hand() {
    // A point mass m on a massless rod of length l, revolute about y at the base, gravity
    // -g z. At angle q the mass is at (l sin q, 0, l cos q) (rotation about y):
    // tau = m l^2 qdd - m g l sin q; M = m l^2; centre of mass l (sin q, 0, cos q).
    let (m, l, g) = (2.0, 0.7, 9.81);
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut b = RigidBody::new("bob").unwrap();
    b.set_joint(Joint::revolute("j", [0.0, 1.0, 0.0]).unwrap());
    b.set_inertial_about_com(m, [0.0, 0.0, l], &Matrix3::identity(), [0.0; 6])
        .unwrap();
    t.add_body(b, "base").unwrap();
    t.set_gravity([0.0, 0.0, -g]).unwrap();
    let model = t.compile().unwrap();
    let mut ws = model.workspace();
    for (q, qd, qdd) in [(0.3, 0.0, 0.0), (-1.2, 2.0, 0.5), (2.5, -1.0, -3.0)] {
        let tau = model
            .inverse_dynamics(&mut ws, &[q], Some(&[qd]), Some(&[qdd]), None)
            .unwrap()[0];
        let want = m * l * l * qdd - m * g * l * f64::sin(q);
        assert!((tau - want).abs() < 1e-12, "{tau} vs {want}");
        let mm = model.mass_matrix(&mut ws, &[q]).unwrap()[(0, 0)];
        assert!((mm - m * l * l).abs() < 1e-12);
        let a = model
            .forward_dynamics(&mut ws, &[q], Some(&[qd]), &[0.0], None)
            .unwrap()[0];
        assert!((a - g / l * f64::sin(q)).abs() < 1e-12);
        let (c, j) = model.center_of_mass(&mut ws, &[q]).unwrap();
        assert!((c - nalgebra::Vector3::new(l * q.sin(), 0.0, l * q.cos())).norm() < 1e-14);
        assert!((j[(0, 0)] - l * q.cos()).abs() < 1e-14 && (j[(2, 0)] + l * q.sin()).abs() < 1e-14);
    }
    // Gravity defaults to zero, as in MATLAB.
    let mut t0 = t.clone();
    t0.set_gravity([0.0; 3]).unwrap();
    let m0 = t0.compile().unwrap();
    let mut ws0 = m0.workspace();
    assert_eq!(m0.gravity_torque(&mut ws0, &[0.7]).unwrap(), &[0.0]);
    assert_eq!(
        RigidBodyTree::new("b").unwrap().gravity(),
        nalgebra::Vector3::zeros()
    );
}

#[test]
fn a_robot_without_mass_has_zero_dynamics_and_no_forward_dynamics() {
    let mut tree = armlab::robots::mover6().unwrap();
    tree.set_gravity([0.0, 0.0, -9.81]).unwrap();
    let model = tree.compile().unwrap();
    let mut ws = model.workspace();
    let q = model.random_configuration_seeded(1);
    let qd = vec![1.0; 6];
    let tau = model
        .inverse_dynamics(&mut ws, &q, Some(&qd), Some(&qd), None)
        .unwrap();
    assert!(tau.iter().all(|t| *t == 0.0));
    assert!(model
        .mass_matrix(&mut ws, &q)
        .unwrap()
        .iter()
        .all(|v| *v == 0.0));
    let err = model
        .forward_dynamics(&mut ws, &q, None, &[0.0; 6], None)
        .unwrap_err();
    assert!(
        matches!(err, Error::Dynamics(DynamicsError::Singular { .. })),
        "{err}"
    );
    let msg = err.to_string();
    for b in ["link1", "link2", "link3", "link4", "link5", "link6"] {
        assert!(msg.contains(b), "{msg}");
    }
    assert!(matches!(
        model.center_of_mass(&mut ws, &q),
        Err(Error::Dynamics(DynamicsError::NoMass))
    ));
}

#[test]
fn bad_inputs_get_typed_errors() {
    let model = mixed_tree(false).compile().unwrap();
    let mut ws = model.workspace();
    let q = model.home_configuration();
    let n = model.nq();
    let short = vec![0.0; n - 1];
    let e = model
        .inverse_dynamics(&mut ws, &q, Some(&short), None, None)
        .unwrap_err();
    assert!(
        matches!(e, Error::Dynamics(DynamicsError::Length { what: "qd", .. })),
        "{e}"
    );
    let e = model
        .inverse_dynamics(&mut ws, &short, None, None, None)
        .unwrap_err();
    assert!(matches!(e, Error::ConfigLength { .. }), "{e}");
    let mut nan = vec![0.0; n];
    nan[2] = f64::NAN;
    let e = model
        .forward_dynamics(&mut ws, &q, None, &nan, None)
        .unwrap_err();
    assert!(
        e.to_string().contains("tau") && e.to_string().contains("'jc'"),
        "{e}"
    );
    let e = model
        .inverse_dynamics(&mut ws, &q, None, None, Some(&[[0.0; 6]; 2]))
        .unwrap_err();
    assert!(
        matches!(e, Error::Dynamics(DynamicsError::WrenchRows { .. })),
        "{e}"
    );
    let mut fext = vec![[0.0; 6]; model.num_bodies()];
    fext[3][4] = f64::INFINITY;
    let e = model
        .inverse_dynamics(&mut ws, &q, None, None, Some(&fext))
        .unwrap_err();
    assert!(e.to_string().contains("'c'"), "{e}");
    assert!(model
        .external_force(&mut ws, "base", &[0.0; 6], None)
        .is_err());
    assert!(model
        .external_force(&mut ws, "nope", &[0.0; 6], None)
        .is_err());
    assert!(model
        .external_force(&mut ws, "a", &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], None)
        .is_err());
    // Huge finite inputs overflow into an error, never a NaN result.
    let big = vec![1e200; n];
    let e = model
        .inverse_dynamics(&mut ws, &q, Some(&big), Some(&big), None)
        .unwrap_err();
    assert!(
        matches!(e, Error::Dynamics(DynamicsError::Overflow { .. })),
        "{e}"
    );
    // Another model's workspace is refused.
    let other = mixed_tree(true).compile().unwrap();
    assert!(other.mass_matrix(&mut ws, &q).is_err());
    // A rod along its own axis has no inertia about it: singular, every body has mass.
    let mut t = RigidBodyTree::new("base").unwrap();
    let mut b = RigidBody::new("rod").unwrap();
    b.set_joint(Joint::revolute("j", [0.0, 0.0, 1.0]).unwrap());
    b.set_inertial_about_com(
        1.0,
        [0.0, 0.0, 0.5],
        &Matrix3::identity(),
        [0.1, 0.1, 0.0, 0.0, 0.0, 0.0],
    )
    .unwrap();
    t.add_body(b, "base").unwrap();
    let m = t.compile().unwrap();
    let mut w = m.workspace();
    let e = m
        .forward_dynamics(&mut w, &[0.0], None, &[1.0], None)
        .unwrap_err();
    assert!(e.to_string().contains("joint 'j'"), "{e}");
}

#[test]
fn dynamics_do_not_allocate() {
    for model in models() {
        let mut ws = model.workspace();
        let n = model.nq();
        let qs: Vec<Vec<f64>> = (0..50)
            .map(|s| model.random_configuration_seeded(s))
            .collect();
        let v = vec![0.3; n];
        let fext = vec![[0.1; 6]; model.num_bodies()];
        let before = allocations();
        let mut sum = 0.0;
        for q in &qs {
            sum += model
                .inverse_dynamics(&mut ws, q, Some(&v), Some(&v), Some(&fext))
                .unwrap()[0];
            sum += model.mass_matrix(&mut ws, q).unwrap()[(0, 0)];
            sum += model
                .forward_dynamics(&mut ws, q, Some(&v), &v, Some(&fext))
                .unwrap()[0];
            sum += model.velocity_product(&mut ws, q, &v).unwrap()[0];
            sum += model.gravity_torque(&mut ws, q).unwrap()[0];
            sum += model.center_of_mass(&mut ws, q).unwrap().0.x;
        }
        assert_eq!(allocations() - before, 0, "allocations in the loop");
        assert!(sum.is_finite());
    }
}

#[test]
fn mass_matrix_with_a_mimic_joint_is_the_reduced_one() {
    // The mimic tree is the plain tree constrained by q_m = -0.5 q_a + 0.1: with G the
    // (n+1) x n map from the reduced velocities, M_mimic = G^T M_plain G.
    let plain = mixed_tree(false).compile().unwrap();
    let mim = mixed_tree(true).compile().unwrap();
    let (mut wp, mut wm) = (plain.workspace(), mim.workspace());
    let ka = mim.joint_index("ja").unwrap();
    let km = plain.joint_index("jm").unwrap();
    let np = plain.nq();
    let nm = mim.nq();
    let mut g = DMatrix::zeros(np, nm);
    let names = mim.config_joint_names();
    for (c, name) in names.iter().enumerate() {
        g[(plain.joint_index(name).unwrap(), c)] = 1.0;
    }
    g[(km, ka)] = -0.5;
    for s in 0..10 {
        let qm = mim.random_configuration_seeded(s);
        let mut qp = vec![0.0; np];
        for (c, name) in names.iter().enumerate() {
            qp[plain.joint_index(name).unwrap()] = qm[c];
        }
        qp[km] = -0.5 * qm[ka] + 0.1;
        let mp = plain.mass_matrix(&mut wp, &qp).unwrap().clone();
        let mm = mim.mass_matrix(&mut wm, &qm).unwrap().clone();
        let want = g.transpose() * mp * &g;
        assert!((mm - &want).abs().max() < 1e-12 * want.abs().max());
    }
}
