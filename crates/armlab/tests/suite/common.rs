//! Helpers shared by the integration tests.

use armlab::spatial::{rotm2axang, Pose};
use armlab::{Model, Workspace};
use nalgebra::{Matrix6xX, Vector3};

/// The Jacobian by central finite differences of FK: linear rows from the origin's motion,
/// angular rows from `log(R(q + h e_k) R(q - h e_k)^T) / 2h`.
#[allow(dead_code)]
pub fn fd_jacobian(model: &Model, q: &[f64], body: &str) -> Matrix6xX<f64> {
    let h = 1e-6;
    let mut ws = model.workspace();
    let f = model.frame(body).unwrap();
    let mut j = Matrix6xX::zeros(model.nq());
    for k in 0..model.nq() {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[k] += h;
        qm[k] -= h;
        let tp = *model.forward_kinematics(&mut ws, &qp).unwrap().pose(f);
        let tm = *model.forward_kinematics(&mut ws, &qm).unwrap().pose(f);
        let aa = rotm2axang(&(tp.rotation.matrix() * tm.rotation.matrix().transpose()));
        let w = Vector3::new(aa[0], aa[1], aa[2]) * aa[3] / (2.0 * h);
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        for r in 0..3 {
            j[(r, k)] = w[r];
            j[(r + 3, k)] = v[r];
        }
    }
    j
}

/// The pose of `body` at `q` by the model's FK.
pub fn pose_of(model: &Model, ws: &mut Workspace, q: &[f64], body: &str) -> Pose {
    let f = model.frame(body).unwrap();
    *model.forward_kinematics(ws, q).unwrap().pose(f)
}

/// Largest entry difference of the two 4x4 matrices.
pub fn pose_diff(a: &Pose, b: &Pose) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).abs().max()
}
