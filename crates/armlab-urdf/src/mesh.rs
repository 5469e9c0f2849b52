//! Loading the meshes a URDF references (STL, OBJ, COLLADA/DAE) as triangle soups for drawing.
//!
//! STL (ASCII and binary) and OBJ are parsed by the `mesh-loader` crate; COLLADA by
//! [`crate::collada`] (XML through `roxmltree`), as ROS's RViz reads it: `<unit meter>` scales
//! the whole scene, `<node>` transforms apply down the node tree, and `<up_axis>` is **ignored**
//! (files that say `Y_UP` but hold Z-up data, such as CPR's Mover6 meshes, stand the right way
//! up). The URDF `scale` multiplies the result.
//!
//! Reading follows the file policy of [`crate::resolve`]: [`read_bounded`] opens only regular
//! files of at most [`MAX_MESH_BYTES`], and no file a mesh names in turn (an OBJ's `mtllib`)
//! is ever read. Meshes compiled into the program ([`crate::builtin_meshes`]) are parsed once
//! and kept.

use crate::builtin_meshes::{builtin_index, BUILTIN_MESHES};
pub use crate::resolve::MAX_MESH_BYTES;
use armlab::Shape;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use crate::trimesh::TriMesh;

/// A mesh that could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The mesh file name was not resolved to a file (not found, or not allowed by the file
    /// policy: the message is the same, see [`crate::resolve`]).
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

/// Reads a whole file of at most `max` bytes through the one bounded reader,
/// [`armlab_io::read_bounded`]: only a regular file is opened (checked before opening, so a
/// FIFO or device is never opened, and again on the open file, opened non-blocking), and a
/// file larger than `max` (or one that grows past it while being read) is an error. The
/// errors keep this function's `std::io::Error` form: `InvalidInput` "not a regular file",
/// `InvalidData` "N bytes, more than MAX", or the I/O error itself.
pub fn read_bounded(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind};
    armlab_io::read_bounded(path, max).map_err(|e| match e {
        armlab_io::Error::NotRegularFile { .. } => {
            Error::new(ErrorKind::InvalidInput, "not a regular file")
        }
        armlab_io::Error::TooLarge { size, .. } => Error::new(
            ErrorKind::InvalidData,
            format!("{size} bytes, more than {max}"),
        ),
        armlab_io::Error::Read { error, .. } => error,
        other => Error::other(other.to_string()),
    })
}

/// The reader `mesh-loader` gets for files a mesh names (an OBJ's material library): none is
/// read, so a mesh cannot make armlab open a file the policy did not allow.
fn refuse_reads(_: &Path) -> std::io::Result<Vec<u8>> {
    Err(std::io::Error::new(
        std::io::ErrorKind::PermissionDenied,
        "files named inside a mesh are not read",
    ))
}

/// Parses mesh bytes (format from `path`'s extension or the content), parts merged, unscaled.
fn parse_mesh(bytes: &[u8], path: &Path) -> Result<TriMesh, MeshError> {
    let load_err = |source| MeshError::Load {
        path: path.to_path_buf(),
        source,
    };
    let is_dae = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"))
        || bytes[..bytes.len().min(1024)]
            .windows(8)
            .any(|w| w == b"<COLLADA");
    if is_dae {
        let text = std::str::from_utf8(bytes).map_err(|_| {
            load_err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "a COLLADA file must be UTF-8",
            ))
        })?;
        return crate::collada::parse_collada(text)
            .map_err(|e| load_err(std::io::Error::new(std::io::ErrorKind::InvalidData, e)));
    }
    let loader = mesh_loader::Loader::default().custom_reader(refuse_reads);
    // mesh-loader has `panic!()`s on some malformed input; a bad file must be an error.
    let scene = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        loader.load_from_slice(bytes, path)
    }))
    .map_err(|_| {
        load_err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "the mesh reader failed on this file",
        ))
    })?
    .map_err(load_err)?;
    let mut out = TriMesh::default();
    for m in &scene.meshes {
        let base = out.vertices.len();
        let count = m.vertices.len();
        out.vertices.extend(
            m.vertices
                .iter()
                .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])]),
        );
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

/// Loads the mesh at `path` (format from the extension or content: STL ASCII or binary, OBJ,
/// DAE), merges its parts into one [`TriMesh`] and multiplies every vertex by `scale`. The file
/// is read with [`read_bounded`] (a regular file of at most [`MAX_MESH_BYTES`]).
pub fn load_mesh(path: &Path, scale: [f64; 3]) -> Result<TriMesh, MeshError> {
    let bytes = read_bounded(path, MAX_MESH_BYTES).map_err(|source| MeshError::Load {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(parse_mesh(&bytes, path)?.scaled(scale))
}

/// A compiled-in mesh ([`crate::builtin_meshes`]) by its URI, parsed on first use and kept,
/// then multiplied by `scale`; `None` if `filename` is not one.
pub fn load_builtin(filename: &str, scale: [f64; 3]) -> Option<Result<TriMesh, MeshError>> {
    static CACHE: [OnceLock<Result<TriMesh, String>>; BUILTIN_MESHES.len()] =
        [const { OnceLock::new() }; BUILTIN_MESHES.len()];
    let i = builtin_index(filename)?;
    let parsed = CACHE[i].get_or_init(|| {
        let (uri, bytes) = BUILTIN_MESHES[i];
        parse_mesh(bytes, Path::new(uri)).map_err(|e| e.to_string())
    });
    Some(match parsed {
        Ok(m) => Ok(m.clone().scaled(scale)),
        Err(e) => Err(MeshError::Load {
            path: PathBuf::from(filename),
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.clone()),
        }),
    })
}

/// Loads the mesh of a [`Shape::Mesh`]: from its resolved file, else from the compiled-in copy
/// when its file name is one's URI; `None` for other shapes.
pub fn load_shape(shape: &Shape) -> Option<Result<TriMesh, MeshError>> {
    match shape {
        Shape::Mesh {
            filename,
            resolved,
            scale,
        } => Some(match resolved {
            Some(p) => load_mesh(p, *scale),
            None => load_builtin(filename, *scale)
                .unwrap_or_else(|| Err(MeshError::NotFound(filename.clone()))),
        }),
        _ => None,
    }
}
