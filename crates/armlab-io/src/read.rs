//! Whole files read with a size bound, regular files only.

use crate::error::{Error, FileKind, Result};
use std::fs::{File, OpenOptions};
use std::io::Read;
use std::path::Path;

/// Reads the whole file at `path`, at most `max_bytes` bytes long (any bound from 0 to
/// `u64::MAX`; the caller picks one that fits its format, e.g. a few MiB for a URDF).
///
/// Refuses anything that is not a regular file ([`Error::NotRegularFile`]: a folder,
/// `/dev/zero`, a terminal, a FIFO, a socket), looked at both before opening and on the opened
/// file; on Unix the file is opened non-blocking, so a FIFO swapped in between never makes the
/// call wait. Refuses a file whose size is over `max_bytes` ([`Error::TooLarge`]) without
/// reading it, and never reads more than `max_bytes + 1` bytes, so a file that grows while it is
/// read is refused too. Symbolic links are followed. Other failures (missing file, no
/// permission) are [`Error::Read`]; every error names `path`.
pub fn read_bounded(path: impl AsRef<Path>, max_bytes: u64) -> Result<Vec<u8>> {
    let mut r = open_bounded(path, max_bytes)?;
    // The size is a hint (the file may change); the bound on the read is what holds.
    let mut bytes = Vec::with_capacity(usize::try_from(r.size_hint).unwrap_or(0));
    if let Err(error) = r.read_to_end(&mut bytes) {
        return Err(r.error(error));
    }
    Ok(bytes)
}

/// A regular file opened by [`open_bounded`], read as a stream: it yields at most `max_bytes`
/// bytes, and a read past them fails (the file grew, or lied about its size). After a failed
/// read, [`BoundedReader::error`] turns the I/O error into this crate's [`Error`]
/// ([`Error::TooLarge`] when the bound was passed).
#[derive(Debug)]
pub struct BoundedReader {
    file: std::io::Take<File>,
    path: std::path::PathBuf,
    max_bytes: u64,
    got: u64,
    size_hint: u64,
}

impl BoundedReader {
    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether more than `max_bytes` bytes were offered (the read then failed).
    pub fn exceeded(&self) -> bool {
        self.got > self.max_bytes
    }

    /// The crate's error for an I/O error that a read of this file returned:
    /// [`Error::TooLarge`] if the bound was passed, else [`Error::Read`].
    pub fn error(&self, error: std::io::Error) -> Error {
        if self.exceeded() {
            Error::TooLarge {
                path: self.path.clone(),
                size: self.got,
                max_bytes: self.max_bytes,
            }
        } else {
            Error::Read {
                path: self.path.clone(),
                error,
            }
        }
    }
}

impl Read for BoundedReader {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.exceeded() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "the file is larger than its bound",
            ));
        }
        let n = self.file.read(buf)?;
        self.got += n as u64;
        if self.exceeded() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "the file is larger than its bound",
            ));
        }
        Ok(n)
    }
}

/// Opens the file at `path` for a streaming read of at most `max_bytes` bytes, with the checks
/// of [`read_bounded`] (regular files only, looked at before and after opening, non-blocking
/// open, size checked first): for a parser that reads as it goes (`serde_json::from_reader`)
/// so that memory follows what is kept, not the file's size.
pub fn open_bounded(path: impl AsRef<Path>, max_bytes: u64) -> Result<BoundedReader> {
    let path = path.as_ref();
    let fail = |error: std::io::Error| Error::Read {
        path: path.to_path_buf(),
        error,
    };
    let not_regular = |t: std::fs::FileType| Error::NotRegularFile {
        path: path.to_path_buf(),
        kind: FileKind::of(t),
    };
    // Before opening: opening a device or a FIFO can block or have side effects.
    let meta = std::fs::metadata(path).map_err(fail)?;
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    let file = open_nonblocking(path).map_err(fail)?;
    // On the opened file: the path may have been swapped since.
    let meta = file.metadata().map_err(fail)?;
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    if meta.len() > max_bytes {
        return Err(Error::TooLarge {
            path: path.to_path_buf(),
            size: meta.len(),
            max_bytes,
        });
    }
    Ok(BoundedReader {
        file: file.take(max_bytes.saturating_add(1)),
        path: path.to_path_buf(),
        max_bytes,
        got: 0,
        size_hint: meta.len(),
    })
}

/// Reads the whole file at `path` as UTF-8 text, with the checks and bound of
/// [`read_bounded`]; bytes that are not UTF-8 are [`Error::NotUtf8`] (naming the offset of the
/// first bad byte). The one reader of a user's text file (constraint files, trajectories, pose
/// files, URDF).
pub fn read_bounded_text(path: impl AsRef<Path>, max_bytes: u64) -> Result<String> {
    let path = path.as_ref();
    let bytes = read_bounded(path, max_bytes)?;
    String::from_utf8(bytes).map_err(|e| Error::NotUtf8 {
        path: path.to_path_buf(),
        valid_up_to: e.utf8_error().valid_up_to(),
    })
}

/// Opens `path` for reading; on Unix with `O_NONBLOCK`, which makes no difference to reading a
/// regular file but keeps the open of a FIFO from waiting for a writer.
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    let mut opts = OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(libc::O_NONBLOCK);
    }
    opts.open(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_dir::TestDir;

    #[test]
    fn reads_a_file_up_to_the_bound() {
        let d = TestDir::new("bound");
        let p = d.path().join("ten.txt");
        std::fs::write(&p, b"0123456789").unwrap();
        assert_eq!(read_bounded(&p, 10).unwrap(), b"0123456789");
        assert_eq!(read_bounded(&p, u64::MAX).unwrap(), b"0123456789");
        let empty = d.path().join("empty");
        std::fs::write(&empty, b"").unwrap();
        assert_eq!(read_bounded(&empty, 0).unwrap(), b"");
    }

    #[test]
    fn an_over_size_file_is_refused() {
        let d = TestDir::new("over");
        let p = d.path().join("eleven.txt");
        std::fs::write(&p, b"01234567890").unwrap();
        let e = read_bounded(&p, 10).unwrap_err();
        assert!(
            matches!(e, Error::TooLarge { size: 11, max_bytes: 10, ref path } if *path == p),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            format!(
                "cannot read '{}': it has 11 bytes, more than the limit of 10 bytes",
                p.display()
            )
        );
        assert!(matches!(
            read_bounded(&p, 0).unwrap_err(),
            Error::TooLarge { size: 11, .. }
        ));
    }

    /// `/dev/zero` never ends: it is refused before it is opened.
    #[cfg(unix)]
    #[test]
    fn dev_zero_is_refused() {
        let e = read_bounded("/dev/zero", 1 << 20).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotRegularFile {
                    kind: FileKind::CharDevice,
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "cannot read '/dev/zero': it is a character device, not a regular file"
        );
    }

    /// A FIFO with no writer would block a plain open for ever.
    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let d = TestDir::new("fifo");
        let p = d.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&p).status();
        if !matches!(made, Ok(s) if s.success()) {
            eprintln!("skipped: mkfifo is not available");
            return;
        }
        let e = read_bounded(&p, 100).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotRegularFile {
                    kind: FileKind::Fifo,
                    ..
                }
            ),
            "{e:?}"
        );
        // Opened directly (past the first check), the non-blocking open returns at once.
        use std::os::unix::fs::FileTypeExt;
        let f = open_nonblocking(&p).unwrap();
        assert!(f.metadata().unwrap().file_type().is_fifo());
    }

    /// A stream that offers more than the bound (a file that grew after it was measured) is cut
    /// off at `max_bytes + 1` bytes with `TooLarge`; below it, it reads to the end.
    #[test]
    fn a_bounded_stream_stops_past_its_bound() {
        let d = TestDir::new("stream");
        let p = d.path().join("ten.txt");
        std::fs::write(&p, b"0123456789").unwrap();
        let mut r = open_bounded(&p, 10).unwrap();
        let mut s = String::new();
        r.read_to_string(&mut s).unwrap();
        assert_eq!(s, "0123456789");
        assert!(!r.exceeded());
        let mut r = open_bounded(&p, 10).unwrap();
        r.max_bytes = 4; // as if the file had grown past its bound since it was measured
        let mut v = Vec::new();
        let e = r.read_to_end(&mut v).unwrap_err();
        assert!(matches!(r.error(e), Error::TooLarge { max_bytes: 4, .. }));
        assert!(v.len() <= 10);
        assert!(matches!(
            open_bounded(&p, 9).unwrap_err(),
            Error::TooLarge { size: 10, .. }
        ));
        #[cfg(unix)]
        assert!(matches!(
            open_bounded("/dev/zero", 9).unwrap_err(),
            Error::NotRegularFile { .. }
        ));
    }

    #[test]
    fn text_is_read_as_utf8_or_refused_naming_the_offset() {
        let d = TestDir::new("text");
        let p = d.path().join("t.json");
        std::fs::write(&p, "[1, \"é\"]").unwrap();
        assert_eq!(read_bounded_text(&p, 100).unwrap(), "[1, \"é\"]");
        std::fs::write(&p, b"ab\xffcd").unwrap();
        let e = read_bounded_text(&p, 100).unwrap_err();
        assert!(matches!(e, Error::NotUtf8 { valid_up_to: 2, .. }), "{e:?}");
        assert!(e.to_string().contains("offset 2"), "{e}");
        // The checks of read_bounded hold for text too.
        assert!(matches!(
            read_bounded_text(d.path(), 100).unwrap_err(),
            Error::NotRegularFile { .. }
        ));
        #[cfg(unix)]
        assert!(matches!(
            read_bounded_text("/dev/zero", 100).unwrap_err(),
            Error::NotRegularFile { .. }
        ));
    }

    #[test]
    fn a_folder_and_a_missing_file_are_refused_by_name() {
        let d = TestDir::new("folder");
        let e = read_bounded(d.path(), 100).unwrap_err();
        assert!(matches!(
            e,
            Error::NotRegularFile {
                kind: FileKind::Directory,
                ..
            }
        ));
        assert!(e.to_string().contains("it is a folder"), "{e}");
        let missing = d.path().join("missing.urdf");
        let e = read_bounded(&missing, 100).unwrap_err();
        assert!(
            matches!(e, Error::Read { ref error, .. } if error.kind() == std::io::ErrorKind::NotFound)
        );
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!("cannot read '{}': ", missing.display())),
            "{msg}"
        );
        assert!(!msg.contains('\n'));
    }
}
