//! Writing figures: the format from the file name, written to a temporary file beside the
//! target and renamed into place, so a failed write never leaves a half-written figure.

use crate::error::{Result, VizError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// An output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// SVG text.
    Svg,
    /// PNG image.
    Png,
}

impl Format {
    /// The format a file name asks for (`.svg` or `.png`, any case).
    pub fn from_path(path: &Path) -> Result<Format> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(VizError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// Pixels per SVG unit in PNG output.
pub const PNG_SCALE: f32 = 1.5;

/// Renders `svg` in the format `path` names and writes it atomically.
pub fn write_figure(path: &Path, svg: &str) -> Result<Format> {
    let format = Format::from_path(path)?;
    let bytes = match format {
        Format::Svg => svg.as_bytes().to_vec(),
        Format::Png => crate::png::svg_to_png(svg, PNG_SCALE)?,
    };
    write_atomic(path, &bytes)?;
    Ok(format)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |error: std::io::Error| VizError::Write {
        path: path.to_path_buf(),
        error,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| err(std::io::Error::other("no file name")))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_from_extension() {
        assert_eq!(
            Format::from_path(Path::new("a/b.SVG")).unwrap(),
            Format::Svg
        );
        assert_eq!(Format::from_path(Path::new("b.png")).unwrap(), Format::Png);
        assert!(Format::from_path(Path::new("b.jpg")).is_err());
        assert!(Format::from_path(Path::new("b")).is_err());
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("armlab-viz-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A directory where the file should go: the rename fails, the temp file is removed.
        let target = dir.join("fig.svg");
        std::fs::create_dir_all(target.join("blocker")).unwrap();
        assert!(write_atomic(&target, b"<svg/>").is_err());
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "only the blocking directory is left");
        std::fs::remove_dir_all(&dir).unwrap();
        // Missing folder: an error naming the file.
        let e = write_atomic(Path::new("/nonexistent-dir/x.svg"), b"").unwrap_err();
        assert!(e
            .to_string()
            .starts_with("cannot write '/nonexistent-dir/x.svg'"));
    }
}
