//! The URDF side: collision meshes through `armlab-urdf`'s loader, and loading a robot with its
//! SRDF in one call.

use crate::error::{CollisionError, Result};
use crate::model::{GeometryModel, MeshSource};
use armlab::{Model, Shape};
use std::path::Path;

/// The URDF importer's mesh loader as a [`MeshSource`]: STL, OBJ and DAE under the importer's
/// file policy (regular files only, at most [`armlab_urdf::MAX_MESH_BYTES`], only the files the
/// importer resolved; compiled-in meshes by URI), the URDF `scale` applied.
#[derive(Debug, Clone, Copy, Default)]
pub struct UrdfMeshes;

impl MeshSource for UrdfMeshes {
    fn vertices(&self, shape: &Shape) -> std::result::Result<Vec<[f64; 3]>, String> {
        match armlab_urdf::load_shape(shape) {
            Some(Ok(m)) => Ok(m.vertices),
            Some(Err(e)) => Err(e.to_string()),
            None => Err("not a mesh".into()),
        }
    }
}

/// A robot loaded for collision checking: its model, its geometry (with the SRDF's pairs
/// applied), and the importer's warnings as text.
#[derive(Debug, Clone)]
pub struct LoadedRobot {
    /// The kinematic model.
    pub model: Model,
    /// The collision geometry.
    pub geometry: GeometryModel,
    /// The URDF importer's and SRDF reader's warnings, one line each.
    pub warnings: Vec<String>,
}

/// Imports a URDF (or xacro) file with `opts` (its mesh search path), compiles its collision
/// geometry (meshes through [`UrdfMeshes`]) and applies the SRDF at `srdf`, if given.
pub fn load(
    urdf: &Path,
    srdf: Option<&Path>,
    opts: &armlab_urdf::ImportOptions,
) -> Result<LoadedRobot> {
    let imp = armlab_urdf::import_file(urdf, opts)
        .map_err(|e| CollisionError::Description(e.to_string()))?;
    let model = imp.tree.compile().map_err(CollisionError::Core)?;
    let mut geometry = GeometryModel::new(&model, &UrdfMeshes)?;
    let mut warnings: Vec<String> = imp.warnings.iter().map(|w| w.to_string()).collect();
    if let Some(p) = srdf {
        let s = armlab_urdf::srdf::read_srdf(p)
            .map_err(|e| CollisionError::Description(e.to_string()))?;
        geometry.apply_srdf(&s)?;
        warnings.extend(s.warnings.iter().map(|w| format!("{}:{w}", s.file)));
    }
    Ok(LoadedRobot {
        model,
        geometry,
        warnings,
    })
}

/// The world objects of a MoveIt PlanningScene ([`armlab_urdf::scene`]): one per primitive or
/// mesh, at `pose * primitive_pose` (the object's pose, then the shape's), named `<id>` (or
/// `<id>/<k>` when the object has several shapes). Boxes, spheres and cylinders keep their
/// sizes; a mesh becomes the convex hull of its vertices. An object's `frame_id` must be
/// `base` (the robot's base frame, where world objects live), `world`, or empty; quaternions
/// are normalised (all zero is the identity, as MoveIt takes it); a cone is refused.
pub fn world_from_scene(
    scene: &armlab_urdf::scene::Scene,
    base: &str,
) -> Result<Vec<crate::WorldObject>> {
    use crate::{CollisionShape, WorldObject};
    use armlab_urdf::scene::{Primitive, ScenePose};
    let bad = |what: String, reason: String| CollisionError::BadShape { what, reason };
    let pose = |p: &ScenePose, what: &str| -> Result<armlab::spatial::Pose> {
        let [x, y, z, w] = p.orientation;
        let n = (x * x + y * y + z * z + w * w).sqrt();
        let q = if n == 0.0 {
            nalgebra::UnitQuaternion::identity()
        } else if (n - 1.0).abs() <= 1e-3 {
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
        } else {
            return Err(CollisionError::BadPose {
                what: what.into(),
                reason: format!("the orientation quaternion has norm {n}, not 1"),
            });
        };
        let t = nalgebra::Translation3::from(nalgebra::Vector3::from(p.position));
        Ok(armlab::spatial::Pose::from_parts(t, q.to_rotation_matrix()))
    };
    let mut out = Vec::new();
    for o in &scene.objects {
        let what = format!("{}: {} ('{}')", scene.file, o.path, o.id);
        let f = o.frame_id.trim_start_matches('/');
        if !(f.is_empty() || f == "world" || f == base) {
            return Err(bad(
                what,
                format!(
                    "frame_id '{}' is not the robot's base '{base}' or 'world' (world objects are posed in the base frame)",
                    o.frame_id
                ),
            ));
        }
        let at = pose(&o.pose, &format!("{what} pose"))?;
        let several = o.primitives.len() + o.meshes.len() > 1;
        let name = |k: usize| {
            if several {
                format!("{}/{k}", o.id)
            } else {
                o.id.clone()
            }
        };
        for (k, (p, pp)) in o.primitives.iter().enumerate() {
            let shape = match *p {
                Primitive::Box([x, y, z]) => CollisionShape::Box { x, y, z },
                Primitive::Sphere(radius) => CollisionShape::Sphere { radius },
                Primitive::Cylinder { height, radius } => CollisionShape::Cylinder {
                    radius,
                    length: height,
                },
                Primitive::Cone { .. } => {
                    return Err(bad(
                        format!("{what} primitive {k}"),
                        "a cone is not supported (boxes, spheres, cylinders and meshes are)".into(),
                    ))
                }
            };
            let pk = at * pose(pp, &format!("{what} primitive {k} pose"))?;
            out.push(WorldObject {
                shape,
                pose: pk,
                name: Some(name(k)),
            });
        }
        for (k, (m, mp)) in o.meshes.iter().enumerate() {
            let pk = at * pose(mp, &format!("{what} mesh {k} pose"))?;
            out.push(WorldObject {
                shape: CollisionShape::Mesh {
                    vertices: m.vertices.clone(),
                },
                pose: pk,
                name: Some(name(o.primitives.len() + k)),
            });
        }
    }
    Ok(out)
}

/// Reads a PlanningScene YAML file and returns its world objects ([`world_from_scene`]), and
/// the reader's notes.
pub fn load_scene(path: &Path, base: &str) -> Result<(Vec<crate::WorldObject>, Vec<String>)> {
    let s = armlab_urdf::scene::read_scene(path)
        .map_err(|e| CollisionError::Description(e.to_string()))?;
    Ok((world_from_scene(&s, base)?, s.warnings))
}
