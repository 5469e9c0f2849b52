//! Centre of mass and its Jacobian.
//!
//! `c = sum_i h_i / m` with `h_i = m_i c_i` (base frame). Column `k` of the Jacobian collects
//! the joints of entry `k`: a joint with motion subspace `S = [w; v]` moves its subtree's
//! first moment at `v m_sub + w x h_sub`, so the column is `(v m_sub + w x h_sub) / m`.

use super::Buffers;
use crate::Model;
use nalgebra::Vector3;

/// The centre of mass, and its Jacobian into `b.com_jac`; `None` when the total mass is zero.
pub(super) fn com(model: &Model, b: &mut Buffers) -> Option<Vector3<f64>> {
    let n = model.num_frames();
    for i in 0..n {
        b.msub[i] = b.inert[i].m;
        b.hsub[i] = b.inert[i].h;
    }
    for i in (1..n).rev() {
        let p = model.parent[i];
        let (m, h) = (b.msub[i], b.hsub[i]);
        b.msub[p] += m;
        b.hsub[p] += h;
    }
    let total = b.msub[0];
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let inv = 1.0 / total;
    b.com_jac.fill(0.0);
    for i in 1..n {
        if let Some((k, scale)) = b.qref[i] {
            let s = &b.s[i];
            let col = (s.v * b.msub[i] + s.w.cross(&b.hsub[i])) * (scale * inv);
            let mut jk = b.com_jac.column_mut(k);
            jk += col;
        }
    }
    Some(b.hsub[0] * inv)
}
