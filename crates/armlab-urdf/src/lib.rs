//! # armlab-urdf
//!
//! URDF import and export for [`armlab`] (the toolbox's `importrobot` and `exportrobot`).
//!
//! ## Layout
//!
//! The importer works in three stages, each a module:
//!
//! 1. [`parse`]: XML text to the faithful description [`desc::Robot`]: every element as the file
//!    writes it (a missing `<limit>` is `None`, `continuous` stays `continuous`), each with its
//!    line and column. Element-local checks happen here (required attributes, numbers, zero
//!    axis, lower above upper, xacro constructs).
//! 2. [`validate`]: whole-robot checks (unique names, known links, one parent per link, no
//!    cycle, one root), giving the [`validate::Topology`].
//! 3. [`convert`]: the description to an [`armlab::RigidBodyTree`] (the core's editable
//!    description, which compiles to an [`armlab::Model`]); its module docs tabulate the mapping.
//!
//! [`export`] writes a tree back to URDF; [`resolve`] finds `package://` and relative mesh files
//! along a `ROS_PACKAGE_PATH`-style [`SearchPath`] under the file policy (meshes only from the
//! description's directory, its packages and the user's mesh roots; see [`resolve`]); [`mesh`]
//! loads STL, OBJ and DAE meshes for drawing; [`builtin_meshes`] holds the Mover6's meshes,
//! compiled in; [`xacro`] expands `.xacro` / `.urdf.xacro` files in-process (ROS's xacro 2.x
//! language, no ROS needed), which [`import_file`] does for any path ending in `.xacro`.
//!
//! ## Errors and warnings
//!
//! Every error is an [`UrdfError`] naming the file, line, column and element, printed on one line
//! as `FILE:LINE:COLUMN: <ELEMENT>: MESSAGE`; [`UrdfError::kind`] tells which check failed.
//! Warnings (a revolute joint without `<limit>`, a mesh that is not found, ...) come back in
//! [`Import::warnings`]; none is printed or swallowed by the library.
//!
//! ```
//! use armlab_urdf::{import_str, ImportOptions};
//! let urdf = r#"<robot name="r">
//!   <link name="base"/>
//!   <link name="arm"/>
//!   <joint name="j" type="continuous">
//!     <parent link="base"/><child link="arm"/>
//!     <origin xyz="0 0 0.5"/><axis xyz="0 0 2"/>
//!   </joint>
//! </robot>"#;
//! let imp = import_str(urdf, &ImportOptions::default()).unwrap();
//! let model = imp.tree.compile().unwrap();
//! assert_eq!(model.upper_limits()[0], f64::INFINITY);
//! // The axis is normalised.
//! assert_eq!(imp.tree.body("arm").unwrap().joint().axis().unwrap().z, 1.0);
//!
//! let err = import_str("<robot name=\"r\">\n  <link/>\n</robot>", &ImportOptions::default())
//!     .unwrap_err();
//! assert_eq!((err.line(), err.column()), (2, 3));
//! assert_eq!(err.to_string(), "<string>:2:3: <link>: missing required attribute 'name'");
//! ```

pub mod builtin_meshes;
pub mod collada;
pub mod convert;
pub mod desc;
pub mod error;
pub mod export;
pub mod load;
pub mod mesh;
pub mod parse;
mod pos;
pub mod resolve;
pub mod scene;
pub mod srdf;
mod trimesh;
pub mod validate;
pub mod xacro;

pub use error::{ErrorKind, Pos, Result, UrdfError, Warning};
pub use export::{to_urdf_string, Exported};
pub use mesh::{load_builtin, load_mesh, load_shape, read_bounded, MeshError, TriMesh};
pub use parse::parse_str;
pub use resolve::{Refusal, SearchPath, MAX_MESH_BYTES};

use armlab::RigidBodyTree;
use std::path::Path;

/// Import options.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// Where `package://` meshes are looked for. [`import_file`] sets
    /// [`SearchPath::base_dir`] to the file's directory when it is `None`.
    pub search_path: SearchPath,
    /// The name used for the source in errors of [`import_str`] (default `<string>`).
    pub source_name: Option<String>,
}

impl ImportOptions {
    /// Options whose search path is `ROS_PACKAGE_PATH`.
    pub fn from_env() -> Self {
        ImportOptions {
            search_path: SearchPath::from_env(),
            source_name: None,
        }
    }
}

/// A successful import.
#[derive(Debug, Clone)]
pub struct Import {
    /// The faithful description.
    pub robot: desc::Robot,
    /// The tree (its base is the URDF's root link).
    pub tree: RigidBodyTree,
    /// What the importer accepted but you should know, in file order.
    pub warnings: Vec<Warning>,
}

fn import_named(text: &str, file: &str, search: &SearchPath) -> Result<Import> {
    let (robot, mut warnings) = parse::parse_str(text, file)?;
    let topo = validate::validate(&robot, file)?;
    let tree = convert::to_tree(&robot, &topo, file, search, &mut warnings)?;
    warnings.sort_by_key(|w| w.pos);
    Ok(Import {
        robot,
        tree,
        warnings,
    })
}

/// Imports URDF text: parse, validate, convert.
pub fn import_str(text: &str, opts: &ImportOptions) -> Result<Import> {
    let name = opts.source_name.as_deref().unwrap_or("<string>");
    import_named(text, name, &opts.search_path)
}

/// Reads a URDF file's text: at most [`parse::MAX_URDF_BYTES`] bytes, only a regular file
/// (not a folder, a device such as `/dev/zero`, a FIFO or a socket) or, for the path `-`, the
/// standard input; the text must be UTF-8 (an error gives the line, column and byte offset of
/// the first invalid byte).
pub fn read_urdf_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let file = path.display().to_string();
    let io_err = |m: String| UrdfError::new(&file, Pos::default(), "", ErrorKind::Io(m));
    let too_large = |n: u64| {
        UrdfError::new(
            &file,
            Pos::default(),
            "",
            ErrorKind::Limit {
                what: format!("file size {n} bytes"),
                limit: parse::MAX_URDF_BYTES,
            },
        )
    };
    let bytes = if path.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::stdin()
            .lock()
            .take(parse::MAX_URDF_BYTES + 1)
            .read_to_end(&mut b)
            .map_err(|e| io_err(e.to_string()))?;
        if b.len() as u64 > parse::MAX_URDF_BYTES {
            return Err(too_large(b.len() as u64));
        }
        b
    } else {
        // Refuse an oversize regular file by its size, before reading.
        if let Ok(m) = std::fs::metadata(path) {
            if m.is_file() && m.len() > parse::MAX_URDF_BYTES {
                return Err(too_large(m.len()));
            }
        }
        mesh::read_bounded(path, parse::MAX_URDF_BYTES).map_err(|e| {
            if e.kind() == std::io::ErrorKind::InvalidData {
                too_large(parse::MAX_URDF_BYTES + 1)
            } else {
                io_err(e.to_string())
            }
        })?
    };
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        // The valid prefix is UTF-8, so its line index gives the position.
        let prefix = std::str::from_utf8(&bytes[..at]).unwrap_or("");
        let pos = pos::LineIndex::new(prefix).pos(at);
        UrdfError::new(&file, pos, "", ErrorKind::NotUtf8(at))
    })
}

/// Imports a URDF file (read by [`read_urdf_text`]: bounded, regular files or `-` for the
/// standard input). Relative mesh paths resolve against the file's directory unless the
/// options give another base directory. A path ending in `.xacro` is expanded first (with no
/// `$(arg)` values; see [`import_xacro_file`] to give some).
pub fn import_file(path: impl AsRef<Path>, opts: &ImportOptions) -> Result<Import> {
    let path = path.as_ref();
    if xacro::is_xacro_path(path) {
        return import_xacro_file(path, opts, &xacro::XacroOptions::default());
    }
    let file = path.display().to_string();
    let text = read_urdf_text(path)?;
    let mut search = opts.search_path.clone();
    if search.base_dir.is_none() {
        search.base_dir = path.parent().map(Path::to_path_buf);
    }
    import_named(&text, &file, &search)
}

/// Expands a xacro file ([`xacro::expand_file`], whatever its extension) and imports the result.
/// Errors and warnings name the xacro file, line and column where the element was written
/// (and, for errors, the macro calls and includes that led there). `package://` meshes resolve
/// along the options' search path plus the file's own package.
pub fn import_xacro_file(
    path: impl AsRef<Path>,
    opts: &ImportOptions,
    xopts: &xacro::XacroOptions,
) -> Result<Import> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let search = xacro::with_own_package(&opts.search_path, path);
    let exp = xacro::expand_file(path, &search, xopts)?;
    let mut imp = import_named(&exp.urdf, &file, &search).map_err(|e| exp.relocate(e))?;
    for w in &mut imp.warnings {
        exp.relocate_warning(w, &file);
    }
    let mut warnings = exp.warnings.clone();
    warnings.append(&mut imp.warnings);
    imp.warnings = warnings;
    Ok(imp)
}

/// Expands xacro text ([`xacro::expand_str`]) and imports the result.
pub fn import_xacro_str(
    text: &str,
    opts: &ImportOptions,
    xopts: &xacro::XacroOptions,
) -> Result<Import> {
    let name = opts.source_name.as_deref().unwrap_or("<string>");
    let exp = xacro::expand_str(text, name, &opts.search_path, xopts)?;
    let mut imp = import_named(&exp.urdf, name, &opts.search_path).map_err(|e| exp.relocate(e))?;
    for w in &mut imp.warnings {
        exp.relocate_warning(w, name);
    }
    let mut warnings = exp.warnings.clone();
    warnings.append(&mut imp.warnings);
    imp.warnings = warnings;
    Ok(imp)
}
