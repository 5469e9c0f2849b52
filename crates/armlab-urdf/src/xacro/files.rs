//! Every file the expander reads goes through [`Access`]: the one place a file-access policy
//! applies. A file may be read only from inside an allowed root (the description's own
//! directory and package, packages named with `--package`, the `ROS_PACKAGE_PATH` directories)
//! and only up to a size bound.
//!
//! A path outside the roots is refused before anything about it is looked up, so the refusal
//! is the same whether it exists or not (`/etc/shadow` and `/etc/nonexistent` alike, optional
//! include or not), and a directory outside is never listed (glob includes). Inside, symbolic
//! links are resolved and the real path must still be inside.

use std::path::{Component, Path, PathBuf};

/// Why a path may not be read.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Refusal {
    /// Outside every allowed root (whether it exists or not): the message names the roots.
    Outside(String),
    /// Inside a root, but there is no such file.
    Missing,
    /// Inside, but not readable as asked (a directory, too large, not UTF-8, ...).
    Other(String),
}

impl Refusal {
    /// The one-line reason.
    pub(crate) fn reason(&self) -> String {
        match self {
            Refusal::Outside(m) | Refusal::Other(m) => m.clone(),
            Refusal::Missing => "no such file".into(),
        }
    }
}

/// The roots files may be read from, and the size bound.
#[derive(Debug, Clone)]
pub(crate) struct Access {
    /// The roots as given (absolute, `.` and `..` removed) and as real paths (symbolic links
    /// resolved), for the check before and after resolving a path's links.
    given: Vec<PathBuf>,
    real: Vec<PathBuf>,
    max_file_bytes: u64,
}

/// `p` made absolute (against the current directory) with `.` and `..` removed, without
/// looking at the file system.
fn lexical(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| PathBuf::from("/"))
            .join(p)
    };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

impl Access {
    /// Allows the given directories (those that exist; symbolic links resolved).
    pub(crate) fn new<'a>(roots: impl IntoIterator<Item = &'a Path>, max_file_bytes: u64) -> Self {
        let mut given: Vec<PathBuf> = Vec::new();
        let mut real: Vec<PathBuf> = Vec::new();
        for r in roots {
            if let Ok(c) = std::fs::canonicalize(r) {
                let g = lexical(r);
                if !given.contains(&g) {
                    given.push(g);
                }
                if !real.contains(&c) {
                    real.push(c);
                }
            }
        }
        Access {
            given,
            real,
            max_file_bytes,
        }
    }

    fn outside(&self) -> Refusal {
        Refusal::Outside(format!(
            "it is outside the directories xacro files may be read from ({})",
            self.real
                .iter()
                .map(|r| r.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }

    /// Whether `path`, as written, lies inside a root (checked before any lookup).
    fn lexically_inside(&self, path: &Path) -> bool {
        let l = lexical(path);
        self.given
            .iter()
            .chain(&self.real)
            .any(|r| l.starts_with(r))
    }

    /// The real path of `path` when it may be read: inside a root as written and, links
    /// resolved, still inside.
    pub(crate) fn check(&self, path: &Path) -> Result<PathBuf, Refusal> {
        if !self.lexically_inside(path) {
            return Err(self.outside());
        }
        let real = match std::fs::canonicalize(path) {
            Ok(r) => r,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Refusal::Missing),
            Err(e) => return Err(Refusal::Other(e.to_string())),
        };
        if !self.real.iter().any(|r| real.starts_with(r)) {
            return Err(self.outside());
        }
        Ok(real)
    }

    /// A directory that may be listed (for a glob include): the same check as a file's.
    pub(crate) fn check_dir(&self, dir: &Path) -> Result<PathBuf, Refusal> {
        self.check(dir)
    }

    /// Reads a UTF-8 text file at its real path (from [`Access::check`]), refusing one larger
    /// than the size bound or than `budget` (what is left of the bytes read in all). The read
    /// stops at the bound.
    pub(crate) fn read_real(&self, real: &Path, budget: u64) -> Result<String, Refusal> {
        use std::io::Read;
        let meta = std::fs::metadata(real).map_err(|e| Refusal::Other(e.to_string()))?;
        if !meta.is_file() {
            return Err(Refusal::Other("it is not a regular file".into()));
        }
        let limit = self.max_file_bytes.min(budget);
        if meta.len() > self.max_file_bytes {
            return Err(Refusal::Other(format!(
                "it has {} bytes, more than the limit of {}",
                meta.len(),
                self.max_file_bytes
            )));
        }
        if meta.len() > budget {
            return Err(Refusal::Other(format!(
                "it has {} bytes, more than the {budget} left of the bytes all files may have",
                meta.len()
            )));
        }
        let f = std::fs::File::open(real).map_err(|e| Refusal::Other(e.to_string()))?;
        let mut buf = Vec::new();
        f.take(limit + 1)
            .read_to_end(&mut buf)
            .map_err(|e| Refusal::Other(e.to_string()))?;
        if buf.len() as u64 > limit {
            return Err(Refusal::Other(format!(
                "it grew past the limit of {limit} bytes while read"
            )));
        }
        String::from_utf8(buf).map_err(|e| Refusal::Other(format!("not UTF-8 text: {e}")))
    }

    /// [`Access::check`] then [`Access::read_real`].
    pub(crate) fn read(&self, path: &Path, budget: u64) -> Result<(PathBuf, String), Refusal> {
        let real = self.check(path)?;
        let text = self.read_real(&real, budget)?;
        Ok((real, text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file outside the roots is refused with the same words whether it exists or not, and
    /// a climbing path or a symbolic link out is refused alike.
    #[test]
    fn outside_is_refused_alike_whether_it_exists_or_not() {
        let dir = std::env::temp_dir().join(format!("armlab-xacro-files-{}", std::process::id()));
        let inner = dir.join("pkg");
        std::fs::create_dir_all(&inner).unwrap();
        std::fs::write(dir.join("secret.xacro"), "<robot/>").unwrap();
        std::fs::write(inner.join("ok.xacro"), "<robot/>").unwrap();
        let a = Access::new([inner.as_path()], 1 << 20);
        let exists = a.check(&dir.join("secret.xacro")).unwrap_err();
        let missing = a.check(&dir.join("nonexistent.xacro")).unwrap_err();
        let climbing = a.check(&inner.join("../secret.xacro")).unwrap_err();
        let climbing_missing = a.check(&inner.join("../nonexistent.xacro")).unwrap_err();
        assert!(matches!(exists, Refusal::Outside(_)));
        assert_eq!(exists, missing);
        assert_eq!(exists, climbing);
        assert_eq!(exists, climbing_missing);
        #[cfg(unix)]
        {
            let link = inner.join("link.xacro");
            let _ = std::fs::remove_file(&link);
            std::os::unix::fs::symlink(dir.join("secret.xacro"), &link).unwrap();
            assert_eq!(a.check(&link).unwrap_err(), exists);
        }
        assert_eq!(a.check(&inner.join("gone.xacro")), Err(Refusal::Missing));
        let (_, text) = a.read(&inner.join("ok.xacro"), 1 << 20).unwrap();
        assert_eq!(text, "<robot/>");
        // The bytes left of the total budget bound a read too.
        assert!(matches!(
            a.read(&inner.join("ok.xacro"), 3),
            Err(Refusal::Other(_))
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
