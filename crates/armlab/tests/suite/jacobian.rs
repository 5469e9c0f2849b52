//! The geometric Jacobian against central finite differences of forward kinematics:
//! `[omega; v] = J dq`, with `v` the velocity of the body origin and `omega` from
//! `log(R(q + h e_k) R(q - h e_k)^T) / 2h`.

use crate::common;

use armlab::{JacobianFrame, Model};
use common::fd_jacobian;
use nalgebra::Vector3;

fn check(model: &Model, body: &str, seeds: std::ops::Range<u64>) {
    let mut ws = model.workspace();
    let f = model.frame(body).unwrap();
    for seed in seeds {
        let q = model.random_configuration_seeded(seed);
        let fd = fd_jacobian(model, &q, body);
        let mut kin = model.forward_kinematics(&mut ws, &q).unwrap();
        let j = kin.jacobian(f, JacobianFrame::Base).clone();
        let d = (&j - &fd).abs().max();
        assert!(d < 1e-7, "{body} seed {seed}: |J - FD| = {d}\n{j}\n{fd}");
        // Body frame = blockdiag(R^T, R^T) * base frame.
        let rt = kin.pose(f).rotation.matrix().transpose();
        let jb = kin.jacobian(f, JacobianFrame::Body).clone();
        for c in 0..model.nq() {
            let w = rt * Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
            let v = rt * Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
            for r in 0..3 {
                assert!((jb[(r, c)] - w[r]).abs() < 1e-12);
                assert!((jb[(r + 3, c)] - v[r]).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn mover6_jacobian_matches_finite_differences() {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    for body in ["link6", "link4", "link1"] {
        check(&model, body, 0..50);
    }
}

#[test]
fn task1_jacobian_matches_finite_differences() {
    let model = armlab::robots::lab_task1().unwrap().compile().unwrap();
    check(&model, "endeffector", 0..50);
    check(&model, "body2", 0..10);
}

#[test]
fn columns_of_joints_off_the_path_are_zero() {
    let model = armlab::robots::mover6().unwrap().compile().unwrap();
    let q = model.random_configuration_seeded(3);
    let j = model
        .geometric_jacobian(&mut model.workspace(), &q, "link2")
        .unwrap();
    for c in 2..6 {
        assert!(j.column(c).iter().all(|v| *v == 0.0));
    }
    // Joint 1 turns about -z: its angular column is (0, 0, -1).
    assert_eq!((j[(0, 0)], j[(1, 0)], j[(2, 0)]), (0.0, 0.0, -1.0));
}
