//! The articulated body algorithm in base coordinates (models without mimic joints).
//!
//! - forward: `v_i`, the bias acceleration `c_i = v_i x_m (S_i qd_i)`, `IA_i = I_i` and
//!   `pA_i = v_i x_f (I_i v_i) - fext_i`;
//! - backward: `U_i = IA_i S_i`, `D_i = S_i^T U_i`, `u_i = tau_i - S_i^T pA_i`, and the parent
//!   receives `IA_i - U_i U_i^T / D_i` and `pA_i + Ia_i c_i + U_i u_i / D_i` (base
//!   coordinates: plain sums);
//! - forward: `a_i = a_p + c_i`, `qdd_i = (u_i - U_i^T a_i) / D_i`, `a_i += S_i qdd_i`, from
//!   `a_0 = [0; -g]`.

use super::spatial::{Twist, Wrench};
use super::{Buffers, WrenchRow};
use crate::Model;
use nalgebra::{Matrix6, Vector3, Vector6};

/// Fills `b.qdd`; `Some(frame)` when the articulated inertia of `frame`'s joint is not
/// positive (a singular mass matrix).
pub(super) fn aba(
    model: &Model,
    b: &mut Buffers,
    qd: Option<&[f64]>,
    tau: &[f64],
    fext: Option<&[WrenchRow]>,
) -> Option<usize> {
    let n = model.num_frames();
    b.v[0] = Twist::ZERO;
    for i in 1..n {
        let p = model.parent[i];
        let vp = b.v[p];
        let (v, c) = match (b.qref[i], qd) {
            (Some((k, scale)), Some(qd)) => {
                let vj = b.s[i].scaled(qd[k] * scale);
                let v = vp.plus(&vj);
                (v, v.cross_motion(&vj))
            }
            _ => (vp, Twist::ZERO),
        };
        b.v[i] = v;
        b.c[i] = c;
        let inert = &b.inert[i];
        let mut pa = if model.inertia[i].massive {
            v.cross_force(&inert.apply(&v))
        } else {
            Wrench::ZERO
        };
        if let Some(fext) = fext {
            let e = Wrench::from_row(&fext[i - 1]);
            pa.n -= e.n;
            pa.f -= e.f;
        }
        b.pa[i] = pa.to_vector();
        b.ia[i] = if model.inertia[i].massive {
            inert.to_matrix()
        } else {
            Matrix6::zeros()
        };
    }
    for i in (1..n).rev() {
        let p = model.parent[i];
        match b.qref[i] {
            // A fixed frame with nothing of mass below it and no wrench passes nothing on.
            None if !b.sub_massive[i] && fext.is_none() => {}
            None => {
                let (ia, pa) = (b.ia[i], b.pa[i]);
                b.ia[p] += ia;
                b.pa[p] += pa;
            }
            Some((k, _)) => {
                let s = b.s[i].to_vector();
                let ia = b.ia[i];
                let u = ia * s;
                let d = s.dot(&u);
                let scale = (0..6).map(|r| ia[(r, r)].abs()).fold(0.0, f64::max);
                if d.is_nan() || d <= 1e-14 * scale {
                    return Some(i);
                }
                let dinv = 1.0 / d;
                let uu = tau[k] - s.dot(&b.pa[i]);
                b.u[i] = u;
                b.dinv[i] = dinv;
                b.uu[i] = uu;
                // Ia = IA - U U^T / D; the parent gets Ia and pA + Ia c + U u / D, that is
                // pA + IA c + U (u - U^T c) / D.
                let mut pa = b.pa[i];
                let mut k = uu * dinv;
                if qd.is_some() {
                    let c = b.c[i].to_vector();
                    pa += ia * c;
                    k -= u.dot(&c) * dinv;
                }
                b.pa[p] += pa + u * k;
                let (src, dst) = (ia.as_slice(), b.ia[p].as_mut_slice());
                for col in 0..6 {
                    let uc = u[col] * dinv;
                    for row in 0..6 {
                        dst[col * 6 + row] += src[col * 6 + row] - u[row] * uc;
                    }
                }
            }
        }
    }
    b.a[0] = Twist {
        w: Vector3::zeros(),
        v: -model.gravity,
    };
    for i in 1..n {
        let p = model.parent[i];
        let a = b.a[p].plus(&b.c[i]);
        b.a[i] = match b.qref[i] {
            None => a,
            Some((k, _)) => {
                let av: Vector6<f64> = a.to_vector();
                let qdd = (b.uu[i] - b.u[i].dot(&av)) * b.dinv[i];
                b.qdd[k] = qdd;
                a.plus_scaled(&b.s[i], qdd)
            }
        };
    }
    None
}
