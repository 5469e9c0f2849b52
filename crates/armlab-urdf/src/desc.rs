//! The faithful description: what the URDF file says, element by element, with positions.
//!
//! Nothing here is converted: a missing `<limit>` is `None`, a `continuous` joint is
//! [`JointKind::Continuous`], rpy angles are as written, an inertia is about the centre of mass
//! in the `<inertial>` frame. [`crate::convert`] turns this into an [`armlab::RigidBodyTree`].

use crate::pos::Pos;

/// An `<origin xyz rpy>`: a translation (m) and URDF roll-pitch-yaw (rad), meaning the rotation
/// `Rz(yaw) Ry(pitch) Rx(roll)`. Missing attributes are zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Origin {
    /// Translation.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw.
    pub rpy: [f64; 3],
}

/// A `<robot>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The robot's `name` attribute.
    pub name: String,
    /// Position of `<robot>`.
    pub pos: Pos,
    /// Links in file order.
    pub links: Vec<Link>,
    /// Joints in file order.
    pub joints: Vec<JointDesc>,
    /// Top-level `<material>` definitions, in file order.
    pub materials: Vec<MaterialDesc>,
}

/// A `<link>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name.
    pub name: String,
    /// Position of `<link>`.
    pub pos: Pos,
    /// `<inertial>`, if present.
    pub inertial: Option<Inertial>,
    /// `<visual>` elements.
    pub visuals: Vec<Visual>,
    /// `<collision>` elements.
    pub collisions: Vec<Visual>,
}

/// An `<inertial>`: mass and inertia about the centre of mass, in the frame `origin` places in
/// the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Position of `<inertial>`.
    pub pos: Pos,
    /// The centre-of-mass frame in the link frame.
    pub origin: Origin,
    /// Mass (kg).
    pub mass: f64,
    /// `[ixx, ixy, ixz, iyy, iyz, izz]` as URDF writes them (kg m^2).
    pub inertia: [f64; 6],
}

/// A `<visual>` or `<collision>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// Position of the element.
    pub pos: Pos,
    /// Optional `name`.
    pub name: Option<String>,
    /// The shape's frame in the link frame.
    pub origin: Origin,
    /// The shape.
    pub geometry: GeometryDesc,
    /// `<material>` (visuals only): inline definition or a reference by name.
    pub material: Option<MaterialDesc>,
}

/// The child of `<geometry>`.
#[derive(Debug, Clone, PartialEq)]
pub enum GeometryDesc {
    /// `<box size>`.
    Box {
        /// Side lengths.
        size: [f64; 3],
    },
    /// `<cylinder radius length>` (along z).
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// `<sphere radius>`.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// `<mesh filename scale>`.
    Mesh {
        /// The file name as written (`package://`, `file://`, relative or absolute).
        filename: String,
        /// The `scale` attribute, if given (URDF's default is `1 1 1`).
        scale: Option<[f64; 3]>,
    },
}

/// A `<material>`: top-level definition, inline definition or reference by name.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialDesc {
    /// Position of `<material>`.
    pub pos: Pos,
    /// Name (may be empty).
    pub name: String,
    /// `<color rgba>`.
    pub rgba: Option<[f64; 4]>,
    /// `<texture filename>`.
    pub texture: Option<String>,
}

/// URDF joint types, as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// `revolute`: a hinge with (optional in armlab) bounds.
    Revolute,
    /// `continuous`: a hinge without bounds.
    Continuous,
    /// `prismatic`: a slider.
    Prismatic,
    /// `fixed`.
    Fixed,
    /// `floating`: 6 DOF (armlab refuses it).
    Floating,
    /// `planar`: 3 DOF (armlab refuses it).
    Planar,
}

impl JointKind {
    /// The URDF name.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Floating => "floating",
            JointKind::Planar => "planar",
        }
    }

    /// Parses a URDF type name.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            "floating" => JointKind::Floating,
            "planar" => JointKind::Planar,
            _ => return None,
        })
    }
}

/// A `<limit>`: every attribute as written, `None` when absent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limit {
    /// Position of `<limit>`.
    pub pos: Pos,
    /// `lower`.
    pub lower: Option<f64>,
    /// `upper`.
    pub upper: Option<f64>,
    /// `effort`.
    pub effort: Option<f64>,
    /// `velocity`.
    pub velocity: Option<f64>,
}

/// A `<mimic joint multiplier offset>`.
#[derive(Debug, Clone, PartialEq)]
pub struct MimicDesc {
    /// Position of `<mimic>`.
    pub pos: Pos,
    /// The followed joint.
    pub joint: String,
    /// `multiplier` (URDF default 1).
    pub multiplier: Option<f64>,
    /// `offset` (URDF default 0).
    pub offset: Option<f64>,
}

/// A `<joint>`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesc {
    /// Name.
    pub name: String,
    /// Position of `<joint>`.
    pub pos: Pos,
    /// The type as written.
    pub kind: JointKind,
    /// `<origin>`: the joint frame in the parent link's frame (the child link's frame is the
    /// joint frame moved by the joint).
    pub origin: Origin,
    /// `<parent link>`.
    pub parent: String,
    /// Position of `<parent>`.
    pub parent_pos: Pos,
    /// `<child link>`.
    pub child: String,
    /// Position of `<child>`.
    pub child_pos: Pos,
    /// `<axis xyz>` as written (URDF's default is `1 0 0`), not normalised.
    pub axis: Option<[f64; 3]>,
    /// `<limit>`.
    pub limit: Option<Limit>,
    /// `<mimic>`.
    pub mimic: Option<MimicDesc>,
    /// `<dynamics damping friction>`, if given.
    pub dynamics: Option<[f64; 2]>,
}

impl JointDesc {
    /// The axis as URDF defines it: the written one, else `[1, 0, 0]`.
    pub fn axis_or_default(&self) -> [f64; 3] {
        self.axis.unwrap_or([1.0, 0.0, 0.0])
    }
}
