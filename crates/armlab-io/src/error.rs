//! The one error type of this crate.

use std::fmt;
use std::path::PathBuf;

/// What kind of thing a path names, when it is not a regular file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FileKind {
    /// A folder.
    Directory,
    /// A character device (`/dev/zero`, a terminal).
    CharDevice,
    /// A block device (a disk).
    BlockDevice,
    /// A named pipe.
    Fifo,
    /// A Unix socket.
    Socket,
    /// Anything else that is not a regular file.
    Other,
}

impl fmt::Display for FileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileKind::Directory => "a folder",
            FileKind::CharDevice => "a character device",
            FileKind::BlockDevice => "a block device",
            FileKind::Fifo => "a FIFO (named pipe)",
            FileKind::Socket => "a socket",
            FileKind::Other => "a special file",
        })
    }
}

impl FileKind {
    /// The kind of a non-regular file type.
    pub(crate) fn of(t: std::fs::FileType) -> FileKind {
        if t.is_dir() {
            return FileKind::Directory;
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if t.is_char_device() {
                return FileKind::CharDevice;
            }
            if t.is_block_device() {
                return FileKind::BlockDevice;
            }
            if t.is_fifo() {
                return FileKind::Fifo;
            }
            if t.is_socket() {
                return FileKind::Socket;
            }
        }
        FileKind::Other
    }
}

/// What can go wrong writing or reading a file. Every variant names the file; the I/O error is
/// part of the message, not a [`source`](std::error::Error::source), so a cause chain prints it
/// once.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be written (nothing was replaced).
    #[error("cannot write '{}': {error}", path.display())]
    Write {
        /// The file that was to be written.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The file could not be opened or read.
    #[error("cannot read '{}': {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The path names something other than a regular file.
    #[error("cannot read '{}': it is {kind}, not a regular file", path.display())]
    NotRegularFile {
        /// The path.
        path: PathBuf,
        /// What it is.
        kind: FileKind,
    },
    /// The file is larger than the caller's bound.
    #[error(
        "cannot read '{}': it has {size} bytes, more than the limit of {max_bytes} bytes",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size in bytes, as far as it was looked at: the size the file system reported,
        /// or `max_bytes + 1` if the file grew past the bound while it was read.
        size: u64,
        /// The bound, in bytes.
        max_bytes: u64,
    },
    /// The file was to be text but is not UTF-8.
    #[error(
        "cannot read '{}': it is not UTF-8 text (the first bad byte is at offset {valid_up_to})",
        path.display()
    )]
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// How many bytes from the start are valid UTF-8.
        valid_up_to: usize,
    },
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
