//! The triangle mesh every mesh reader produces ([`crate::mesh`] for STL and OBJ,
//! [`crate::collada`] for COLLADA): the lowest layer of mesh loading, importing nothing of the
//! crate, so the readers import it and [`crate::mesh`] imports the readers (never in a loop).

/// A triangle mesh in its shape's frame, scale applied: `vertices[i] = scale .* file_vertex[i]`
/// (metres, as the file's units times the URDF `scale`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise as the file gives them.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.vertices.first()?;
        let mut lo = first;
        let mut hi = first;
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        Some((lo, hi))
    }

    /// The mesh with every vertex multiplied by `scale` per axis.
    pub fn scaled(mut self, scale: [f64; 3]) -> TriMesh {
        if scale != [1.0; 3] {
            for v in &mut self.vertices {
                for k in 0..3 {
                    v[k] *= scale[k];
                }
            }
        }
        self
    }
}
