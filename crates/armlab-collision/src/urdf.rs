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
