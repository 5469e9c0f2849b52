//! The one robot loader of every front end (the CLI's ROBOT argument, Python's
//! `armlab.load`, the viewer, the ROS nodes): a built-in name, a URDF file or a xacro file,
//! with the same rules everywhere.
//!
//! | ROBOT | what it is |
//! |---|---|
//! | contains a path separator, or ends in `.urdf` or `.xacro` (any case) | a file: xacro when it ends in `.xacro`, URDF otherwise; `-` alone is a URDF on standard input |
//! | anything else | a built-in robot ([`armlab::robots::BUILTIN_NAMES`]: `mover6`, `lab-task1`) |
//!
//! Packages for `package://NAME/...` and `$(find NAME)` are looked up among
//! [`LoadOptions::packages`] first, then (xacro) the file's own package, then
//! `ROS_PACKAGE_PATH`; meshes are read only from the description's own folder, its packages
//! and [`LoadOptions::mesh_roots`] (the file policy of [`crate::resolve`]).
//!
//! ```
//! use armlab_urdf::load::{load_robot, LoadOptions};
//! let loaded = load_robot("mover6", &LoadOptions::default())?;
//! assert_eq!(loaded.name, "mover6");
//! assert_eq!(loaded.tree.num_bodies(), 6);
//! # Ok::<(), armlab_urdf::load::LoadError>(())
//! ```

use crate::{ImportOptions, SearchPath, UrdfError, Warning};
use armlab::RigidBodyTree;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What went wrong while loading a robot.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read, expanded, parsed, validated or converted (file:line:column).
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// An unknown built-in name, or a description the kinematics core refuses.
    #[error(transparent)]
    Core(#[from] armlab::Error),
    /// A malformed option: `--package NAME=DIR`, `--xacro-arg NAME=VALUE`, `--mesh-root DIR`
    /// (or the same keys from Python).
    #[error("{option}: {message}")]
    Option {
        /// The option, as the CLI spells it.
        option: &'static str,
        /// What is wrong with its value.
        message: String,
    },
}

/// Where a ROBOT string points (see the module's table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotSource<'a> {
    /// A built-in robot's name.
    Builtin(&'a str),
    /// A URDF file (`-`: standard input).
    Urdf(&'a Path),
    /// A xacro file.
    Xacro(&'a Path),
}

impl<'a> RobotSource<'a> {
    /// Classifies a ROBOT string; reads nothing.
    pub fn classify(robot: &'a str) -> Self {
        let path = Path::new(robot);
        let ends = |ext: &str| {
            path.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case(ext))
        };
        if ends("xacro") {
            RobotSource::Xacro(path)
        } else if robot == "-"
            || ends("urdf")
            || robot.contains('/')
            || robot.contains(std::path::MAIN_SEPARATOR)
        {
            RobotSource::Urdf(path)
        } else {
            RobotSource::Builtin(robot)
        }
    }

    /// Whether this names a file (URDF or xacro) rather than a built-in robot.
    pub fn is_file(self) -> bool {
        !matches!(self, RobotSource::Builtin(_))
    }
}

/// How files are looked up: the CLI's `--package`, `--xacro-arg` and `--mesh-root`, Python's
/// `packages=`, `xacro_args=` and `mesh_roots=`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// ROS packages by name, found before the file's own package and `ROS_PACKAGE_PATH`;
    /// each directory exists (checked by [`LoadOptions::add_package`]).
    pub packages: Vec<(String, PathBuf)>,
    /// Values of `$(arg NAME)` in a xacro file, overriding its `xacro:arg` defaults.
    pub xacro_args: BTreeMap<String, String>,
    /// Folders meshes may be read from besides the description's own and its packages'.
    pub mesh_roots: Vec<PathBuf>,
}

fn split_pair<'s>(
    item: &'s str,
    option: &'static str,
    what: &str,
) -> Result<(&'s str, &'s str), LoadError> {
    match item.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim(), v)),
        _ => Err(LoadError::Option {
            option,
            message: format!("'{}' is not {what}", excerpt(item)),
        }),
    }
}

/// At most 80 characters of a user's text, for quoting it in a message.
fn excerpt(s: &str) -> String {
    match s.char_indices().nth(80) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

impl LoadOptions {
    /// Adds a package; the directory must exist.
    pub fn add_package(
        &mut self,
        name: impl Into<String>,
        dir: impl Into<PathBuf>,
    ) -> Result<&mut Self, LoadError> {
        let (name, dir) = (name.into(), dir.into());
        if name.trim().is_empty() {
            return Err(LoadError::Option {
                option: "--package",
                message: "a package name is empty".into(),
            });
        }
        if !dir.is_dir() {
            return Err(LoadError::Option {
                option: "--package",
                message: format!(
                    "{}={}: '{}' is not a directory",
                    excerpt(&name),
                    excerpt(&dir.display().to_string()),
                    excerpt(&dir.display().to_string())
                ),
            });
        }
        self.packages.push((name, dir));
        Ok(self)
    }

    /// Adds a package from the CLI's `NAME=DIR` form.
    pub fn add_package_arg(&mut self, item: &str) -> Result<&mut Self, LoadError> {
        let (name, dir) = split_pair(item, "--package", "NAME=DIR")?;
        self.add_package(name, dir)
    }

    /// Adds a xacro argument from the CLI's `NAME=VALUE` form.
    pub fn add_xacro_arg(&mut self, item: &str) -> Result<&mut Self, LoadError> {
        let (name, value) = split_pair(item, "--xacro-arg", "NAME=VALUE")?;
        self.xacro_args.insert(name.to_string(), value.to_string());
        Ok(self)
    }

    /// The import options: `ROS_PACKAGE_PATH`, then these packages and mesh roots.
    pub fn import_options(&self) -> ImportOptions {
        let mut search = SearchPath::from_env();
        for (name, dir) in &self.packages {
            search.add_package(name.clone(), dir.clone());
        }
        for r in &self.mesh_roots {
            search.push_mesh_root(r.clone());
        }
        ImportOptions {
            search_path: search,
            source_name: None,
        }
    }

    /// The xacro options: these arguments, default limits.
    pub fn xacro_options(&self) -> crate::xacro::XacroOptions {
        crate::xacro::XacroOptions {
            args: self.xacro_args.clone(),
            ..Default::default()
        }
    }
}

/// A loaded robot.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The tree (editable; `compile()` it for the model).
    pub tree: RigidBodyTree,
    /// The robot's name: the built-in name, or the URDF's `<robot name>`.
    pub name: String,
    /// The faithful description, for a file.
    pub description: Option<crate::desc::Robot>,
    /// What the importer accepted but the user should know, in file order.
    pub warnings: Vec<Warning>,
    /// The file, for a file (for prefixing warnings: `FILE:LINE:COL: ...`).
    pub file: Option<PathBuf>,
}

impl Loaded {
    /// The warnings as the lines the front ends print: `FILE:LINE:COLUMN: message` (a
    /// warning from an included xacro file names that file).
    pub fn warning_lines(&self) -> impl Iterator<Item = String> + '_ {
        let file = self
            .file
            .as_ref()
            .map(|f| f.display().to_string())
            .unwrap_or_default();
        self.warnings
            .iter()
            .map(move |w| format!("{}:{w}", w.file.as_deref().unwrap_or(&file)))
    }
}

/// Loads ROBOT: a built-in name, a URDF file or a xacro file (the module's table).
pub fn load_robot(robot: &str, opts: &LoadOptions) -> Result<Loaded, LoadError> {
    let source = RobotSource::classify(robot);
    let imp = match source {
        RobotSource::Builtin(name) => {
            return Ok(Loaded {
                tree: armlab::robots::builtin(name)?,
                name: name.to_string(),
                description: None,
                warnings: Vec::new(),
                file: None,
            })
        }
        RobotSource::Urdf(path) => crate::import_file(path, &opts.import_options())?,
        RobotSource::Xacro(path) => {
            crate::import_xacro_file(path, &opts.import_options(), &opts.xacro_options())?
        }
    };
    let path = match source {
        RobotSource::Urdf(p) | RobotSource::Xacro(p) => p.to_path_buf(),
        RobotSource::Builtin(_) => unreachable!("returned above"),
    };
    Ok(Loaded {
        name: imp.robot.name.clone(),
        tree: imp.tree,
        description: Some(imp.robot),
        warnings: imp.warnings,
        file: Some(path),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_strings_are_classified_by_one_rule() {
        assert_eq!(
            RobotSource::classify("mover6"),
            RobotSource::Builtin("mover6")
        );
        assert_eq!(
            RobotSource::classify("arm.URDF"),
            RobotSource::Urdf(Path::new("arm.URDF"))
        );
        assert_eq!(
            RobotSource::classify("robots/arm"),
            RobotSource::Urdf(Path::new("robots/arm"))
        );
        assert_eq!(
            RobotSource::classify("-"),
            RobotSource::Urdf(Path::new("-"))
        );
        assert_eq!(
            RobotSource::classify("a/b.urdf.xacro"),
            RobotSource::Xacro(Path::new("a/b.urdf.xacro"))
        );
        assert!(!RobotSource::classify("lab-task1").is_file());
    }

    #[test]
    fn malformed_options_are_refused_with_the_option_named() {
        let mut o = LoadOptions::default();
        let e = o.add_package_arg("nopair").unwrap_err().to_string();
        assert!(e.starts_with("--package: 'nopair' is not NAME=DIR"), "{e}");
        let e = o.add_package_arg("p=/no/such/dir").unwrap_err().to_string();
        assert!(e.contains("is not a directory"), "{e}");
        let e = o.add_xacro_arg("=1").unwrap_err().to_string();
        assert!(e.starts_with("--xacro-arg:"), "{e}");
        let long = "x".repeat(10_000);
        let e = o.add_xacro_arg(&long).unwrap_err().to_string();
        assert!(
            e.len() < 200,
            "the message quotes an excerpt: {} bytes",
            e.len()
        );
        o.add_xacro_arg("a=b=c").unwrap();
        assert_eq!(o.xacro_args["a"], "b=c");
    }

    #[test]
    fn an_unknown_name_lists_the_built_in_robots() {
        let e = load_robot("ur5", &LoadOptions::default()).unwrap_err();
        assert!(matches!(e, LoadError::Core(_)));
        assert!(e.to_string().contains("mover6"), "{e}");
    }
}
