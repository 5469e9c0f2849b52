//! Loading the meshes a URDF references (STL, OBJ, COLLADA/DAE) as triangle soups for drawing.

use armlab::Shape;
use std::path::{Path, PathBuf};

/// A triangle mesh in its shape's frame, scale applied: `vertices[i] = scale .* file_vertex[i]`
/// (metres, as the file's units times the URDF `scale`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise as the file gives them.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.vertices.first()?;
        let mut lo = first;
        let mut hi = first;
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        Some((lo, hi))
    }
}

/// A mesh that could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The mesh file name was not resolved to a file.
    #[error("mesh '{0}' was not found on the search path")]
    NotFound(String),
    /// The file could not be read or parsed.
    #[error("cannot load mesh {path}: {source}")]
    Load {
        /// The file.
        path: PathBuf,
        /// The reader's error.
        source: std::io::Error,
    },
    /// A face refers to a vertex the file does not have.
    #[error("mesh {path}: face refers to vertex {index}, but there are {count} vertices")]
    BadIndex {
        /// The file.
        path: PathBuf,
        /// The bad index.
        index: u32,
        /// The number of vertices.
        count: usize,
    },
}

/// Loads the mesh at `path` (format from the extension or content: STL ASCII or binary, OBJ,
/// DAE), merges its parts into one [`TriMesh`] and multiplies every vertex by `scale`.
pub fn load_mesh(path: &Path, scale: [f64; 3]) -> Result<TriMesh, MeshError> {
    let scene = mesh_loader::Loader::default()
        .load(path)
        .map_err(|source| MeshError::Load {
            path: path.to_path_buf(),
            source,
        })?;
    let mut out = TriMesh::default();
    for m in &scene.meshes {
        let base = out.vertices.len();
        let count = m.vertices.len();
        out.vertices.extend(m.vertices.iter().map(|v| {
            [
                f64::from(v[0]) * scale[0],
                f64::from(v[1]) * scale[1],
                f64::from(v[2]) * scale[2],
            ]
        }));
        for f in &m.faces {
            if let Some(&index) = f.iter().find(|&&i| i as usize >= count) {
                return Err(MeshError::BadIndex {
                    path: path.to_path_buf(),
                    index,
                    count,
                });
            }
            out.triangles
                .push([f[0] + base as u32, f[1] + base as u32, f[2] + base as u32]);
        }
    }
    Ok(out)
}

/// Loads the mesh of a [`Shape::Mesh`] from its resolved file; `None` for other shapes.
pub fn load_shape(shape: &Shape) -> Option<Result<TriMesh, MeshError>> {
    match shape {
        Shape::Mesh {
            filename,
            resolved,
            scale,
        } => Some(match resolved {
            Some(p) => load_mesh(p, *scale),
            None => Err(MeshError::NotFound(filename.clone())),
        }),
        _ => None,
    }
}
