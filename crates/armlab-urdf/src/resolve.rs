//! Resolving mesh file names (`package://`, `file://`, absolute and relative paths) under the
//! file policy: a description may only make armlab read files from the places it is allowed to.
//!
//! ## The policy
//!
//! A mesh (or texture) file named by a description is read only if, **after every symbolic link
//! is resolved** ([`std::fs::canonicalize`]), it lies inside one of
//!
//! 1. the description's own directory ([`SearchPath::base_dir`], the URDF file's folder);
//! 2. for `package://NAME/...`, the package directory `NAME` found on the search path
//!    ([`SearchPath::dirs`], `ROS_PACKAGE_PATH` and `--package-path`); absolute and `file://`
//!    names may also point anywhere inside a search-path directory;
//! 3. a directory the user names ([`SearchPath::mesh_roots`], `--mesh-root DIR`).
//!
//! Relative names are looked up in the description's directory (the result may lie in it or in a
//! mesh root: `../meshes/x.stl` is allowed once that folder is a mesh root), then in each mesh
//! root.
//! Everything else (an absolute path elsewhere such as `/etc/shadow` or `/proc/self/environ`,
//! `../../../../etc/passwd`, `file:///...` outside those directories, `package://` names that
//! climb out of their package, other URI schemes) is refused with [`Refusal::NotAllowed`],
//! whose message is the same whether the path exists or not, so a warning never tells what is
//! on the machine. Inside an allowed directory, only regular files of at most
//! [`MAX_MESH_BYTES`] are accepted ([`Refusal::NotRegular`], [`Refusal::TooLarge`]); FIFOs,
//! devices and directories are never opened.

use std::path::{Path, PathBuf};

/// The largest mesh file armlab reads, in bytes (64 MiB). Larger files are refused before they
/// are opened (and a file that grows past it while being read is refused too).
pub const MAX_MESH_BYTES: u64 = 64 * 1024 * 1024;

/// Where mesh files may be read from: `package://NAME/...` URIs are looked up following the
/// `ROS_PACKAGE_PATH` convention (a list of directories, each either a package itself, a
/// directory named `NAME`, or a directory that holds packages at any depth up to four, a
/// directory named `NAME`, preferably with a `package.xml`); relative file names are relative
/// to the description's directory, then to each mesh root. See the module documentation for
/// the policy.
///
/// Packages named explicitly (`--package NAME=DIR` on the command line,
/// [`SearchPath::add_package`]) are found first, before any directory is searched.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SearchPath {
    /// The package directories, searched in order.
    pub dirs: Vec<PathBuf>,
    /// The description's own directory (relative file names are resolved against it). `None`
    /// for a description given as a string: then relative names resolve only in mesh roots.
    pub base_dir: Option<PathBuf>,
    /// Packages given by name and directory, looked up before `dirs` (first match wins).
    pub packages: Vec<(String, PathBuf)>,
    /// Directories the user allows meshes to be read from (`--mesh-root DIR`), searched after
    /// `base_dir` for relative names.
    pub mesh_roots: Vec<PathBuf>,
}

/// Why a mesh file name was not resolved to a file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Refusal {
    /// Not found in, or not inside, the places the policy allows. The message does not say
    /// which, so that it does not reveal whether a path outside them exists.
    #[error("mesh '{0}' was not found on the search path")]
    NotAllowed(String),
    /// Inside an allowed directory, but not a regular file (a directory, FIFO, device, ...).
    #[error("mesh '{0}' is not a regular file")]
    NotRegular(String),
    /// Inside an allowed directory, but larger than [`MAX_MESH_BYTES`].
    #[error("mesh '{name}' is {size} bytes, more than the {max} bytes armlab reads")]
    TooLarge {
        /// The file name as written.
        name: String,
        /// Its size in bytes.
        size: u64,
        /// [`MAX_MESH_BYTES`].
        max: u64,
    },
}

/// How deep below a search-path directory packages are looked for.
const MAX_DEPTH: usize = 4;

impl SearchPath {
    /// An empty search path.
    pub fn new() -> Self {
        Self::default()
    }

    /// The directories of the `ROS_PACKAGE_PATH` environment variable (`:`-separated; `;` on
    /// Windows), if set.
    pub fn from_env() -> Self {
        let dirs = std::env::var_os("ROS_PACKAGE_PATH")
            .map(|v| {
                std::env::split_paths(&v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default();
        SearchPath {
            dirs,
            ..SearchPath::default()
        }
    }

    /// Names package `name` as directory `dir` (found before anything on the search path).
    pub fn add_package(&mut self, name: impl Into<String>, dir: impl Into<PathBuf>) -> &mut Self {
        self.packages.push((name.into(), dir.into()));
        self
    }

    /// Adds a package directory at the end.
    pub fn push(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.dirs.push(dir.into());
        self
    }

    /// Adds a mesh root (a directory meshes may be read from) at the end.
    pub fn push_mesh_root(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.mesh_roots.push(dir.into());
        self
    }

    /// Finds package `name`: a package given by [`SearchPath::packages`], else a search-path
    /// directory named `name`, else a directory `name` (with `package.xml` first, then without)
    /// at most four levels below one, else a directory at most four levels below one whose
    /// `package.xml` declares `<name>name</name>`.
    pub fn find_package(&self, name: &str) -> Option<PathBuf> {
        if name.is_empty() || name.contains("..") || name.contains('/') || name.contains('\\') {
            return None;
        }
        if let Some((_, d)) = self.packages.iter().find(|(n, _)| n == name) {
            return Some(d.clone());
        }
        for d in &self.dirs {
            if d.file_name().is_some_and(|f| f == name) && d.is_dir() {
                return Some(d.clone());
            }
        }
        for want_manifest in [true, false] {
            for d in &self.dirs {
                if let Some(p) = find_below(d, name, want_manifest, MAX_DEPTH) {
                    return Some(p);
                }
            }
        }
        self.dirs
            .iter()
            .find_map(|d| find_by_manifest(d, name, MAX_DEPTH))
    }

    /// Resolves a mesh or texture file name to a regular file the policy allows, if it can
    /// (the canonical path, symbolic links resolved). See [`SearchPath::resolve_checked`].
    pub fn resolve(&self, filename: &str) -> Option<PathBuf> {
        self.resolve_checked(filename).ok()
    }

    /// Resolves a mesh or texture file name under the policy of the module documentation:
    /// the canonical path of a regular file of at most [`MAX_MESH_BYTES`] inside an allowed
    /// directory, or why not.
    pub fn resolve_checked(&self, filename: &str) -> Result<PathBuf, Refusal> {
        let refuse = || Refusal::NotAllowed(filename.to_string());
        // (candidate, the directories it may lie in)
        let mut tries: Vec<(PathBuf, Vec<PathBuf>)> = Vec::new();
        if let Some(rest) = filename.strip_prefix("package://") {
            let (pkg, sub) = rest.split_once('/').ok_or_else(refuse)?;
            let dir = self.find_package(pkg).ok_or_else(refuse)?;
            tries.push((dir.join(sub), vec![dir]));
        } else {
            let path = match filename.strip_prefix("file://") {
                // file:///abs/path; file://localhost/abs/path.
                Some(rest) => Path::new(rest.strip_prefix("localhost").unwrap_or(rest)),
                None if filename.contains("://") => return Err(refuse()),
                None => Path::new(filename),
            };
            let mut anywhere: Vec<PathBuf> = self.base_dir.iter().cloned().collect();
            anywhere.extend(self.mesh_roots.iter().cloned());
            if path.is_absolute() {
                // An absolute name (what `$(find pkg)/meshes/x.stl` expands to, or
                // `file://$(find pkg)/..`) may lie inside any allowed folder: the
                // description's, a mesh root, a search-path directory, or a package named
                // explicitly (`--package NAME=DIR`, the file's own package).
                anywhere.extend(self.dirs.iter().cloned());
                anywhere.extend(self.packages.iter().map(|(_, d)| d.clone()));
                tries.push((path.to_path_buf(), anywhere));
            } else {
                // Against the description's directory: inside it or inside a mesh root (so
                // `../meshes/x.stl` is allowed by naming that folder); then in each mesh root.
                if let Some(base) = &self.base_dir {
                    tries.push((base.join(path), anywhere.clone()));
                }
                for root in &self.mesh_roots {
                    tries.push((root.join(path), vec![root.clone()]));
                }
            }
        }
        for (candidate, roots) in tries {
            let Ok(real) = std::fs::canonicalize(&candidate) else {
                continue;
            };
            let inside = roots
                .iter()
                .any(|r| std::fs::canonicalize(r).is_ok_and(|r| real.starts_with(&r) && real != r));
            if !inside {
                continue;
            }
            // Inside an allowed directory: now it may be told what the file is.
            let meta = std::fs::metadata(&real).map_err(|_| refuse())?;
            if !meta.is_file() {
                return Err(Refusal::NotRegular(filename.to_string()));
            }
            if meta.len() > MAX_MESH_BYTES {
                return Err(Refusal::TooLarge {
                    name: filename.to_string(),
                    size: meta.len(),
                    max: MAX_MESH_BYTES,
                });
            }
            return Ok(real);
        }
        Err(refuse())
    }
}

fn find_below(dir: &Path, name: &str, want_manifest: bool, depth: usize) -> Option<PathBuf> {
    let candidate = dir.join(name);
    if candidate.is_dir() && (!want_manifest || candidate.join("package.xml").is_file()) {
        return Some(candidate);
    }
    if depth == 0 {
        return None;
    }
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .collect();
    subdirs.sort();
    subdirs
        .iter()
        .find_map(|s| find_below(s, name, want_manifest, depth - 1))
}

/// The `<name>` a `package.xml` declares.
pub(crate) fn manifest_name(package_xml: &Path) -> Option<String> {
    let meta = std::fs::metadata(package_xml).ok()?;
    if !meta.is_file() || meta.len() > 1 << 20 {
        return None;
    }
    let text = std::fs::read_to_string(package_xml).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = start + text[start..].find("</name>")?;
    let name = text[start..end].trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// The package a file belongs to: the nearest ancestor directory (at most 16 levels up) with a
/// `package.xml`, and the name it declares (the directory's name if it declares none).
pub fn own_package(file: &Path) -> Option<(String, PathBuf)> {
    let start = std::fs::canonicalize(file).ok()?;
    let mut dir = start.parent();
    for _ in 0..16 {
        let d = dir?;
        let manifest = d.join("package.xml");
        if manifest.is_file() {
            let name = manifest_name(&manifest)
                .or_else(|| d.file_name().map(|f| f.to_string_lossy().into_owned()))?;
            return Some((name, d.to_path_buf()));
        }
        dir = d.parent();
    }
    None
}

fn find_by_manifest(dir: &Path, name: &str, depth: usize) -> Option<PathBuf> {
    let manifest = dir.join("package.xml");
    if manifest.is_file() && manifest_name(&manifest).as_deref() == Some(name) {
        return Some(dir.to_path_buf());
    }
    if depth == 0 {
        return None;
    }
    let mut subdirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .collect();
    subdirs.sort();
    subdirs
        .iter()
        .find_map(|s| find_by_manifest(s, name, depth - 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory under the system's temporary folder.
    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("armlab-urdf-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn package_relative_and_file_uris() {
        let root = scratch("resolve");
        let pkg = root.join("ws/src/my_robot");
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::write(pkg.join("package.xml"), "<package/>").unwrap();
        std::fs::write(pkg.join("meshes/a.stl"), "solid a\nendsolid a\n").unwrap();
        let mut sp = SearchPath::new();
        sp.push(root.join("ws"));
        sp.base_dir = Some(pkg.join("meshes"));
        let want = std::fs::canonicalize(pkg.join("meshes/a.stl")).unwrap();
        assert_eq!(
            sp.resolve("package://my_robot/meshes/a.stl"),
            Some(want.clone())
        );
        assert_eq!(sp.resolve("a.stl"), Some(want.clone()));
        assert_eq!(
            sp.resolve(&format!("file://{}", want.display())),
            Some(want)
        );
        assert_eq!(sp.resolve("package://other/meshes/a.stl"), None);
        assert_eq!(sp.resolve("package://my_robot/missing.stl"), None);
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// The set-up of the policy tests: a description directory `robot/` with `ok.stl`, a
    /// package `pkg` on the search path, and a file `outside/secret.stl` beside them.
    struct Layout {
        root: PathBuf,
        sp: SearchPath,
        secret: PathBuf,
    }

    fn layout(tag: &str) -> Layout {
        let root = scratch(tag);
        for d in ["robot/meshes", "share/pkg/meshes", "outside", "extra"] {
            std::fs::create_dir_all(root.join(d)).unwrap();
        }
        std::fs::write(root.join("robot/meshes/ok.stl"), "solid a\nendsolid a\n").unwrap();
        std::fs::write(root.join("share/pkg/package.xml"), "<package/>").unwrap();
        std::fs::write(root.join("share/pkg/meshes/p.stl"), "solid a\nendsolid a\n").unwrap();
        std::fs::write(root.join("extra/e.stl"), "solid a\nendsolid a\n").unwrap();
        let secret = root.join("outside/secret.stl");
        std::fs::write(&secret, "solid s\nendsolid s\n").unwrap();
        let mut sp = SearchPath::new();
        sp.push(root.join("share"));
        sp.base_dir = Some(root.join("robot"));
        Layout { root, sp, secret }
    }

    fn refused(sp: &SearchPath, name: &str) {
        assert_eq!(
            sp.resolve_checked(name),
            Err(Refusal::NotAllowed(name.to_string())),
            "{name}"
        );
        // The warning is the same as for a file that does not exist.
        assert_eq!(
            Refusal::NotAllowed(name.to_string()).to_string(),
            format!("mesh '{name}' was not found on the search path")
        );
    }

    #[test]
    fn allowed_places_resolve() {
        let l = layout("policy-ok");
        let canon = |p: &str| std::fs::canonicalize(l.root.join(p)).unwrap();
        assert_eq!(
            l.sp.resolve("meshes/ok.stl"),
            Some(canon("robot/meshes/ok.stl"))
        );
        assert_eq!(
            l.sp.resolve("package://pkg/meshes/p.stl"),
            Some(canon("share/pkg/meshes/p.stl"))
        );
        // Absolute paths inside the description's directory or a package are fine.
        let abs = canon("robot/meshes/ok.stl");
        assert_eq!(l.sp.resolve(abs.to_str().unwrap()), Some(abs.clone()));
        assert_eq!(
            l.sp.resolve(&format!("file://{}", abs.display())),
            Some(abs)
        );
        // A mesh root opens another directory, for relative and absolute names.
        let mut sp = l.sp.clone();
        assert_eq!(sp.resolve("e.stl"), None);
        sp.push_mesh_root(l.root.join("extra"));
        assert_eq!(sp.resolve("e.stl"), Some(canon("extra/e.stl")));
        let e = canon("extra/e.stl");
        assert_eq!(sp.resolve(e.to_str().unwrap()), Some(e.clone()));
        // `../extra/e.stl` from the description's directory: refused until `extra` is a root.
        assert_eq!(l.sp.resolve("../extra/e.stl"), None);
        assert_eq!(sp.resolve("../extra/e.stl"), Some(e));
        std::fs::remove_dir_all(&l.root).unwrap();
    }

    #[test]
    fn every_class_of_outside_path_is_refused_alike() {
        let l = layout("policy-refused");
        let sp = &l.sp;
        // An existing file outside, and one that does not exist: the same refusal.
        refused(sp, l.secret.to_str().unwrap());
        refused(sp, l.root.join("outside/none.stl").to_str().unwrap());
        // System files, by absolute path, file:// URI and climbing relative path.
        refused(sp, "/etc/shadow");
        refused(sp, "/etc/passwd");
        refused(sp, "/proc/self/environ");
        refused(sp, "/dev/zero");
        refused(sp, "file:///etc/passwd");
        refused(sp, "file://localhost/etc/passwd");
        refused(sp, "../../../../etc/passwd");
        refused(sp, "../outside/secret.stl");
        // Out of a package by `..`, or a package name that is a path.
        refused(sp, "package://pkg/../../outside/secret.stl");
        refused(sp, "package://../outside/secret.stl");
        refused(sp, "package://pkg");
        // Other schemes.
        refused(sp, "http://127.0.0.1/x.stl");
        refused(sp, "model://pkg/meshes/p.stl");
        // A symbolic link inside the description's directory that leads outside.
        #[cfg(unix)]
        {
            let link = l.root.join("robot/meshes/link.stl");
            std::os::unix::fs::symlink(&l.secret, &link).unwrap();
            refused(sp, "meshes/link.stl");
            let dir_link = l.root.join("robot/up");
            std::os::unix::fs::symlink(l.root.join("outside"), &dir_link).unwrap();
            refused(sp, "up/secret.stl");
            std::os::unix::fs::symlink("/etc/passwd", l.root.join("robot/pw.stl")).unwrap();
            refused(sp, "pw.stl");
        }
        // No description directory (a URDF given as text): relative names resolve nowhere.
        let mut bare = sp.clone();
        bare.base_dir = None;
        refused(&bare, "meshes/ok.stl");
        std::fs::remove_dir_all(&l.root).unwrap();
    }

    #[test]
    fn only_regular_files_of_bounded_size_inside() {
        let l = layout("policy-kind");
        // A directory.
        assert_eq!(
            l.sp.resolve_checked("meshes"),
            Err(Refusal::NotRegular("meshes".into()))
        );
        // A file over the bound (sparse: no disk used).
        let big = l.root.join("robot/big.stl");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_MESH_BYTES + 1).unwrap();
        assert_eq!(
            l.sp.resolve_checked("big.stl"),
            Err(Refusal::TooLarge {
                name: "big.stl".into(),
                size: MAX_MESH_BYTES + 1,
                max: MAX_MESH_BYTES
            })
        );
        // A FIFO is refused without being opened (opening one would block).
        #[cfg(unix)]
        if std::process::Command::new("mkfifo")
            .arg(l.root.join("robot/fifo.stl"))
            .status()
            .is_ok_and(|s| s.success())
        {
            assert_eq!(
                l.sp.resolve_checked("fifo.stl"),
                Err(Refusal::NotRegular("fifo.stl".into()))
            );
            let e = crate::mesh::read_bounded(&l.root.join("robot/fifo.stl"), 10).unwrap_err();
            assert_eq!(e.to_string(), "not a regular file");
        }
        std::fs::remove_dir_all(&l.root).unwrap();
    }
}
