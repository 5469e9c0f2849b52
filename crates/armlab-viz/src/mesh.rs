//! A small STL reader (binary and ASCII) for visual meshes.

use crate::error::{Result, VizError};
use nalgebra::Vector3;
use std::path::Path;

/// Reads the triangles of an STL file, vertices in the file's units. Other mesh formats
/// (`.dae`, `.obj`) are reported as an error that names the file.
pub fn load_stl(path: &Path) -> Result<Vec<[Vector3<f64>; 3]>> {
    let bad = |reason: String| VizError::Mesh {
        path: path.to_path_buf(),
        reason,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext != "stl" {
        return Err(bad(format!(
            "only STL meshes are drawn, not '.{ext}' files"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
    parse_stl(&bytes).map_err(bad)
}

/// Parses STL bytes: binary when the size matches the binary layout
/// (80-byte header, u32 count, 50 bytes per triangle), ASCII otherwise.
pub fn parse_stl(bytes: &[u8]) -> std::result::Result<Vec<[Vector3<f64>; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len()) {
            let f = |o: usize| {
                f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
            };
            let mut out = Vec::with_capacity(n);
            for t in 0..n {
                let base = 84 + 50 * t + 12;
                let v = |k: usize| {
                    let o = base + 12 * k;
                    Vector3::new(f(o), f(o + 4), f(o + 8))
                };
                out.push([v(0), v(1), v(2)]);
            }
            return Ok(out);
        }
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| "neither a binary STL (size mismatch) nor ASCII text".to_string())?;
    if !text.trim_start().starts_with("solid") {
        return Err("neither a binary STL (size mismatch) nor an ASCII STL ('solid ...')".into());
    }
    let mut out = Vec::new();
    let mut cur: Vec<Vector3<f64>> = Vec::with_capacity(3);
    for (lineno, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("vertex") => {
                let xyz: std::result::Result<Vec<f64>, _> = it.map(str::parse::<f64>).collect();
                match xyz {
                    Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                        cur.push(Vector3::new(v[0], v[1], v[2]))
                    }
                    _ => return Err(format!("line {}: bad vertex '{}'", lineno + 1, line.trim())),
                }
            }
            Some("endfacet") => {
                if cur.len() != 3 {
                    return Err(format!(
                        "line {}: a facet has {} vertices, expected 3",
                        lineno + 1,
                        cur.len()
                    ));
                }
                out.push([cur[0], cur[1], cur[2]]);
                cur.clear();
            }
            _ => {}
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_agree() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let a = parse_stl(ascii.as_bytes()).unwrap();
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&1u32.to_le_bytes());
        for v in [[0f32, 0., 1.], [0., 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            for x in v {
                bin.extend_from_slice(&x.to_le_bytes());
            }
        }
        bin.extend_from_slice(&[0, 0]);
        let b = parse_stl(&bin).unwrap();
        assert_eq!(a, b);
        assert_eq!(a[0][1], Vector3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn bad_files_say_why() {
        assert!(parse_stl(b"hello").unwrap_err().contains("ASCII STL"));
        let e = parse_stl(b"solid x\nvertex 1 2\nendfacet\n").unwrap_err();
        assert!(e.starts_with("line 2"), "{e}");
        let e = load_stl(Path::new("/nonexistent/part.dae")).unwrap_err();
        assert!(e.to_string().contains("only STL"));
    }
}
