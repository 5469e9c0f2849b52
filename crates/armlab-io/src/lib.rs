//! # armlab-io
//!
//! The file operations every armlab crate that writes or reads a user's file shares. No other
//! armlab crate is a dependency: the pictures (`armlab-viz`), the lab report (`armlab-lab`), the
//! URDF export (`armlab export`) and later writers (trajectory CSV) all build on this one.
//!
//! - [`write_atomic`] / [`write_atomic_with`]: a file written whole or not at all. The bytes go
//!   to a temporary file in the target's folder, are flushed to disk (`fsync`), and the temporary
//!   file is renamed over the target. A failed write (full disk, I/O error, a folder where the
//!   file should go, a writer callback that gives up) leaves the previous file as it was, or no
//!   file if there was none, and never a temporary file.
//! - [`read_bounded`]: a whole file read into memory, refusing anything that is not a regular
//!   file (a folder, `/dev/zero`, a FIFO, a socket) and any file larger than a bound the caller
//!   gives, reading at most `max_bytes + 1` bytes, so that a hostile or mistaken path cannot make
//!   the program block or exhaust memory. [`read_bounded_text`] is the same for UTF-8 text.
//!   [`open_bounded`] opens the same files for a streaming parser ([`BoundedReader`]).
//!   Every armlab crate that reads a user's file reads it through these.
//!
//! Errors ([`Error`]) name the file and say why in one line.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("armlab-io-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("note.txt");
//! armlab_io::write_atomic(&path, b"hello").unwrap();
//! assert_eq!(armlab_io::read_bounded(&path, 5).unwrap(), b"hello");
//! let e = armlab_io::read_bounded(&path, 4).unwrap_err();
//! assert!(matches!(e, armlab_io::Error::TooLarge { size: 5, max_bytes: 4, .. }));
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod error;
mod read;
mod write;

pub use error::{Error, FileKind, Result};
pub use read::{open_bounded, read_bounded, read_bounded_text, BoundedReader};
pub use write::{write_atomic, write_atomic_with};

#[cfg(test)]
pub(crate) mod test_dir {
    use std::path::{Path, PathBuf};

    /// A fresh, empty folder under the system's temporary folder, removed on drop.
    pub struct TestDir(PathBuf);

    impl TestDir {
        pub fn new(name: &str) -> Self {
            let d = std::env::temp_dir().join(format!("armlab-io-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&d);
            std::fs::create_dir_all(&d).unwrap();
            TestDir(d)
        }

        pub fn path(&self) -> &Path {
            &self.0
        }

        /// The names in the folder, sorted.
        pub fn entries(&self) -> Vec<String> {
            let mut v: Vec<String> = std::fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
    }

    impl Drop for TestDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
