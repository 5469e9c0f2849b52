//! COLLADA (`.dae`) geometry, read with `roxmltree`: the triangles of every geometry the
//! visual scene instantiates, placed by the node tree, in metres.
//!
//! What is read, as ROS's RViz reads it:
//! - `<asset><unit meter>` scales the whole scene (default 1);
//! - `<asset><up_axis>` is **ignored**: files that say `Y_UP` but hold Z-up data (CPR's Mover6
//!   meshes) must stand the way their data says, as RViz draws them;
//! - `<node>` transforms `matrix` (row-major), `translate`, `rotate` (axis, degrees) and `scale`
//!   compose in document order and down the node tree (`parent * child`); `instance_node`
//!   references are followed (at most [`MAX_NODE_DEPTH`] deep, so a cycle is an error);
//! - `<mesh>` primitives `triangles`, `polylist` and `polygons` (fanned into triangles), their
//!   `VERTEX` input through `<vertices>` to the `POSITION` source (`float_array` with its
//!   accessor's `stride` and `offset`); lines, strips, fans and other inputs are not drawn.
//!
//! Without a visual scene, every geometry of `library_geometries` is read in place. Counts in the
//! file are never trusted: every index is checked against the data it indexes. `lookat` and
//! `skew` are refused with an error naming them.
//!
//! Why not `mesh-loader`'s COLLADA reader (the STL and OBJ reader here): it composes node
//! transforms child first (`child * parent * unit`), so a translated child of a rotated node,
//! or any translation under a `<unit>`, lands in the wrong place (see the test
//! `collada_units_and_node_transforms_apply_and_up_axis_does_not`).

use crate::trimesh::TriMesh;
use nalgebra::{Matrix4, Rotation3, Unit, Vector3};
use roxmltree::Node;
use std::collections::HashMap;

/// How deep nodes may nest (through `instance_node` as well).
pub const MAX_NODE_DEPTH: usize = 64;

type R<T> = std::result::Result<T, String>;

/// A geometry's positions (file units) and triangles (indices into them).
type Geom = (Vec<[f64; 3]>, Vec<[u32; 3]>);

fn floats(text: &str, what: &str) -> R<Vec<f64>> {
    text.split_ascii_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("<{what}> has a value that is not a finite number: '{t}'"))
        })
        .collect()
}

fn indices(text: &str, what: &str) -> R<Vec<u32>> {
    text.split_ascii_whitespace()
        .map(|t| {
            t.parse::<u32>()
                .map_err(|_| format!("<{what}> has an index that is not a whole number: '{t}'"))
        })
        .collect()
}

fn children<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(move |c| c.has_tag_name(name))
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> Option<Node<'a, 'i>> {
    children(n, name).next()
}

/// The element a `#id` URL names.
fn by_url<'a, 'i>(ids: &HashMap<&str, Node<'a, 'i>>, url: Option<&str>) -> R<Node<'a, 'i>> {
    let url = url.ok_or("a reference without a URL")?;
    let id = url
        .strip_prefix('#')
        .ok_or_else(|| format!("reference '{url}' is not local ('#id')"))?;
    ids.get(id)
        .copied()
        .ok_or_else(|| format!("reference '{url}' names no element"))
}

/// The positions of a `<source>`: its `float_array` read through its accessor.
fn positions(source: Node) -> R<Vec<[f64; 3]>> {
    let array = child(source, "float_array").ok_or("a position source without <float_array>")?;
    let vals = floats(array.text().unwrap_or(""), "float_array")?;
    let accessor = child(source, "technique_common").and_then(|t| child(t, "accessor"));
    let attr = |name: &str, default: usize| -> R<usize> {
        match accessor.and_then(|a| a.attribute(name)) {
            Some(v) => v
                .parse()
                .map_err(|_| format!("<accessor> {name} '{v}' is not a whole number")),
            None => Ok(default),
        }
    };
    let stride = attr("stride", 3)?.max(3);
    let offset = attr("offset", 0)?;
    let available = vals.len().saturating_sub(offset) / stride;
    let count = attr("count", available)?.min(available);
    Ok((0..count)
        .map(|i| {
            let b = offset + i * stride;
            [vals[b], vals[b + 1], vals[b + 2]]
        })
        .collect())
}

/// The positions and triangles of a `<geometry>` (nothing for non-mesh geometry).
fn geometry(g: Node, ids: &HashMap<&str, Node>) -> R<Geom> {
    let Some(mesh) = child(g, "mesh") else {
        return Ok((Vec::new(), Vec::new()));
    };
    let vertices = child(mesh, "vertices").ok_or("a <mesh> without <vertices>")?;
    let pos_input = children(vertices, "input")
        .find(|i| i.attribute("semantic") == Some("POSITION"))
        .ok_or("<vertices> without a POSITION input")?;
    let pos = positions(by_url(ids, pos_input.attribute("source"))?)?;
    let mut tris = Vec::new();
    for prim in mesh.children().filter(|c| c.is_element()) {
        let name = prim.tag_name().name();
        if !matches!(name, "triangles" | "polylist" | "polygons") {
            continue;
        }
        let mut stride = 1;
        let mut vtx = None;
        for i in children(prim, "input") {
            let off: usize =
                i.attribute("offset").unwrap_or("0").parse().map_err(|_| {
                    format!("<{name}> has an input offset that is not a whole number")
                })?;
            stride = stride.max(off + 1);
            if i.attribute("semantic") == Some("VERTEX") {
                vtx = Some(off);
            }
        }
        let vo = vtx.ok_or_else(|| format!("<{name}> without a VERTEX input"))?;
        let corner = |p: &[u32], k: usize| -> R<u32> {
            let v = *p
                .get(k * stride + vo)
                .ok_or_else(|| format!("<{name}> has fewer indices than it uses"))?;
            if v as usize >= pos.len() {
                return Err(format!(
                    "<{name}> refers to vertex {v}, but there are {} vertices",
                    pos.len()
                ));
            }
            Ok(v)
        };
        // Fans (k0, k, k+1) over polygons of `n` corners starting at corner `first`.
        let mut fan = |p: &[u32], first: usize, n: usize| -> R<()> {
            for k in 1..n.saturating_sub(1) {
                tris.push([
                    corner(p, first)?,
                    corner(p, first + k)?,
                    corner(p, first + k + 1)?,
                ]);
            }
            Ok(())
        };
        match name {
            "triangles" => {
                for p in children(prim, "p") {
                    let p = indices(p.text().unwrap_or(""), "p")?;
                    for t in 0..p.len() / (3 * stride) {
                        fan(&p, 3 * t, 3)?;
                    }
                }
            }
            "polylist" => {
                let vcount = child(prim, "vcount")
                    .map(|v| indices(v.text().unwrap_or(""), "vcount"))
                    .transpose()?
                    .unwrap_or_default();
                let p = child(prim, "p")
                    .map(|p| indices(p.text().unwrap_or(""), "p"))
                    .transpose()?
                    .unwrap_or_default();
                let mut first = 0;
                for n in vcount {
                    fan(&p, first, n as usize)?;
                    first += n as usize;
                }
            }
            _ => {
                for p in children(prim, "p") {
                    let p = indices(p.text().unwrap_or(""), "p")?;
                    fan(&p, 0, p.len() / stride)?;
                }
            }
        }
    }
    Ok((pos, tris))
}

/// A node's own transform: its transform children, composed in document order.
fn local_transform(node: Node) -> R<Matrix4<f64>> {
    let mut m = Matrix4::identity();
    for c in node.children().filter(|c| c.is_element()) {
        let name = c.tag_name().name();
        let want = match name {
            "matrix" => 16,
            "translate" | "scale" => 3,
            "rotate" => 4,
            "lookat" | "skew" => return Err(format!("<{name}> transforms are not supported")),
            _ => continue,
        };
        let v = floats(c.text().unwrap_or(""), name)?;
        if v.len() != want {
            return Err(format!("<{name}> needs {want} numbers, got {}", v.len()));
        }
        let t = match name {
            "matrix" => Matrix4::from_row_slice(&v),
            "translate" => Matrix4::new_translation(&Vector3::new(v[0], v[1], v[2])),
            "scale" => Matrix4::new_nonuniform_scaling(&Vector3::new(v[0], v[1], v[2])),
            _ => {
                let axis = Vector3::new(v[0], v[1], v[2]);
                if axis.norm() == 0.0 {
                    Matrix4::identity()
                } else {
                    Rotation3::from_axis_angle(&Unit::new_normalize(axis), v[3].to_radians())
                        .to_homogeneous()
                }
            }
        };
        m *= t;
    }
    Ok(m)
}

/// Appends what `node` and its children draw, placed by `parent * local`.
fn walk(
    node: Node,
    parent: &Matrix4<f64>,
    depth: usize,
    ids: &HashMap<&str, Node>,
    cache: &mut HashMap<String, Geom>,
    out: &mut TriMesh,
) -> R<()> {
    if depth > MAX_NODE_DEPTH {
        return Err(format!(
            "nodes nest deeper than {MAX_NODE_DEPTH} (a cycle?)"
        ));
    }
    let m = parent * local_transform(node)?;
    for c in node.children().filter(|c| c.is_element()) {
        match c.tag_name().name() {
            "instance_geometry" => {
                let url = c.attribute("url").unwrap_or("");
                if !cache.contains_key(url) {
                    let g = by_url(ids, Some(url))?;
                    cache.insert(url.to_string(), geometry(g, ids)?);
                }
                let (pos, tris) = &cache[url];
                let base = out.vertices.len() as u32;
                out.vertices.extend(pos.iter().map(|p| {
                    let w = m.transform_point(&nalgebra::Point3::new(p[0], p[1], p[2]));
                    [w.x, w.y, w.z]
                }));
                out.triangles
                    .extend(tris.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
            }
            "instance_node" => walk(
                by_url(ids, c.attribute("url"))?,
                &m,
                depth + 1,
                ids,
                cache,
                out,
            )?,
            "node" => walk(c, &m, depth + 1, ids, cache, out)?,
            _ => {}
        }
    }
    Ok(())
}

/// Reads the triangles of a COLLADA document, in metres (see the module documentation).
pub fn parse_collada(text: &str) -> Result<TriMesh, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not COLLADA XML: {e}"))?;
    let root = doc.root_element();
    if !root.has_tag_name("COLLADA") {
        return Err(format!(
            "the root element is <{}>, not <COLLADA>",
            root.tag_name().name()
        ));
    }
    let unit = match child(root, "asset")
        .and_then(|a| child(a, "unit"))
        .and_then(|u| u.attribute("meter"))
    {
        Some(v) => v
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|u| u.is_finite() && *u > 0.0)
            .ok_or_else(|| format!("<unit meter=\"{v}\"> is not a positive number"))?,
        None => 1.0,
    };
    let ids: HashMap<&str, Node> = doc
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n)))
        .collect();
    let scale = Matrix4::new_scaling(unit);
    let mut out = TriMesh::default();
    let mut cache = HashMap::new();
    let scene = child(root, "scene").and_then(|s| child(s, "instance_visual_scene"));
    match scene {
        Some(s) => {
            let vs = by_url(&ids, s.attribute("url"))?;
            for n in children(vs, "node") {
                walk(n, &scale, 1, &ids, &mut cache, &mut out)?;
            }
        }
        None => {
            for lib in children(root, "library_geometries") {
                for g in children(lib, "geometry") {
                    let (pos, tris) = geometry(g, &ids)?;
                    let base = out.vertices.len() as u32;
                    out.vertices
                        .extend(pos.iter().map(|p| [p[0] * unit, p[1] * unit, p[2] * unit]));
                    out.triangles
                        .extend(tris.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
                }
            }
        }
    }
    Ok(out)
}
