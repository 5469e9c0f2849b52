//! The composite rigid body algorithm in base coordinates, and the Cholesky solve of forward
//! dynamics for models with mimic joints.
//!
//! Composite inertias `Ic_i = I_i + sum_children Ic_c` (base coordinates: plain sums). For
//! each moving joint `i`, `F = Ic_i S_i`; then `M[k_j, k_i] = S_j^T F` for `j = i` and every
//! moving ancestor `j` of `i` (in base coordinates `F` needs no transport up the tree).

use super::Buffers;
use crate::Model;

/// Fills `b.mass` (both triangles); turns `b.inert` into composite inertias.
pub(super) fn crba(model: &Model, b: &mut Buffers) {
    let n = model.num_frames();
    for i in (1..n).rev() {
        let p = model.parent[i];
        if p != 0 {
            let c = b.inert[i];
            b.inert[p].add(&c);
        }
    }
    b.mass.fill(0.0);
    let nq = model.nq();
    let m = b.mass.as_mut_slice();
    for i in (1..n).rev() {
        let Some((ki, si)) = b.qref[i] else { continue };
        let s = b.s[i].scaled(si);
        let f = b.inert[i].apply(&s);
        m[ki * nq + ki] += s.dot(&f);
        let mut j = model.parent[i];
        while j != 0 {
            if let Some((kj, sj)) = b.qref[j] {
                let val = sj * b.s[j].dot(&f);
                m[ki * nq + kj] += val;
                m[kj * nq + ki] += val;
            }
            j = model.parent[j];
        }
    }
}

/// Solves `M qdd = tau - b.tau` into `b.qdd` by Cholesky (`b.mass` from [`crba`], `b.tau` the
/// bias torques from the RNEA). `Some(k)` when pivot `k` is not positive (a singular matrix).
pub(super) fn solve(b: &mut Buffers, tau: &[f64]) -> Option<usize> {
    let nq = tau.len();
    b.chol.copy_from(&b.mass);
    let scale = (0..nq).map(|k| b.mass[(k, k)].abs()).fold(0.0, f64::max);
    let l = b.chol.as_mut_slice();
    // Column-major lower triangle: L[(r, c)] = l[c * nq + r].
    for c in 0..nq {
        let mut d = l[c * nq + c];
        for k in 0..c {
            d -= l[k * nq + c] * l[k * nq + c];
        }
        if d.is_nan() || d <= 1e-14 * scale {
            return Some(c);
        }
        let d = d.sqrt();
        l[c * nq + c] = d;
        for r in c + 1..nq {
            let mut v = l[c * nq + r];
            for k in 0..c {
                v -= l[k * nq + r] * l[k * nq + c];
            }
            l[c * nq + r] = v / d;
        }
    }
    for ((r, t), bias) in b.rhs.iter_mut().zip(tau).zip(&b.tau) {
        *r = t - bias;
    }
    // L y = rhs, then L^T x = y.
    for r in 0..nq {
        let mut v = b.rhs[r];
        for k in 0..r {
            v -= l[k * nq + r] * b.rhs[k];
        }
        b.rhs[r] = v / l[r * nq + r];
    }
    for r in (0..nq).rev() {
        let mut v = b.rhs[r];
        for k in r + 1..nq {
            v -= l[r * nq + k] * b.rhs[k];
        }
        b.rhs[r] = v / l[r * nq + r];
    }
    b.qdd.copy_from_slice(&b.rhs);
    None
}
