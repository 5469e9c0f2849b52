//! Recursive Newton-Euler inverse dynamics in base coordinates.
//!
//! With every joint's motion subspace `S_i` and every body's inertia `I_i` in base coordinates
//! about the base origin (computed once from forward kinematics), the passes need no frame
//! changes:
//!
//! - forward, parents first: `v_i = v_p + S_i qd_i`,
//!   `a_i = a_p + S_i qdd_i + v_i x_m (S_i qd_i)` from `a_0 = [0; -g]`, and
//!   `f_i = I_i a_i + v_i x_f (I_i v_i) - fext_i`;
//! - backward, children first: `tau_i = S_i^T f_i`, `f_p += f_i`.

use super::spatial::{Twist, Wrench};
use super::{Buffers, WrenchRow};
use crate::Model;

/// Fills `b.tau` (the motion subspaces and inertias already in `b`). `qd` and `qdd` default to
/// zero; `gravity` false leaves gravity out (the velocity product).
pub(super) fn rnea(
    model: &Model,
    b: &mut Buffers,
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    gravity: bool,
    fext: Option<&[WrenchRow]>,
) {
    let n = model.num_frames();
    let g = if gravity {
        model.gravity
    } else {
        nalgebra::Vector3::zeros()
    };
    b.v[0] = Twist::ZERO;
    b.a[0] = Twist {
        w: nalgebra::Vector3::zeros(),
        v: -g,
    };
    for i in 1..n {
        let p = model.parent[i];
        let (vp, ap) = (b.v[p], b.a[p]);
        let (v, a) = match b.qref[i] {
            None => (vp, ap),
            Some((k, scale)) => {
                let s = &b.s[i];
                let qdj = qd.map_or(0.0, |qd| qd[k] * scale);
                let qddj = qdd.map_or(0.0, |qdd| qdd[k] * scale);
                let vj = s.scaled(qdj);
                let v = vp.plus(&vj);
                let a = ap.plus_scaled(s, qddj).plus(&v.cross_motion(&vj));
                (v, a)
            }
        };
        b.v[i] = v;
        b.a[i] = a;
        let inert = &b.inert[i];
        let mut f = if model.inertia[i].massive {
            inert.apply(&a).plus(&v.cross_force(&inert.apply(&v)))
        } else {
            Wrench::ZERO
        };
        if let Some(fext) = fext {
            let e = Wrench::from_row(&fext[i - 1]);
            f.n -= e.n;
            f.f -= e.f;
        }
        b.f[i] = f;
    }
    b.tau.fill(0.0);
    for i in (1..n).rev() {
        let f = b.f[i];
        if let Some((k, scale)) = b.qref[i] {
            b.tau[k] += scale * b.s[i].dot(&f);
        }
        let p = model.parent[i];
        b.f[p] = b.f[p].plus(&f);
    }
}
