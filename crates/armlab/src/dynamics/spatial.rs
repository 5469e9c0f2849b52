//! Spatial vectors and inertias in base-frame coordinates about the base origin.
//!
//! A motion (twist) is `[w; v]`: angular velocity and the velocity of the body point that is
//! momentarily at the base origin. A force (wrench) is `[n; f]`: moment about the base origin
//! and force. The power of a force on a motion is `w . n + v . f`.

use crate::spatial::Pose;
use crate::tree::RigidBody;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion `[w; v]` (base frame, about the base origin).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Twist {
    pub(crate) w: Vector3<f64>,
    pub(crate) v: Vector3<f64>,
}

/// A spatial force `[n; f]` (base frame, moment about the base origin).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Wrench {
    pub(crate) n: Vector3<f64>,
    pub(crate) f: Vector3<f64>,
}

impl Twist {
    pub(crate) const ZERO: Twist = Twist {
        w: Vector3::new(0.0, 0.0, 0.0),
        v: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self * s`.
    #[inline(always)]
    pub(crate) fn scaled(&self, s: f64) -> Twist {
        Twist {
            w: self.w * s,
            v: self.v * s,
        }
    }

    /// `self + o`.
    #[inline(always)]
    pub(crate) fn plus(&self, o: &Twist) -> Twist {
        Twist {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }

    /// `self + o * s`.
    #[inline(always)]
    pub(crate) fn plus_scaled(&self, o: &Twist, s: f64) -> Twist {
        Twist {
            w: self.w + o.w * s,
            v: self.v + o.v * s,
        }
    }

    /// The motion cross product `self x_m o = [w x o.w; w x o.v + v x o.w]`.
    #[inline(always)]
    pub(crate) fn cross_motion(&self, o: &Twist) -> Twist {
        Twist {
            w: self.w.cross(&o.w),
            v: self.w.cross(&o.v) + self.v.cross(&o.w),
        }
    }

    /// The force cross product `self x_f f = [w x f.n + v x f.f; w x f.f]`.
    #[inline(always)]
    pub(crate) fn cross_force(&self, f: &Wrench) -> Wrench {
        Wrench {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The power `w . n + v . f` of `f` on this motion.
    #[inline(always)]
    pub(crate) fn dot(&self, f: &Wrench) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    /// As a 6-vector `[w; v]`.
    #[inline(always)]
    pub(crate) fn to_vector(self) -> Vector6<f64> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }
}

impl Wrench {
    pub(crate) const ZERO: Wrench = Wrench {
        n: Vector3::new(0.0, 0.0, 0.0),
        f: Vector3::new(0.0, 0.0, 0.0),
    };

    /// From a row `[Tx Ty Tz Fx Fy Fz]`.
    #[inline(always)]
    pub(crate) fn from_row(r: &[f64; 6]) -> Wrench {
        Wrench {
            n: Vector3::new(r[0], r[1], r[2]),
            f: Vector3::new(r[3], r[4], r[5]),
        }
    }

    /// As a 6-vector `[n; f]`.
    #[inline(always)]
    pub(crate) fn to_vector(self) -> Vector6<f64> {
        Vector6::new(self.n.x, self.n.y, self.n.z, self.f.x, self.f.y, self.f.z)
    }

    /// `self + o`.
    #[inline(always)]
    pub(crate) fn plus(&self, o: &Wrench) -> Wrench {
        Wrench {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
}

/// One body's mass properties in its own frame, as the model stores them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInertia {
    /// Mass (kg).
    pub(crate) m: f64,
    /// Centre of mass in the body frame (m).
    pub(crate) c: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body-frame axes (kg m^2).
    pub(crate) ic: Matrix3<f64>,
    /// Whether the body has any mass or inertia (a massless body is skipped).
    pub(crate) massive: bool,
}

impl Default for BodyInertia {
    fn default() -> Self {
        BodyInertia {
            m: 0.0,
            c: Vector3::zeros(),
            ic: Matrix3::zeros(),
            massive: false,
        }
    }
}

impl BodyInertia {
    /// The mass properties of a body (its inertia is stored about the body origin; this keeps
    /// it about the centre of mass).
    pub(crate) fn of(b: &RigidBody) -> Self {
        let [xx, yy, zz, yz, xz, xy] = b.inertia_about_com();
        let ic = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        BodyInertia {
            m: b.mass(),
            c: b.center_of_mass(),
            ic,
            massive: b.mass() != 0.0 || b.inertia().iter().any(|v| *v != 0.0),
        }
    }

    /// The inertia in base coordinates about the base origin, for a body at pose `x`:
    /// `h = m c_w` with `c_w = p + R c`, `I_O = R I_c R^T + m (|c_w|^2 1 - c_w c_w^T)`.
    #[inline(always)]
    pub(crate) fn world(&self, x: &Pose) -> WorldInertia {
        let r = x.rotation.matrix();
        let cw = x.translation.vector + r * self.c;
        let m = self.m;
        let h = cw * m;
        let mut i = r * self.ic * r.transpose() - h * cw.transpose();
        let sq = m * cw.norm_squared();
        for k in 0..3 {
            i[(k, k)] += sq;
        }
        WorldInertia { m, h, i }
    }
}

/// A spatial inertia in base coordinates about the base origin: mass `m`, first moment
/// `h = m c` (`c` the centre of mass) and rotational inertia `i` about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WorldInertia {
    pub(crate) m: f64,
    pub(crate) h: Vector3<f64>,
    pub(crate) i: Matrix3<f64>,
}

impl Default for WorldInertia {
    fn default() -> Self {
        WorldInertia {
            m: 0.0,
            h: Vector3::zeros(),
            i: Matrix3::zeros(),
        }
    }
}

impl WorldInertia {
    /// The momentum of a motion: `[I w + h x v; m v - h x w]`.
    #[inline(always)]
    pub(crate) fn apply(&self, t: &Twist) -> Wrench {
        Wrench {
            n: self.i * t.w + self.h.cross(&t.v),
            f: t.v * self.m - self.h.cross(&t.w),
        }
    }

    /// `self += o`.
    #[inline(always)]
    pub(crate) fn add(&mut self, o: &WorldInertia) {
        self.m += o.m;
        self.h += o.h;
        self.i += o.i;
    }

    /// The 6 x 6 matrix `[[I, [h]x], [[h]x^T, m 1]]` acting on `[w; v]`.
    #[inline(always)]
    pub(crate) fn to_matrix(self) -> Matrix6<f64> {
        let hx = self.h.cross_matrix();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.i);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        for k in 3..6 {
            out[(k, k)] = self.m;
        }
        out
    }
}
