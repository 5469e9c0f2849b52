//! The geometric subproblems the closed form is made of (after Paden-Kahan and IK-Geo, Elias and
//! Wen 2022), written for fixed-size vectors so that nothing allocates.
//!
//! Every rotation is `R(k, theta)`, right-handed about the unit axis `k` (Rodrigues):
//! `R x = cos(theta) x + sin(theta) (k x x) + (1 - cos(theta)) (k . x) k`.

use super::atan::atan2;
use nalgebra::{Matrix3, Vector3};

/// `R(k, theta) x`, from `sin(theta)` and `cos(theta)`.
#[inline(always)]
pub(crate) fn rotate(k: &Vector3<f64>, s: f64, c: f64, x: &Vector3<f64>) -> Vector3<f64> {
    x * c + k.cross(x) * s + k * ((1.0 - c) * k.dot(x))
}

/// The matrix `R(k, theta)`, from `sin(theta)` and `cos(theta)`.
#[cfg(test)]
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

/// An angle with its sine and cosine, carried together so that no step recomputes them: every
/// solution's forward-kinematics check uses exactly these `(s, c)`, which agree with
/// `sin(q)`, `cos(q)` to a few units in the last place (each comes from the same geometry as
/// `q`: `q = atan2(s, c)` or an exact angle-sum identity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Angle {
    /// The angle, radians.
    pub(crate) q: f64,
    /// `sin(q)`.
    pub(crate) s: f64,
    /// `cos(q)`.
    pub(crate) c: f64,
}

impl Angle {
    /// The angle `q`, with `sin_cos` (only for a continuum's representative).
    pub(crate) fn of(q: f64) -> Angle {
        let (s, c) = q.sin_cos();
        Angle { q, s, c }
    }

    /// [`Angle::of`] kept out of line, for the singular branches of a solve: the compiler
    /// otherwise hoists the (pure) `sin_cos` out of the loops and pays for it on every solve.
    #[cold]
    #[inline(never)]
    pub(crate) fn of_singular(q: f64) -> Angle {
        Angle::of(q)
    }

    /// `-q`.
    #[inline(always)]
    pub(crate) fn neg(self) -> Angle {
        Angle {
            q: -self.q,
            s: -self.s,
            c: self.c,
        }
    }

    /// `q + pi`.
    #[inline(always)]
    pub(crate) fn plus_pi(self) -> Angle {
        Angle {
            q: self.q + std::f64::consts::PI,
            s: -self.s,
            c: -self.c,
        }
    }

    /// `sign * q` for `sign = +-1` (the sine follows the sign, the cosine stays).
    #[inline(always)]
    pub(crate) fn times_sign(self, sign: f64) -> Angle {
        Angle {
            q: sign * self.q,
            s: sign * self.s,
            c: self.c,
        }
    }

    /// `self - other` (angle difference identities, no trigonometry).
    #[inline(always)]
    pub(crate) fn minus(self, o: Angle) -> Angle {
        Angle {
            q: self.q - o.q,
            s: self.s * o.c - self.c * o.s,
            c: self.c * o.c + self.s * o.s,
        }
    }

    /// The angle of the direction `(c, s)` (any length): `atan2(s, c)` and the normalised
    /// pair; 0 when both vanish.
    #[inline(always)]
    pub(crate) fn from_sc(s: f64, c: f64) -> Angle {
        let r = (s * s + c * c).sqrt();
        if r > 0.0 {
            Angle {
                q: atan2(s, c),
                s: s * (1.0 / r),
                c: c * (1.0 / r),
            }
        } else {
            Angle {
                q: 0.0,
                s: 0.0,
                c: 1.0,
            }
        }
    }
}

/// An axis with the products `k k^T` its rotation matrices need, computed once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    k: Vector3<f64>,
    /// `xx, yy, zz, xy, xz, yz`.
    kk: [f64; 6],
}

impl Axis {
    pub(crate) fn new(k: Vector3<f64>) -> Axis {
        Axis {
            k,
            kk: [
                k.x * k.x,
                k.y * k.y,
                k.z * k.z,
                k.x * k.y,
                k.x * k.z,
                k.y * k.z,
            ],
        }
    }

    /// The matrix `R(k, theta) = c I + s [k]x + (1 - c) k k^T`.
    #[inline(always)]
    pub(crate) fn rot(&self, s: f64, c: f64) -> Matrix3<f64> {
        let v = 1.0 - c;
        let [xx, yy, zz, xy, xz, yz] = self.kk;
        let (xs, ys, zs) = (self.k.x * s, self.k.y * s, self.k.z * s);
        let (xyv, xzv, yzv) = (xy * v, xz * v, yz * v);
        Matrix3::new(
            c + xx * v,
            xyv - zs,
            xzv + ys,
            xyv + zs,
            c + yy * v,
            yzv - xs,
            xzv - ys,
            yzv + xs,
            c + zz * v,
        )
    }
}

/// Subproblem 1: the angle `theta` about the unit axis `k` that turns `p` onto `q`, in
/// `(-pi, pi]`, with its sine and cosine. Only the parts of `p` and `q` perpendicular to `k`
/// matter; when they have the same length the answer is exact, otherwise it is the
/// least-squares angle. When the perpendicular parts vanish the angle is 0.
#[inline(always)]
pub(crate) fn sp1(k: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> Angle {
    let s = k.dot(&p.cross(q));
    let c = p.dot(q) - k.dot(p) * k.dot(q);
    Angle::from_sc(s, c)
}

/// The roots of `a cos(theta) + b sin(theta) = e`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Roots {
    /// No real root.
    None,
    /// A double root (the two branches merge: a singularity at the boundary).
    One(Angle),
    /// Two distinct roots: `phi + alpha` then `phi - alpha`.
    Two(Angle, Angle),
    /// `a = b = 0 = e`: every angle is a root (a continuum).
    Any,
}

impl Roots {
    /// The isolated roots, as an array and a count: none for `None` and for `Any` (a
    /// continuum, which the caller treats on its own), the double root once.
    #[inline(always)]
    pub(crate) fn isolated(self) -> ([Angle; 2], usize) {
        match self {
            Roots::None | Roots::Any => {
                let zero = Angle {
                    q: 0.0,
                    s: 0.0,
                    c: 1.0,
                };
                ([zero; 2], 0)
            }
            Roots::One(x) => ([x, x], 1),
            Roots::Two(x, y) => ([x, y], 2),
        }
    }
}

/// The left side of `a cos(theta) + b sin(theta) = e` as `amp cos(theta - phi)`, with
/// `amp = hypot(a, b)` and `phi = atan2(b, a)`: built once when `a` and `b` are constants of
/// the chain, solved for each `e`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Harmonic {
    amp: f64,
    phi: Angle,
}

impl Harmonic {
    #[inline(always)]
    pub(crate) fn new(a: f64, b: f64) -> Harmonic {
        let amp = (a * a + b * b).sqrt();
        let phi = if amp > 0.0 {
            Angle {
                q: atan2(b, a),
                s: b / amp,
                c: a / amp,
            }
        } else {
            Angle {
                q: 0.0,
                s: 0.0,
                c: 1.0,
            }
        };
        Harmonic { amp, phi }
    }

    /// `hypot(a, b)`, the largest value of the left side.
    pub(crate) fn amplitude(&self) -> f64 {
        self.amp
    }

    /// The roots for `e`. `amp <= amp_tol` is the degenerate case (`Any` when
    /// `|e| <= amp_tol`, else `None`); `|e| / amp` above `1 + merge_tol` has no root; within
    /// `merge_tol` of 1 the two roots merge into one (`One`). Otherwise `alpha = acos(e / amp)`
    /// and the roots are `phi +- alpha`, their sines and cosines by the angle-sum identities
    /// with `sin(alpha) = sqrt((1 - r)(1 + r))`, `r = e / amp`.
    #[inline(always)]
    pub(crate) fn roots(&self, e: f64, amp_tol: f64, merge_tol: f64) -> Roots {
        if self.amp <= amp_tol {
            return if e.abs() <= amp_tol {
                Roots::Any
            } else {
                Roots::None
            };
        }
        let r = e / self.amp;
        let phi = self.phi;
        if r.abs() > 1.0 + merge_tol {
            Roots::None
        } else if r.abs() >= 1.0 - merge_tol {
            Roots::One(if r > 0.0 { phi } else { phi.plus_pi() })
        } else {
            let (sa, ca) = (((1.0 - r) * (1.0 + r)).sqrt(), r);
            // acos(r), from the sine and cosine in hand.
            let alpha = atan2(sa, ca);
            let (sc, cs, cc, ss) = (phi.s * ca, phi.c * sa, phi.c * ca, phi.s * sa);
            Roots::Two(
                Angle {
                    q: phi.q + alpha,
                    s: sc + cs,
                    c: cc - ss,
                },
                Angle {
                    q: phi.q - alpha,
                    s: sc - cs,
                    c: cc + ss,
                },
            )
        }
    }
}

impl Harmonic {
    /// [`roots`](Self::roots), and within `margin` beyond the boundary (`1 < |e / amp| <=
    /// 1 + margin`) the boundary's double root: starts for a solve on a nominal geometry that
    /// is then corrected to the true chain, whose equation differs from this one by about the
    /// chain's deviation (its roots may exist where these just do not).
    #[inline(always)]
    pub(crate) fn starts(&self, e: f64, amp_tol: f64, merge_tol: f64, margin: f64) -> Roots {
        if self.amp > amp_tol && e.abs() > self.amp && e.abs() <= self.amp * (1.0 + margin) {
            return self.roots(self.amp.copysign(e), amp_tol, merge_tol);
        }
        self.roots(e, amp_tol, merge_tol)
    }
}

/// Solves `a cos(theta) + b sin(theta) = e` (see [`Harmonic::roots`]).
#[cfg(test)]
pub(crate) fn trig_roots(a: f64, b: f64, e: f64, amp_tol: f64, merge_tol: f64) -> Roots {
    Harmonic::new(a, b).roots(e, amp_tol, merge_tol)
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
    fn axis_rot_is_rot() {
        let k = unit(-0.6, 0.2, 0.77);
        for t in [-2.0f64, 0.1, 1.3, 3.1] {
            let (s, c) = t.sin_cos();
            assert!((Axis::new(k).rot(s, c) - rot(&k, s, c)).norm() < 1e-15);
        }
    }

    #[test]
    fn sp1_recovers_the_angle() {
        let k = unit(1.0, 2.0, -0.5);
        let p = Vector3::new(0.4, -0.3, 0.9);
        for t in [-3.0, -1.0, 0.0, 0.5, 2.9] {
            let q = rotate(&k, f64::sin(t), f64::cos(t), &p);
            let a = sp1(&k, &p, &q);
            assert!((a.q - t).abs() < 1e-13, "{t}");
            assert!((a.s - t.sin()).abs() < 1e-15 && (a.c - t.cos()).abs() < 1e-15);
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
            assert!((h.dot(&rotate(&k, r.q.sin(), r.q.cos(), &p)) - d).abs() < 1e-14);
            // The carried sine and cosine are those of the angle.
            assert!((r.s - r.q.sin()).abs() < 1e-15 && (r.c - r.q.cos()).abs() < 1e-15);
        }
        assert!([r1, r2]
            .iter()
            .any(|r| crate::spatial::angdiff(r.q, t0).abs() < 1e-12));
    }

    #[test]
    fn trig_roots_degenerate_cases() {
        // cos(theta) = 1: one double root at 0; cos = -1: at pi; cos = 2: none.
        let Roots::One(z) = trig_roots(1.0, 0.0, 1.0, 1e-12, 1e-12) else {
            panic!()
        };
        assert_eq!((z.q, z.s, z.c), (0.0, 0.0, 1.0));
        let Roots::One(p) = trig_roots(1.0, 0.0, -1.0, 1e-12, 1e-12) else {
            panic!()
        };
        assert_eq!((p.q, p.s, p.c), (std::f64::consts::PI, 0.0, -1.0));
        assert_eq!(trig_roots(1.0, 0.0, 2.0, 1e-12, 1e-12), Roots::None);
        assert_eq!(trig_roots(0.0, 0.0, 0.0, 1e-12, 1e-12), Roots::Any);
        assert_eq!(trig_roots(0.0, 0.0, 0.5, 1e-12, 1e-12), Roots::None);
    }

    #[test]
    fn carried_sines_and_cosines_match_the_angles() {
        // Over a grid of directions and equations, (s, c) equal sin q, cos q to 1e-15, or to
        // 4 units in the last place of q where |q| > 1.1 (sin q and cos q carry q's own
        // rounding: a root phi - alpha near -6 rad is within 2^-50 of the true angle).
        let close = |a: Angle| {
            let tol = 1e-15f64.max(4.0 * f64::EPSILON * a.q.abs());
            (a.s - a.q.sin()).abs() < tol && (a.c - a.q.cos()).abs() < tol
        };
        for i in 0..200 {
            let t = -3.1 + 0.031 * i as f64;
            let (s, c) = t.sin_cos();
            let a = Angle::from_sc(2.5 * s, 2.5 * c);
            assert!((a.q - t).abs() < 1e-15 && close(a), "{t}");
            assert!(close(a.neg()) && close(a.plus_pi()));
            assert!(close(a.minus(Angle::of(0.7))));
            for e in [-0.999_999, -0.5, 0.0, 0.3, 0.999_999] {
                match trig_roots(1.7 * c, 1.7 * s, 1.7 * e, 1e-12, 1e-12) {
                    Roots::Two(x, y) => assert!(close(x) && close(y), "{t} {e}"),
                    r => panic!("{r:?}"),
                }
            }
        }
    }
}
