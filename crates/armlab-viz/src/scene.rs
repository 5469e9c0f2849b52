//! Scenes: what to draw, in world (base-frame) coordinates, for one model and one or more
//! configurations. Building a scene runs forward kinematics; drawing it ([`crate::svg`]) only
//! projects.
//!
//! For each configuration a scene holds
//! - one [`FrameItem`] per frame (the base first, then every body in the tree's order) with the
//!   frame's pose, drawn as a red-green-blue triad (x, y, z axes);
//! - one [`LinkItem`] per body: a segment from the parent frame's origin to the body frame's
//!   origin (the toolbox's stick drawing), and a joint marker at the joint's origin for moving
//!   joints;
//! - one [`VisualItem`] per visual geometry (box, cylinder, sphere, and meshes in STL, OBJ or
//!   DAE files loaded with `armlab_urdf::load_shape`, the built-in Mover6's compiled in),
//!   tessellated into world-space faces or triangles.

use crate::error::{Result, VizError};
use armlab::spatial::Pose;
use armlab::{FrameId, Geometry, JointType, Model, Shape};
use nalgebra::{Point3, Vector3};

/// What to put in a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneOptions {
    /// Draw every frame as a triad (the toolbox's `Frames` option, on by default).
    pub frames: bool,
    /// Draw the visual geometry (the toolbox's `Visuals` option, on by default): boxes,
    /// cylinders, spheres and meshes, lit and depth-sorted, under the stick figure and triads.
    /// Off, the picture is the stick figure alone.
    pub visuals: bool,
    /// Draw the stick figure: link segments and joint markers (on by default).
    pub skeleton: bool,
    /// Write body names beside the frames.
    pub names: bool,
    /// Triad axis length in metres; `None` picks 12% of the robot's size.
    pub triad_length: Option<f64>,
    /// Segments around a cylinder.
    pub cylinder_segments: usize,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions {
            frames: true,
            visuals: true,
            skeleton: true,
            names: false,
            triad_length: None,
            cylinder_segments: 24,
        }
    }
}

/// A frame and its pose in the base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameItem {
    /// Frame (body or base) name.
    pub name: String,
    /// Pose in the base frame.
    pub pose: Pose,
}

/// A moving joint's marker.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMark {
    /// Revolute or prismatic.
    pub kind: JointType,
    /// The joint's name.
    pub name: String,
    /// Joint frame origin in the base frame.
    pub origin: Vector3<f64>,
    /// Joint axis in the base frame (unit).
    pub axis: Vector3<f64>,
}

/// The segment that draws one body: parent frame origin to body frame origin.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkItem {
    /// The body (child) name.
    pub body: String,
    /// The parent frame's origin.
    pub from: Vector3<f64>,
    /// The body frame's origin.
    pub to: Vector3<f64>,
    /// The body's joint, when it moves.
    pub joint: Option<JointMark>,
}

/// A solid in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Solid {
    /// Planar faces, each a closed polygon with its outward unit normal.
    Faces(Vec<(Vec<Vector3<f64>>, Vector3<f64>)>),
    /// A triangle mesh: world-space vertices and counter-clockwise (outward) triangles indexing
    /// them.
    Mesh {
        /// Vertices in the base frame (m).
        vertices: Vec<Vector3<f64>>,
        /// Triangles, indices into `vertices`.
        triangles: Vec<[u32; 3]>,
    },
    /// A sphere (projects to a circle in an orthographic view).
    Sphere {
        /// Centre.
        center: Vector3<f64>,
        /// Radius.
        radius: f64,
    },
}

/// A visual geometry of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualItem {
    /// The body it belongs to (the base's name for base visuals).
    pub body: String,
    /// The shape's kind: `box`, `cylinder`, `sphere`, `mesh`.
    pub kind: &'static str,
    /// Tessellated solid.
    pub solid: Solid,
    /// RGBA colour, 0..1.
    pub rgba: [f64; 4],
}

/// Everything drawn for one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneConfig {
    /// Legend or panel title.
    pub label: String,
    /// The configuration.
    pub q: Vec<f64>,
    /// Base first, then the bodies in the tree's order.
    pub frames: Vec<FrameItem>,
    /// One per body, in the tree's order.
    pub links: Vec<LinkItem>,
    /// Visual geometry.
    pub visuals: Vec<VisualItem>,
}

/// A drawable scene: one model at one or more configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The configurations, in the order given.
    pub configs: Vec<SceneConfig>,
    /// The options it was built with.
    pub options: SceneOptions,
    /// Triad axis length used (metres).
    pub triad_length: f64,
    /// Things that could not be drawn (meshes that were not found or do not load), one line each.
    pub notes: Vec<String>,
}

const DEFAULT_RGBA: [f64; 4] = [0.62, 0.66, 0.72, 1.0];

impl Scene {
    /// World-space points that the axes must contain: every frame origin, triad tip and
    /// visual vertex.
    pub fn points(&self) -> Vec<Vector3<f64>> {
        let mut pts = Vec::new();
        for c in &self.configs {
            for f in &c.frames {
                pts.push(f.pose.translation.vector);
                if self.options.frames {
                    let r = f.pose.rotation.matrix();
                    for k in 0..3 {
                        pts.push(f.pose.translation.vector + r.column(k) * self.triad_length);
                    }
                }
            }
            for v in &c.visuals {
                match &v.solid {
                    Solid::Faces(fs) => {
                        for (poly, _) in fs {
                            pts.extend(poly.iter().copied());
                        }
                    }
                    Solid::Mesh { vertices, .. } => pts.extend(vertices.iter().copied()),
                    Solid::Sphere { center, radius } => {
                        for k in 0..3 {
                            let mut e = Vector3::zeros();
                            e[k] = *radius;
                            pts.push(center + e);
                            pts.push(center - e);
                        }
                    }
                }
            }
        }
        pts
    }
}

/// The most configurations one scene draws (overlaid, or one panel each side by side; see
/// [`crate::svg::MAX_PANELS`] for the panels a picture may have).
pub const MAX_CONFIGURATIONS: usize = 64;

/// Builds the scene of `model` at each configuration of `configs`, labelled with `labels`
/// (missing labels become `config 1`, `config 2`, ...). Each configuration must have
/// `model.nq()` finite values.
pub fn build_scene(
    model: &Model,
    configs: &[Vec<f64>],
    labels: &[String],
    options: &SceneOptions,
) -> Result<Scene> {
    if configs.is_empty() {
        return Err(VizError::NoConfiguration);
    }
    if configs.len() > MAX_CONFIGURATIONS {
        return Err(VizError::TooManyConfigurations {
            got: configs.len(),
            max: MAX_CONFIGURATIONS,
        });
    }
    let mut ws = model.workspace();
    let mut notes = Vec::new();
    let mut out = Vec::with_capacity(configs.len());
    for (ci, q) in configs.iter().enumerate() {
        if q.len() != model.nq() {
            return Err(VizError::ConfigLength {
                index: ci + 1,
                expected: model.nq(),
                got: q.len(),
            });
        }
        let kin = model.forward_kinematics(&mut ws, q)?;
        let frames: Vec<FrameItem> = (0..model.num_frames())
            .map(|i| FrameItem {
                name: model.frame_name(frame_id(model, i)).to_string(),
                pose: *kin.pose(frame_id(model, i)),
            })
            .collect();
        let mut links = Vec::with_capacity(model.num_bodies());
        for i in 1..model.num_frames() {
            let f = frame_id(model, i);
            let parent = model.parent(f).expect("a body has a parent");
            let joint = model.joint_axis(f).map(|_| {
                let (axis, origin) = kin.joint_axis_world(f);
                JointMark {
                    kind: model.joint_type(f),
                    name: model.joint_name(f).unwrap_or("").to_string(),
                    origin,
                    axis,
                }
            });
            links.push(LinkItem {
                body: model.frame_name(f).to_string(),
                from: kin.pose(parent).translation.vector,
                to: kin.pose(f).translation.vector,
                joint,
            });
        }
        let mut visuals = Vec::new();
        if options.visuals {
            let desc = model.description();
            let base_pose = *kin.pose(FrameId::BASE);
            for g in &desc.base_visuals {
                push_visual(
                    &mut visuals,
                    &mut notes,
                    desc.base_name(),
                    &base_pose,
                    g,
                    options,
                    ci == 0,
                );
            }
            for (bi, body) in desc.bodies().iter().enumerate() {
                let pose = *kin.pose(frame_id(model, bi + 1));
                for g in &body.visuals {
                    push_visual(
                        &mut visuals,
                        &mut notes,
                        body.name(),
                        &pose,
                        g,
                        options,
                        ci == 0,
                    );
                }
            }
        }
        out.push(SceneConfig {
            label: labels
                .get(ci)
                .cloned()
                .unwrap_or_else(|| format!("config {}", ci + 1)),
            q: q.clone(),
            frames,
            links,
            visuals,
        });
    }
    let triad_length = options
        .triad_length
        .unwrap_or_else(|| 0.12 * robot_size(&out));
    Ok(Scene {
        configs: out,
        options: options.clone(),
        triad_length,
        notes,
    })
}

/// Frame `i` of the model (0 = base). `Model` numbers frames base first, bodies in order.
fn frame_id(model: &Model, i: usize) -> FrameId {
    if i == 0 {
        FrameId::BASE
    } else {
        model
            .frame(&model.frame_names()[i])
            .expect("frame names are unique")
    }
}

/// The diagonal of the box around the frame origins (at least 0.4 m, so a one-body robot still
/// gets visible triads).
fn robot_size(configs: &[SceneConfig]) -> f64 {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for c in configs {
        for f in &c.frames {
            lo = lo.inf(&f.pose.translation.vector);
            hi = hi.sup(&f.pose.translation.vector);
        }
    }
    (hi - lo).norm().max(0.4)
}

fn push_visual(
    out: &mut Vec<VisualItem>,
    notes: &mut Vec<String>,
    body: &str,
    body_pose: &Pose,
    g: &Geometry,
    options: &SceneOptions,
    note: bool,
) {
    let pose = body_pose * g.origin;
    let rgba = g
        .material
        .as_ref()
        .and_then(|m| m.rgba)
        .unwrap_or(DEFAULT_RGBA);
    let (kind, solid) = match &g.shape {
        Shape::Box { size } => ("box", Solid::Faces(box_faces(&pose, *size))),
        Shape::Cylinder { radius, length } => (
            "cylinder",
            Solid::Faces(cylinder_faces(
                &pose,
                *radius,
                *length,
                options.cylinder_segments.max(3),
            )),
        ),
        Shape::Sphere { radius } => (
            "sphere",
            Solid::Sphere {
                center: pose.translation.vector,
                radius: *radius,
            },
        ),
        Shape::Mesh { .. } => match armlab_urdf::load_shape(&g.shape) {
            Some(Ok(mesh)) => {
                let vertices = mesh
                    .vertices
                    .iter()
                    .map(|v| (pose * Point3::new(v[0], v[1], v[2])).coords)
                    .collect();
                (
                    "mesh",
                    Solid::Mesh {
                        vertices,
                        triangles: mesh.triangles,
                    },
                )
            }
            Some(Err(e)) => {
                if note {
                    notes.push(format!("mesh of body '{body}' not drawn: {e}"));
                }
                return;
            }
            None => return,
        },
    };
    out.push(VisualItem {
        body: body.to_string(),
        kind,
        solid,
        rgba,
    });
}

/// The 6 faces of a box of `size` centred on `pose`, outward normals, counter-clockwise seen
/// from outside.
fn box_faces(pose: &Pose, size: [f64; 3]) -> Vec<(Vec<Vector3<f64>>, Vector3<f64>)> {
    let h = Vector3::new(size[0], size[1], size[2]) / 2.0;
    let corner = |sx: f64, sy: f64, sz: f64| -> Vector3<f64> {
        (pose * Point3::new(sx * h.x, sy * h.y, sz * h.z)).coords
    };
    let r = pose.rotation.matrix();
    let mut faces = Vec::with_capacity(6);
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            // The two other axes, ordered so that (u, v, axis) is right-handed.
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut pts = Vec::with_capacity(4);
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut s = [0.0; 3];
                s[axis] = sign;
                s[u] = a;
                s[v] = b * sign;
                pts.push(corner(s[0], s[1], s[2]));
            }
            faces.push((pts, r.column(axis) * sign));
        }
    }
    faces
}

/// A cylinder along the local z axis, centred on `pose` (the URDF convention): `n` side quads
/// and two caps.
fn cylinder_faces(
    pose: &Pose,
    radius: f64,
    length: f64,
    n: usize,
) -> Vec<(Vec<Vector3<f64>>, Vector3<f64>)> {
    let r = pose.rotation.matrix();
    let at = |k: usize, z: f64| -> Vector3<f64> {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        (pose * Point3::new(radius * a.cos(), radius * a.sin(), z)).coords
    };
    let hz = length / 2.0;
    let mut faces = Vec::with_capacity(n + 2);
    for k in 0..n {
        let mid = std::f64::consts::TAU * (k as f64 + 0.5) / n as f64;
        let normal = r * Vector3::new(mid.cos(), mid.sin(), 0.0);
        faces.push((
            vec![at(k, -hz), at(k + 1, -hz), at(k + 1, hz), at(k, hz)],
            normal,
        ));
    }
    faces.push(((0..n).map(|k| at(k, hz)).collect(), r.column(2).into()));
    faces.push(((0..n).rev().map(|k| at(k, -hz)).collect(), -r.column(2)));
    faces
}

#[cfg(test)]
mod tests {
    use super::*;
    use armlab::robots;

    #[test]
    fn scene_has_a_frame_per_body_and_the_base() {
        let m = robots::lab_task1().unwrap().compile().unwrap();
        let q = m.home_configuration();
        let s = build_scene(&m, &[q], &[], &SceneOptions::default()).unwrap();
        let c = &s.configs[0];
        assert_eq!(c.frames.len(), 6);
        assert_eq!(c.frames[0].name, "base");
        assert_eq!(c.links.len(), 5);
        // body1's link runs from the base origin to [0.25, 0.25, 0] (its fixed transform).
        assert!((c.links[0].to - Vector3::new(0.25, 0.25, 0.0)).norm() < 1e-12);
        // Four revolute joints and the fixed end effector.
        assert_eq!(c.links.iter().filter(|l| l.joint.is_some()).count(), 4);
        assert_eq!(c.label, "config 1");
    }

    #[test]
    fn wrong_length_names_the_configuration() {
        let m = robots::mover6().unwrap().compile().unwrap();
        let e = build_scene(
            &m,
            &[m.home_configuration(), vec![0.0; 3]],
            &[],
            &SceneOptions::default(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "configuration 2 has 3 values but the robot has 6 moving joints"
        );
    }

    #[test]
    fn box_faces_have_outward_normals() {
        let pose = armlab::spatial::pose_from_xyz_rpy([1.0, 2.0, 3.0], [0.3, -0.2, 0.9]);
        let c = pose.translation.vector;
        for (pts, n) in box_faces(&pose, [0.2, 0.4, 0.6]) {
            let centroid = pts.iter().sum::<Vector3<f64>>() / 4.0;
            assert!((centroid - c).dot(&n) > 0.0);
            // Counter-clockwise seen from outside: the polygon's own normal agrees.
            let own = (pts[1] - pts[0]).cross(&(pts[2] - pts[0]));
            assert!(own.normalize().dot(&n) > 0.999);
        }
        for (pts, n) in cylinder_faces(&pose, 0.1, 0.5, 12) {
            let centroid = pts.iter().sum::<Vector3<f64>>() / pts.len() as f64;
            assert!((centroid - c).dot(&n) > 0.0);
            let own = (pts[1] - pts[0]).cross(&(pts[2] - pts[0]));
            assert!(own.normalize().dot(&n) > 0.999);
        }
    }
}
