//! CPR's Mover6 meshes as armlab loads them: the compiled-in copies are the shipped files,
//! every triangle the files declare is there, the vertices are the files' millimetres in metres
//! with no up-axis turn, and each link's mesh spans its link as `docs/lab.md` tabulates it.
//! Also COLLADA units and node transforms on a small hand-made file.

use armlab_urdf::builtin_meshes::BUILTIN_MESHES;
use armlab_urdf::{load_builtin, load_mesh, TriMesh};
use std::path::PathBuf;

fn repo_file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn mover6_mesh(i: usize) -> TriMesh {
    load_builtin(BUILTIN_MESHES[i].0, [0.001; 3])
        .expect("a built-in URI")
        .expect("the built-in mesh loads")
}

/// What the file itself says, read with roxmltree (not mesh-loader): the declared triangle
/// count and the bounds of the position array, in millimetres.
fn declared(i: usize) -> (usize, [f64; 3], [f64; 3]) {
    let text =
        std::fs::read_to_string(repo_file(&format!("robots/mover6-meshes/Joint{i}.dae"))).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let count = doc
        .descendants()
        .filter(|n| n.has_tag_name("triangles"))
        .map(|n| n.attribute("count").unwrap().parse::<usize>().unwrap())
        .sum();
    let positions = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("float_array")
                && n.attribute("id")
                    .is_some_and(|id| id.ends_with("positions-array"))
        })
        .unwrap();
    let vals: Vec<f64> = positions
        .text()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in vals.chunks(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (count, lo, hi)
}

#[test]
fn compiled_in_meshes_are_the_shipped_files() {
    for (i, (uri, bytes)) in BUILTIN_MESHES.iter().enumerate() {
        assert_eq!(
            *uri,
            format!("package://cpr_robot/robots/CPRMover6/Joint{i}.dae")
        );
        let file = std::fs::read(repo_file(&format!("robots/mover6-meshes/Joint{i}.dae"))).unwrap();
        assert_eq!(*bytes, &file[..], "Joint{i}.dae");
    }
}

#[test]
fn triangle_counts_and_bounds_are_what_the_files_say() {
    // PROVENANCE.md's table, and the files' own <triangles count>.
    let table = [5400, 5710, 5660, 3322, 1098, 328, 1832];
    for (i, want) in table.iter().enumerate() {
        let m = mover6_mesh(i);
        let (count, lo, hi) = declared(i);
        assert_eq!(count, *want, "Joint{i}.dae declares");
        assert_eq!(m.triangles.len(), count, "Joint{i}.dae loaded");
        // Millimetres to metres, axes unchanged: the file's Y_UP is not applied.
        let (mlo, mhi) = m.bounds().unwrap();
        for k in 0..3 {
            // f32 parsing in the loader: a few 1e-9 m.
            assert!((mlo[k] - lo[k] * 0.001).abs() < 1e-7, "Joint{i} lo[{k}]");
            assert!((mhi[k] - hi[k] * 0.001).abs() < 1e-7, "Joint{i} hi[{k}]");
        }
        // Every triangle indexes a vertex.
        assert!(m
            .triangles
            .iter()
            .all(|t| t.iter().all(|&v| (v as usize) < m.vertices.len())));
    }
}

/// The signed volume of a triangle mesh (positive when the triangles wind counter-clockwise
/// seen from outside, which back-face culling needs).
fn signed_volume(m: &TriMesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| nalgebra::Vector3::from(m.vertices[i as usize]));
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

#[test]
fn each_link_mesh_spans_its_link_in_the_link_frame() {
    // From docs/lab.md: the next joint's origin in each link's frame (m). link6 ends the arm.
    let next_joint: [Option<[f64; 3]>; 7] = [
        Some([0.0, 0.0, 0.130]),  // base_link -> joint1
        Some([0.0, 0.0, 0.0625]), // link1 -> joint2
        Some([0.0, 0.0, 0.190]),  // link2 -> joint3
        Some([-0.06, 0.0, 0.0]),  // link3 -> joint4
        Some([0.0, 0.0, 0.290]),  // link4 -> joint5
        Some([0.0, 0.0, 0.055]),  // link5 -> joint6
        None,
    ];
    for (i, next) in next_joint.iter().enumerate() {
        let m = mover6_mesh(i);
        let (lo, hi) = m.bounds().unwrap();
        let size: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
        // A Mover6 link is centimetres to decimetres across, in metres (not millimetres).
        assert!(size > 0.03 && size < 0.4, "Joint{i}: {size} m across");
        // The link's own origin and the next joint's origin lie in (or within 1 cm of) the
        // link's mesh bounds: the mesh is in the link frame, Z-up, at the right scale.
        let inside = |p: [f64; 3]| (0..3).all(|k| p[k] > lo[k] - 0.01 && p[k] < hi[k] + 0.01);
        assert!(inside([0.0; 3]), "Joint{i}: origin outside {lo:?}..{hi:?}");
        if let Some(p) = next {
            assert!(
                inside(*p),
                "Joint{i}: next joint {p:?} outside {lo:?}..{hi:?}"
            );
        }
        assert!(signed_volume(&m) > 0.0, "Joint{i} winds outward");
    }
    // The base stands on the floor and reaches joint 1 (PROVENANCE: z -5.9 .. 132.1 mm).
    let (lo, hi) = mover6_mesh(0).bounds().unwrap();
    assert!((lo[2] + 0.0059).abs() < 1e-4 && (hi[2] - 0.1321).abs() < 1e-4);
}

/// One triangle (0,0,0) (10,0,0) (0,10,0) in millimetres, in a child node translated by
/// 1000 mm along x, under a parent node turned 90 degrees about z; the file says Y_UP.
const NODES_DAE: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="g" name="g"><mesh>
      <source id="g-pos"><float_array id="g-pos-array" count="9">0 0 0 10 0 0 0 10 0</float_array>
        <technique_common><accessor source="#g-pos-array" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#g-vtx" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="parent"><rotate>0 0 1 90</rotate>
        <node id="child"><translate>1000 0 0</translate>
          <instance_geometry url="#g"/>
        </node>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##;

#[test]
fn collada_units_and_node_transforms_apply_and_up_axis_does_not() {
    let dir = std::env::temp_dir().join(format!("armlab-urdf-dae-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("nodes.dae");
    std::fs::write(&f, NODES_DAE).unwrap();
    let m = load_mesh(&f, [1.0, 1.0, 2.0]).unwrap();
    assert_eq!(m.triangles.len(), 1);
    // By hand: v -> Rz(90) (v + (1000, 0, 0)) mm -> m, then the URDF scale (z doubled).
    // (0,0,0) -> (0, 1, 0); (10,0,0) -> (0, 1.01, 0); (0,10,0) -> (-0.01, 1, 0).
    let want = [[0.0, 1.0, 0.0], [0.0, 1.01, 0.0], [-0.01, 1.0, 0.0]];
    let t = m.triangles[0];
    for (k, w) in want.iter().enumerate() {
        let v = m.vertices[t[k] as usize];
        for a in 0..3 {
            assert!((v[a] - w[a]).abs() < 1e-6, "vertex {k}: {v:?} vs {w:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
