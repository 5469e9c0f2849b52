//! Collision shapes (the toolbox's `collisionBox`, `collisionSphere`, `collisionCylinder`,
//! `collisionCapsule`, `collisionMesh`) and their compiled form.
//!
//! Every shape is convex and lives in its own frame: a box, sphere and convex mesh as given, a
//! cylinder and a capsule **along z, centred on the origin** (the toolbox's convention; parry's
//! cylinder runs along y, so the compiled shape carries the fixed turn `Rx(pi/2)` that maps
//! parry's y onto z). A mesh is used as the convex hull of its vertices, as the toolbox's
//! `collisionMesh` is.
//!
//! Each compiled shape also carries a **bounding sphere** that contains it (proved per type
//! below and tested on every shipped robot): the conservative fast path tests these spheres
//! first and runs the exact parry query only where they overlap.
//!
//! | shape | sphere centre | sphere radius |
//! |---|---|---|
//! | box `x y z` | origin | `|(x, y, z)| / 2` (the corners) |
//! | sphere `r` | origin | `r` |
//! | cylinder `r, l` | origin | `sqrt(r^2 + (l/2)^2)` (the rim) |
//! | capsule `r, l` | origin | `l/2 + r` (the caps' tips) |
//! | convex hull of points | centre of the points' bounding box | largest distance from it to a hull vertex (the ball is convex and holds every vertex, so it holds their hull) |

use crate::error::{CollisionError, Result};
use armlab::spatial::Pose;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, SharedShape};

/// The largest size of a shape (a side, a radius, a length, a mesh's extent): `1e6` m, as for
/// the kinematics core's [`armlab::tree::MAX_SHAPE_SIZE`].
pub const MAX_SHAPE_SIZE: f64 = armlab::tree::MAX_SHAPE_SIZE;

/// The most points a mesh may give to its convex hull: 1,000,000. Larger meshes are refused as
/// [`CollisionError::BadMesh`] (their hull costs time and memory for no gain in a collision
/// model; decimate them first).
pub const MAX_MESH_POINTS: usize = 1_000_000;

/// A convex collision shape in its own frame (lengths in metres).
#[derive(Debug, Clone, PartialEq)]
pub enum CollisionShape {
    /// `collisionBox(x, y, z)`: side lengths, centred on the origin.
    Box {
        /// Side length along x.
        x: f64,
        /// Side length along y.
        y: f64,
        /// Side length along z.
        z: f64,
    },
    /// `collisionSphere(r)`, centred on the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// `collisionCylinder(r, length)`: along z, centred on the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z (the whole length, not half).
        length: f64,
    },
    /// `collisionCapsule(r, length)`: a segment of `length` along z centred on the origin,
    /// swept by a ball of `radius` (the whole length is `length + 2 radius`).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the segment (may be 0: a sphere).
        length: f64,
    },
    /// `collisionMesh(vertices)`: the convex hull of the points (interior points allowed).
    Mesh {
        /// The points, at least 4 and not all in one plane.
        vertices: Vec<[f64; 3]>,
    },
}

impl CollisionShape {
    /// The shape's type name as the toolbox writes it (`Box`, `Sphere`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            CollisionShape::Box { .. } => "Box",
            CollisionShape::Sphere { .. } => "Sphere",
            CollisionShape::Cylinder { .. } => "Cylinder",
            CollisionShape::Capsule { .. } => "Capsule",
            CollisionShape::Mesh { .. } => "Mesh",
        }
    }

    /// Checks the sizes: every length positive (a capsule's segment may be 0), finite and at
    /// most [`MAX_SHAPE_SIZE`]; a mesh's point count `4..=MAX_MESH_POINTS`, every coordinate
    /// finite and within `MAX_SHAPE_SIZE`. `what` names the shape in the error.
    pub fn validate(&self, what: &str) -> Result<()> {
        let bad = |reason: String| {
            Err(CollisionError::BadShape {
                what: what.to_string(),
                reason,
            })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_SHAPE_SIZE;
        match self {
            CollisionShape::Box { x, y, z } => {
                if !(pos(*x) && pos(*y) && pos(*z)) {
                    return bad(format!(
                        "box sides [{x} {y} {z}] must be positive and at most {MAX_SHAPE_SIZE} m"
                    ));
                }
            }
            CollisionShape::Sphere { radius } => {
                if !pos(*radius) {
                    return bad(format!(
                        "sphere radius {radius} must be positive and at most {MAX_SHAPE_SIZE} m"
                    ));
                }
            }
            CollisionShape::Cylinder { radius, length } => {
                if !(pos(*radius) && pos(*length)) {
                    return bad(format!(
                        "cylinder radius {radius} and length {length} must be positive and at most {MAX_SHAPE_SIZE} m"
                    ));
                }
            }
            CollisionShape::Capsule { radius, length } => {
                let len_ok = length.is_finite() && *length >= 0.0 && *length <= MAX_SHAPE_SIZE;
                if !(pos(*radius) && len_ok) {
                    return bad(format!(
                        "capsule radius {radius} must be positive and length {length} non-negative, both at most {MAX_SHAPE_SIZE} m"
                    ));
                }
            }
            CollisionShape::Mesh { vertices } => {
                if vertices.len() < 4 {
                    return Err(CollisionError::BadMesh {
                        what: what.into(),
                        reason: format!(
                            "{} points cannot enclose a solid (a convex hull needs at least 4 not in one plane)",
                            vertices.len()
                        ),
                    });
                }
                if vertices.len() > MAX_MESH_POINTS {
                    return Err(CollisionError::BadMesh {
                        what: what.into(),
                        reason: format!(
                            "{} points, more than the limit of {MAX_MESH_POINTS}",
                            vertices.len()
                        ),
                    });
                }
                if let Some(v) = vertices
                    .iter()
                    .find(|v| !v.iter().all(|c| c.is_finite() && c.abs() <= MAX_SHAPE_SIZE))
                {
                    return Err(CollisionError::BadMesh {
                        what: what.into(),
                        reason: format!(
                            "point [{} {} {}] is not finite or lies more than {MAX_SHAPE_SIZE} m out",
                            v[0], v[1], v[2]
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// Compiles the shape: parry's shape, the fixed pose of parry's shape in this shape's
    /// frame, and the bounding sphere. Validates first.
    pub(crate) fn compile(&self, what: &str) -> Result<Compiled> {
        self.validate(what)?;
        let id = Pose::identity();
        Ok(match *self {
            CollisionShape::Box { x, y, z } => Compiled {
                shape: SharedShape::new(Cuboid::new(Vector3::new(x, y, z) / 2.0)),
                local: id,
                center: Vector3::zeros(),
                radius: Vector3::new(x, y, z).norm() / 2.0,
                hull: None,
            },
            CollisionShape::Sphere { radius } => Compiled {
                shape: SharedShape::new(Ball::new(radius)),
                local: id,
                center: Vector3::zeros(),
                radius,
                hull: None,
            },
            CollisionShape::Cylinder { radius, length } => Compiled {
                shape: SharedShape::new(Cylinder::new(length / 2.0, radius)),
                local: y_to_z(),
                center: Vector3::zeros(),
                radius: (radius * radius + length * length / 4.0).sqrt(),
                hull: None,
            },
            CollisionShape::Capsule { radius, length } => Compiled {
                shape: SharedShape::new(Capsule::new_z(length / 2.0, radius)),
                local: id,
                center: Vector3::zeros(),
                radius: length / 2.0 + radius,
                hull: None,
            },
            CollisionShape::Mesh { ref vertices } => {
                let pts: Vec<Point3<f64>> = vertices.iter().map(|v| Point3::from(*v)).collect();
                let hull_err = |reason: String| CollisionError::BadMesh {
                    what: what.into(),
                    reason,
                };
                if !spans_a_solid(&pts) {
                    return Err(hull_err(
                        "its points lie in one plane (or on a line): the convex hull encloses no volume"
                            .into(),
                    ));
                }
                let (hv, hi) = parry3d_f64::transformation::try_convex_hull(&pts).map_err(|e| {
                    hull_err(format!(
                        "its points have no solid convex hull ({e:?}): a flat, degenerate or duplicated point set"
                    ))
                })?;
                let (lo, hi_b) = hv.iter().fold(
                    (
                        Vector3::repeat(f64::INFINITY),
                        Vector3::repeat(f64::NEG_INFINITY),
                    ),
                    |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
                );
                let ext = hi_b - lo;
                // A hull must enclose a volume: its thinnest box side at least 1e-9 of its widest.
                let (widest, thinnest) = (ext.max(), ext.min());
                if hv.len() < 4
                    || thinnest.is_nan()
                    || thinnest <= 1e-9 * widest
                    || hull_volume(&hv, &hi) <= 0.0
                {
                    return Err(hull_err(
                        "its points lie in one plane (or on a line): the convex hull encloses no volume"
                            .into(),
                    ));
                }
                let center = (lo + hi_b) / 2.0;
                let radius = hv
                    .iter()
                    .map(|p| (p.coords - center).norm())
                    .fold(0.0f64, f64::max);
                let poly =
                    ConvexPolyhedron::from_convex_mesh(hv.clone(), &hi).ok_or_else(|| {
                        hull_err("parry could not build a convex polyhedron from its hull".into())
                    })?;
                Compiled {
                    shape: SharedShape::new(poly),
                    local: id,
                    center,
                    radius,
                    hull: Some(hv.iter().map(|p| p.coords.into()).collect()),
                }
            }
        })
    }
}

/// Whether the points span a solid: a far pair, the point farthest from their line and the
/// point farthest from that plane make a tetrahedron whose height is at least `1e-9` of the
/// extent. Checked before parry's hull, which is fragile on flat input.
fn spans_a_solid(p: &[Point3<f64>]) -> bool {
    let a = p[0];
    let far = |f: &dyn Fn(&Point3<f64>) -> f64| {
        p.iter()
            .copied()
            .map(|q| (f(&q), q))
            .fold((f64::NEG_INFINITY, a), |m, x| if x.0 > m.0 { x } else { m })
    };
    let (_, b) = far(&|q| (q - a).norm_squared());
    let (dab, c0) = far(&|q| (q - b).norm_squared());
    let ext = dab.sqrt();
    if ext.is_nan() || ext <= 0.0 {
        return false;
    }
    let u = (c0 - b) / ext;
    let (dline, c) = far(&|q| {
        let w = q - b;
        (w - u * w.dot(&u)).norm()
    });
    if dline.is_nan() || dline <= 1e-9 * ext {
        return false;
    }
    let nrm = u.cross(&(c - b)).normalize();
    let (dplane, _) = far(&|q| (q - b).dot(&nrm).abs());
    dplane > 1e-9 * ext
}

/// The volume of a closed triangle mesh by the divergence theorem (positive for outward
/// triangles).
fn hull_volume(v: &[Point3<f64>], tri: &[[u32; 3]]) -> f64 {
    tri.iter()
        .map(|t| {
            let (a, b, c) = (
                v[t[0] as usize].coords,
                v[t[1] as usize].coords,
                v[t[2] as usize].coords,
            );
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum::<f64>()
        .abs()
}

/// `Rx(pi/2)`: maps parry's cylinder axis y onto z.
fn y_to_z() -> Pose {
    let r = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    Pose::from_parts(Translation3::identity(), r)
}

/// A shape ready for queries.
#[derive(Clone)]
pub(crate) struct Compiled {
    /// parry's shape.
    pub shape: SharedShape,
    /// parry's shape frame in the shape's own frame.
    pub local: Pose,
    /// Bounding sphere centre in the shape's own frame.
    pub center: Vector3<f64>,
    /// Bounding sphere radius.
    pub radius: f64,
    /// A mesh's hull vertices (shape frame), for the containment tests.
    pub hull: Option<Vec<[f64; 3]>>,
}

impl std::fmt::Debug for Compiled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Compiled")
            .field("shape", &self.shape.shape_type())
            .field("center", &self.center)
            .field("radius", &self.radius)
            .finish()
    }
}

/// Checks that `p` is a finite rigid transform (to `1e-6`); `what` names its shape.
pub(crate) fn check_pose(p: &Pose, what: &str) -> Result<()> {
    armlab::spatial::tform_to_pose(&p.to_homogeneous(), what)
        .map(|_| ())
        .map_err(|e| CollisionError::BadPose {
            what: what.into(),
            reason: match e {
                armlab::Error::NotRigid { reason, .. } => reason,
                other => other.to_string(),
            },
        })
}

/// parry's isometry of a pose (the rotation matrix as a unit quaternion).
#[inline]
pub(crate) fn to_iso(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        p.translation,
        UnitQuaternion::from_rotation_matrix(&p.rotation),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_checked() {
        let bad = [
            CollisionShape::Box {
                x: 0.0,
                y: 1.0,
                z: 1.0,
            },
            CollisionShape::Sphere { radius: -1.0 },
            CollisionShape::Sphere { radius: f64::NAN },
            CollisionShape::Cylinder {
                radius: 1.0,
                length: 0.0,
            },
            CollisionShape::Capsule {
                radius: 1.0,
                length: -0.1,
            },
            CollisionShape::Box {
                x: 2e6,
                y: 1.0,
                z: 1.0,
            },
        ];
        for s in bad {
            let e = s.compile("w").unwrap_err();
            assert!(matches!(e, CollisionError::BadShape { .. }), "{s:?}: {e}");
        }
        assert!(CollisionShape::Capsule {
            radius: 1.0,
            length: 0.0
        }
        .compile("w")
        .is_ok());
    }

    #[test]
    fn meshes_need_a_solid_hull() {
        let flat = CollisionShape::Mesh {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
            ],
        };
        let e = flat.compile("m").unwrap_err();
        assert!(matches!(e, CollisionError::BadMesh { .. }), "{e}");
        let few = CollisionShape::Mesh {
            vertices: vec![[0.0; 3]; 3],
        };
        assert!(few.compile("m").is_err());
        let nan = CollisionShape::Mesh {
            vertices: vec![[0.0, 0.0, f64::NAN]; 5],
        };
        assert!(nan.compile("m").is_err());
        // A tetrahedron with an interior point: the hull keeps the 4 corners.
        let tet = CollisionShape::Mesh {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [0.1, 0.1, 0.1],
            ],
        };
        let c = tet.compile("m").unwrap();
        assert_eq!(c.hull.as_ref().unwrap().len(), 4);
        // The sphere: centre of the box [0,1]^3, radius to the farthest corner (sqrt 3 / 2).
        assert!((c.center - Vector3::repeat(0.5)).norm() < 1e-12);
        assert!((c.radius - 0.75f64.sqrt()).abs() < 1e-12);
    }
}
