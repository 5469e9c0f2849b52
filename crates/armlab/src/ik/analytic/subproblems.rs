//! The geometric subproblems the closed form is made of (after Paden-Kahan and IK-Geo, Elias and
//! Wen 2022), written for fixed-size vectors so that nothing allocates.
//!
//! Every rotation is `R(k, theta)`, right-handed about the unit axis `k` (Rodrigues):
//! `R x = cos(theta) x + sin(theta) (k x x) + (1 - cos(theta)) (k . x) k`.

use nalgebra::{Matrix3, Vector3};

/// `R(k, theta) x`, from `sin(theta)` and `cos(theta)`.
#[inline(always)]
pub(crate) fn rotate(k: &Vector3<f64>, s: f64, c: f64, x: &Vector3<f64>) -> Vector3<f64> {
    x * c + k.cross(x) * s + k * ((1.0 - c) * k.dot(x))
}

/// The matrix `R(k, theta)`, from `sin(theta)` and `cos(theta)`.
#[inline(always)]
pub(crate) fn rot(k: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let v = 1.0 - c;
    let (x, y, z) = (k.x, k.y, k.z);
    Matrix3::new(
        c + x * x * v,
        x * y * v - z * s,
        x * z * v + y * s,
        x * y * v + z * s,
        c + y * y * v,
        y * z * v - x * s,
        x * z * v - y * s,
        y * z * v + x * s,
        c + z * z * v,
    )
}

/// Subproblem 1: the angle `theta` about the unit axis `k` that turns `p` onto `q`, in
/// `(-pi, pi]`. Only the parts of `p` and `q` perpendicular to `k` matter; when they have the
/// same length the answer is exact, otherwise it is the least-squares angle.
#[inline(always)]
pub(crate) fn sp1(k: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let s = k.dot(&p.cross(q));
    let c = p.dot(q) - k.dot(p) * k.dot(q);
    s.atan2(c)
}

/// [`sp1`] with the sine and cosine of the angle (no further trigonometry). When the
/// perpendicular parts vanish the angle is 0.
#[inline(always)]
pub(crate) fn sp1_sc(k: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> (f64, f64, f64) {
    let s = k.dot(&p.cross(q));
    let c = p.dot(q) - k.dot(p) * k.dot(q);
    let r = (s * s + c * c).sqrt();
    if r > 0.0 {
        (s.atan2(c), s / r, c / r)
    } else {
        (0.0, 0.0, 1.0)
    }
}

/// The roots of `a cos(theta) + b sin(theta) = e`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Roots {
    /// No real root.
    None,
    /// A double root (the two branches merge: a singularity at the boundary).
    One(f64),
    /// Two distinct roots: `phi + alpha` then `phi - alpha`.
    Two(f64, f64),
    /// `a = b = 0 = e`: every angle is a root (a continuum).
    Any,
}

/// Solves `a cos(theta) + b sin(theta) = e`. With `amp = hypot(a, b)`: `amp <= amp_tol` is the
/// degenerate case (`Any` when `|e| <= amp_tol`, else `None`); `|e| / amp` above `1 + merge_tol`
/// has no root; within `merge_tol` of 1 the two roots merge into one (`One`).
#[inline(always)]
pub(crate) fn trig_roots(a: f64, b: f64, e: f64, amp_tol: f64, merge_tol: f64) -> Roots {
    let amp = (a * a + b * b).sqrt();
    if amp <= amp_tol {
        return if e.abs() <= amp_tol {
            Roots::Any
        } else {
            Roots::None
        };
    }
    let ratio = e / amp;
    let phi = b.atan2(a);
    if ratio.abs() > 1.0 + merge_tol {
        Roots::None
    } else if ratio.abs() >= 1.0 - merge_tol {
        Roots::One(if ratio > 0.0 {
            phi
        } else {
            phi + std::f64::consts::PI
        })
    } else {
        let alpha = ratio.acos();
        Roots::Two(phi + alpha, phi - alpha)
    }
}

/// Subproblem 4: `h . R(k, theta) p = d` as `a cos + b sin = e` (returns `(a, b, e)`).
/// `R(k, theta) p = (k.p) k + cos (p - (k.p) k) + sin (k x p)`.
#[inline(always)]
pub(crate) fn sp4_coefficients(
    h: &Vector3<f64>,
    k: &Vector3<f64>,
    p: &Vector3<f64>,
    d: f64,
) -> (f64, f64, f64) {
    let c0 = h.dot(k) * k.dot(p);
    (h.dot(p) - c0, h.dot(&k.cross(p)), d - c0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z).normalize()
    }

    #[test]
    fn rodrigues_matches_nalgebra() {
        let k = unit(0.3, -0.5, 0.8);
        let t = 1.234f64;
        let r = rot(&k, t.sin(), t.cos());
        let n = Rotation3::from_axis_angle(&Unit::new_normalize(k), t);
        assert!((r - n.matrix()).norm() < 1e-15);
        let x = Vector3::new(0.2, 0.7, -1.1);
        assert!((rotate(&k, t.sin(), t.cos(), &x) - n * x).norm() < 1e-15);
    }

    #[test]
    fn sp1_recovers_the_angle() {
        let k = unit(1.0, 2.0, -0.5);
        let p = Vector3::new(0.4, -0.3, 0.9);
        for t in [-3.0, -1.0, 0.0, 0.5, 2.9] {
            let q = rotate(&k, f64::sin(t), f64::cos(t), &p);
            assert!((sp1(&k, &p, &q) - t).abs() < 1e-13, "{t}");
        }
    }

    #[test]
    fn sp4_roots_satisfy_the_equation() {
        let (h, k, p) = (
            unit(0.1, 0.9, 0.2),
            unit(0.0, 0.3, 1.0),
            Vector3::new(1.0, 0.5, -0.2),
        );
        // Pick d from a known angle, so that root is among the answers.
        let t0 = 0.77f64;
        let d = h.dot(&rotate(&k, t0.sin(), t0.cos(), &p));
        let (a, b, e) = sp4_coefficients(&h, &k, &p, d);
        let Roots::Two(r1, r2) = trig_roots(a, b, e, 1e-12, 1e-12) else {
            panic!("two roots expected")
        };
        for r in [r1, r2] {
            assert!((h.dot(&rotate(&k, r.sin(), r.cos(), &p)) - d).abs() < 1e-14);
        }
        assert!([r1, r2]
            .iter()
            .any(|r| crate::spatial::angdiff(*r, t0).abs() < 1e-12));
    }

    #[test]
    fn trig_roots_degenerate_cases() {
        // cos(theta) = 1: one double root at 0; cos = -1: at pi; cos = 2: none.
        assert_eq!(trig_roots(1.0, 0.0, 1.0, 1e-12, 1e-12), Roots::One(0.0));
        assert_eq!(
            trig_roots(1.0, 0.0, -1.0, 1e-12, 1e-12),
            Roots::One(std::f64::consts::PI)
        );
        assert_eq!(trig_roots(1.0, 0.0, 2.0, 1e-12, 1e-12), Roots::None);
        assert_eq!(trig_roots(0.0, 0.0, 0.0, 1e-12, 1e-12), Roots::Any);
        assert_eq!(trig_roots(0.0, 0.0, 0.5, 1e-12, 1e-12), Roots::None);
    }
}
