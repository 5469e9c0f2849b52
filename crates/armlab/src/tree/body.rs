//! Rigid bodies: the toolbox's `rigidBody`, with inertial data and geometry.

use super::joint::Joint;
use crate::error::{Error, Result, Short, ShortList};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Vector3};
use std::path::PathBuf;

/// A geometric shape, in the frame of its [`Geometry::origin`].
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box centred on its origin with side lengths `[x, y, z]` (m).
    Box {
        /// Side lengths.
        size: [f64; 3],
    },
    /// A cylinder along z, centred on its origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A sphere centred on its origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A mesh file (STL, OBJ, DAE) scaled per axis. The path is as written (for example
    /// `package://...`); importers resolve it into [`Shape::Mesh::resolved`].
    Mesh {
        /// The file name as written in the description.
        filename: String,
        /// The file on disk, if it was found.
        resolved: Option<PathBuf>,
        /// Scale per axis.
        scale: [f64; 3],
    },
}

/// A colour or texture, as URDF `<material>` gives it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Material {
    /// Material name (may be empty).
    pub name: String,
    /// Colour `[r g b a]` in 0..1.
    pub rgba: Option<[f64; 4]>,
    /// Texture file name.
    pub texture: Option<String>,
}

/// A visual or collision element of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Optional name.
    pub name: Option<String>,
    /// The shape.
    pub shape: Shape,
    /// The shape's frame expressed in the body frame.
    pub origin: Pose,
    /// Colour or texture (visuals only).
    pub material: Option<Material>,
}

impl Geometry {
    /// A geometry at `origin` in the body frame.
    pub fn new(shape: Shape, origin: Pose) -> Self {
        Geometry {
            name: None,
            shape,
            origin,
            material: None,
        }
    }

    fn check(&self, body: &str) -> Result<()> {
        let bad = |reason: String| Error::BadGeometry {
            body: body.to_string(),
            reason,
        };
        let pos = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_SHAPE_SIZE;
        let max = Short(MAX_SHAPE_SIZE);
        match &self.shape {
            Shape::Box { size } if !size.iter().all(|&s| pos(s)) => Err(bad(format!(
                "box size {} must be positive and at most {max} m",
                ShortList(size)
            ))),
            Shape::Cylinder { radius, length } if !(pos(*radius) && pos(*length)) => {
                Err(bad(format!(
                    "cylinder radius {} and length {} must be positive and at most {max} m",
                    Short(*radius),
                    Short(*length)
                )))
            }
            Shape::Sphere { radius } if !pos(*radius) => Err(bad(format!(
                "sphere radius {} must be positive and at most {max} m",
                Short(*radius)
            ))),
            Shape::Mesh { scale, .. }
                if !scale
                    .iter()
                    .all(|s| s.is_finite() && s.abs() <= MAX_SHAPE_SIZE) =>
            {
                Err(bad(format!(
                    "mesh scale {} must be finite and at most {max} in size",
                    ShortList(scale)
                )))
            }
            _ => Ok(()),
        }
    }
}

/// The largest dimension of a shape, metres (a box side, a radius, a cylinder's length), and
/// the largest mesh scale factor: `1e6` (a thousand kilometres). Larger values are refused
/// where the shape enters ([`RigidBody::add_visual`], [`RigidBody::add_collision`]): the
/// drawings, bounds and meshes derived from them would overflow.
pub const MAX_SHAPE_SIZE: f64 = 1e6;

/// The relative slack of [`inertia_is_physical`]: an eigenvalue may be as low as `-1e-6` times
/// the sum of the absolute moments (rounding in a description file), not lower.
pub const INERTIA_TOLERANCE: f64 = 1e-6;

/// Whether an inertia `[Ixx Iyy Izz Iyz Ixz Ixy]` is positive semi-definite, as a physical
/// inertia is: every eigenvalue of the 3x3 matrix at least `-INERTIA_TOLERANCE` times the sum
/// of the absolute moments. False for a negative moment (`Ixx < 0`), for products larger than
/// the moments allow, and for non-finite values. Computed on the matrix scaled by its largest
/// entry, so huge or tiny values neither overflow nor underflow.
///
/// Bodies keep such inertias (real descriptions have them: iCub, TIAGo and Romeo in
/// example-robot-data, which Pinocchio loads as written); importers warn about them.
pub fn inertia_is_physical(inertia: &[f64; 6]) -> bool {
    if !inertia.iter().all(|v| v.is_finite()) {
        return false;
    }
    let scale = inertia.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return true;
    }
    let [xx, yy, zz, yz, xz, xy] = inertia.map(|v| v / scale);
    let m = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let min_eig = m.symmetric_eigenvalues().min();
    min_eig.is_finite() && min_eig >= -INERTIA_TOLERANCE * (xx.abs() + yy.abs() + zz.abs())
}

/// A rigid body: the toolbox's `rigidBody`.
///
/// Mass defaults to 1 kg, centre of mass to `[0 0 0]` (body frame) and inertia to
/// `[1 1 1 0 0 0]`, ordered `[Ixx Iyy Izz Iyz Ixz Ixy]` **about the body origin**, in the body frame.
/// A new body carries a fixed joint named `<body>_jnt`.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    name: String,
    joint: Joint,
    mass: f64,
    com: Vector3<f64>,
    inertia: [f64; 6],
    /// Visual geometry.
    pub visuals: Vec<Geometry>,
    /// Collision geometry.
    pub collisions: Vec<Geometry>,
}

impl RigidBody {
    /// A new body with the toolbox's defaults.
    pub fn new(name: impl Into<String>) -> Result<Self> {
        let name = name.into();
        if name.is_empty() {
            return Err(Error::EmptyName { what: "body" });
        }
        let joint = Joint::fixed(format!("{name}_jnt"))?;
        Ok(RigidBody {
            name,
            joint,
            mass: 1.0,
            com: Vector3::zeros(),
            inertia: [1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
            visuals: Vec::new(),
            collisions: Vec::new(),
        })
    }

    /// The body's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Renames the body (before it is added to a tree).
    pub fn set_name(&mut self, name: impl Into<String>) -> Result<()> {
        let name = name.into();
        if name.is_empty() {
            return Err(Error::EmptyName { what: "body" });
        }
        self.name = name;
        Ok(())
    }

    /// The joint that connects this body to its parent.
    pub fn joint(&self) -> &Joint {
        &self.joint
    }

    /// Sets the joint (before the body is in a tree; afterwards use
    /// [`RigidBodyTree::replace_joint`](crate::RigidBodyTree::replace_joint)).
    pub fn set_joint(&mut self, joint: Joint) {
        self.joint = joint;
    }

    /// Mass in kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Sets the mass; it must be finite and non-negative.
    pub fn set_mass(&mut self, mass: f64) -> Result<()> {
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(Error::BadInertial {
                body: self.name.clone(),
                what: "mass",
                extra: " and non-negative",
            });
        }
        self.mass = mass;
        Ok(())
    }

    /// Centre of mass in the body frame (m).
    pub fn center_of_mass(&self) -> Vector3<f64> {
        self.com
    }

    /// Sets the centre of mass (body frame).
    pub fn set_center_of_mass(&mut self, com: [f64; 3]) -> Result<()> {
        if !com.iter().all(|v| v.is_finite()) {
            return Err(Error::BadInertial {
                body: self.name.clone(),
                what: "centre of mass",
                extra: "",
            });
        }
        self.com = Vector3::from(com);
        Ok(())
    }

    /// Inertia `[Ixx Iyy Izz Iyz Ixz Ixy]` about the body origin, in the body frame (kg m^2).
    pub fn inertia(&self) -> [f64; 6] {
        self.inertia
    }

    /// The inertia as a symmetric 3x3 matrix about the body origin.
    pub fn inertia_matrix(&self) -> Matrix3<f64> {
        let [xx, yy, zz, yz, xz, xy] = self.inertia;
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// Sets the inertia `[Ixx Iyy Izz Iyz Ixz Ixy]` about the body origin; it must be finite.
    /// An inertia that is not positive semi-definite is kept as given (see
    /// [`inertia_is_physical`], which importers use to warn).
    pub fn set_inertia(&mut self, inertia: [f64; 6]) -> Result<()> {
        if !inertia.iter().all(|v| v.is_finite()) {
            return Err(Error::BadInertial {
                body: self.name.clone(),
                what: "inertia",
                extra: "",
            });
        }
        self.inertia = inertia;
        Ok(())
    }

    /// Sets mass, centre of mass and the inertia *about the centre of mass* (as URDF gives it,
    /// in a frame rotated by `r_com` relative to the body frame); the stored inertia is shifted to
    /// the body origin with the parallel-axis theorem:
    /// `I_o = R I_c R^T + m (|c|^2 I - c c^T)`.
    pub fn set_inertial_about_com(
        &mut self,
        mass: f64,
        com: [f64; 3],
        r_com: &Matrix3<f64>,
        i_com: [f64; 6],
    ) -> Result<()> {
        self.set_mass(mass)?;
        self.set_center_of_mass(com)?;
        if !i_com.iter().all(|v| v.is_finite()) {
            return Err(Error::BadInertial {
                body: self.name.clone(),
                what: "inertia",
                extra: "",
            });
        }
        let [xx, yy, zz, yz, xz, xy] = i_com;
        let ic = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let c = Vector3::from(com);
        let io = r_com * ic * r_com.transpose()
            + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        self.set_inertia([
            io[(0, 0)],
            io[(1, 1)],
            io[(2, 2)],
            io[(1, 2)],
            io[(0, 2)],
            io[(0, 1)],
        ])
    }

    /// The inertia about the centre of mass (body-frame axes), inverse of the shift above.
    pub fn inertia_about_com(&self) -> [f64; 6] {
        let c = self.com;
        let ic = self.inertia_matrix()
            - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * self.mass;
        [
            ic[(0, 0)],
            ic[(1, 1)],
            ic[(2, 2)],
            ic[(1, 2)],
            ic[(0, 2)],
            ic[(0, 1)],
        ]
    }

    /// `addVisual`: adds a visual element after checking its dimensions.
    pub fn add_visual(&mut self, g: Geometry) -> Result<()> {
        g.check(&self.name)?;
        self.visuals.push(g);
        Ok(())
    }

    /// `addCollision`: adds a collision element after checking its dimensions.
    pub fn add_collision(&mut self, g: Geometry) -> Result<()> {
        g.check(&self.name)?;
        self.collisions.push(g);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults() {
        let b = RigidBody::new("body1").unwrap();
        assert_eq!(b.mass(), 1.0);
        assert_eq!(b.inertia(), [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(b.joint().name(), "body1_jnt");
        assert!(RigidBody::new("").is_err());
    }

    #[test]
    fn parallel_axis_shift_of_a_point_mass() {
        // A point mass m at c = (0, 0, 2) has, about the origin, Ixx = Iyy = m*4, Izz = 0.
        let mut b = RigidBody::new("b").unwrap();
        b.set_inertial_about_com(3.0, [0.0, 0.0, 2.0], &Matrix3::identity(), [0.0; 6])
            .unwrap();
        let i = b.inertia();
        assert!((i[0] - 12.0).abs() < 1e-12 && (i[1] - 12.0).abs() < 1e-12 && i[2].abs() < 1e-12);
        // An off-axis com gives a product of inertia: Ixy = -m*cx*cy.
        b.set_inertial_about_com(2.0, [1.0, 3.0, 0.0], &Matrix3::identity(), [0.0; 6])
            .unwrap();
        assert!((b.inertia()[5] + 6.0).abs() < 1e-12);
        let back = b.inertia_about_com();
        assert!(back.iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn geometry_checks() {
        let mut b = RigidBody::new("b").unwrap();
        assert!(b
            .add_visual(Geometry::new(
                Shape::Sphere { radius: -1.0 },
                Pose::identity()
            ))
            .is_err());
        assert!(b
            .add_visual(Geometry::new(
                Shape::Box {
                    size: [1.0, 2.0, 3.0]
                },
                Pose::identity()
            ))
            .is_ok());
    }
}
