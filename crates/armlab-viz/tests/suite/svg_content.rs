//! What the SVG says: elements per body, per frame triad, per visual; where they are drawn.

use armlab::spatial::{pose_from_xyz_rpy, trvec2tform};
use armlab::{Geometry, Joint, JointType, RigidBody, RigidBodyTree, Shape};
use armlab_viz::{
    build_scene, render_svg, svg_to_png, Layout, SceneOptions, Style, View, ViewKind,
};

fn count(svg: &str, needle: &str) -> usize {
    svg.matches(needle).count()
}

/// The numeric attribute `name="..."` of the first element that contains `marker`.
fn attr(svg: &str, marker: &str, name: &str) -> f64 {
    let el = svg
        .lines()
        .find(|l| l.contains(marker))
        .unwrap_or_else(|| panic!("no element with {marker}"));
    let key = format!(" {name}=\"");
    let start = el.find(&key).unwrap() + key.len();
    let end = start + el[start..].find('"').unwrap();
    el[start..end].parse().unwrap()
}

#[test]
fn every_body_has_a_link_and_every_frame_a_triad() {
    let m = armlab::robots::mover6().unwrap().compile().unwrap();
    let s = build_scene(&m, &[m.home_configuration()], &[], &SceneOptions::default()).unwrap();
    let svg = render_svg(&s, &View::default(), Layout::Overlay, &Style::default());
    for body in ["link1", "link2", "link3", "link4", "link5", "link6"] {
        assert_eq!(
            count(
                &svg,
                &format!(r#"class="link" data-config="0" data-body="{body}""#)
            ),
            1
        );
        assert_eq!(
            count(&svg, &format!(r#"data-body="{body}" data-joint="joint"#)),
            1,
            "{body}"
        );
    }
    for frame in ["base_link", "link1", "link6"] {
        assert_eq!(
            count(
                &svg,
                &format!(r#"class="triad" data-config="0" data-frame="{frame}""#)
            ),
            1
        );
    }
    assert_eq!(count(&svg, r#"class="triad""#), 7);
    // Three axes per triad, in red, green and blue.
    assert_eq!(count(&svg, r##"stroke="#d62728""##), 7);
    assert_eq!(count(&svg, r##"stroke="#2ca02c""##), 7);
    assert_eq!(count(&svg, r##"stroke="#1f77b4""##), 7);
    assert_eq!(count(&svg, r#"class="name""#), 0, "names only on request");
    assert!(svg.contains(">X (m)<") && svg.contains(">Y (m)<") && svg.contains(">Z (m)<"));
    assert!(count(&svg, r#"class="grid""#) > 10);
}

#[test]
fn overlay_and_side_by_side() {
    let m = armlab::robots::lab_task1().unwrap().compile().unwrap();
    let q2 = vec![0.0, 0.5, -0.5, 1.0];
    let opts = SceneOptions {
        names: true,
        ..SceneOptions::default()
    };
    let s = build_scene(&m, &[m.home_configuration(), q2], &[], &opts).unwrap();
    let view = View::plane(ViewKind::Xy);
    let over = render_svg(&s, &view, Layout::Overlay, &Style::default());
    assert_eq!(count(&over, r#"class="panel""#), 1);
    assert_eq!(count(&over, r#"class="link" data-config="0""#), 5);
    assert_eq!(count(&over, r#"class="link" data-config="1""#), 5);
    assert_eq!(count(&over, r#"class="name""#), 12);
    assert!(over.contains(r#"class="legend""#));
    // Distinct colours per configuration.
    let c0 = over
        .lines()
        .find(|l| l.contains(r#"class="link" data-config="0""#))
        .unwrap();
    let c1 = over
        .lines()
        .find(|l| l.contains(r#"class="link" data-config="1""#))
        .unwrap();
    assert!(c0.contains(armlab_viz::svg::CONFIG_COLOURS[0]));
    assert!(c1.contains(armlab_viz::svg::CONFIG_COLOURS[1]));
    let side = render_svg(&s, &view, Layout::SideBySide, &Style::default());
    assert_eq!(count(&side, r#"class="panel""#), 2);
    assert!(side.contains(r#"id="panel-1" transform="translate(640.00,0.00)""#));
    assert!(side.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="1280.00""#));
}

#[test]
fn plane_view_draws_the_planar_arm_to_scale() {
    // Task 1 in the X-Y plane: every link end lands at its FK (x, y) through one scale and
    // offset, the same scale on both axes, y up.
    let m = armlab::robots::lab_task1().unwrap().compile().unwrap();
    let q = m.home_configuration();
    let s = build_scene(&m, std::slice::from_ref(&q), &[], &SceneOptions::default()).unwrap();
    let svg = render_svg(
        &s,
        &View::plane(ViewKind::Xy),
        Layout::Overlay,
        &Style::default(),
    );
    let mut ws = m.workspace();
    let pts: Vec<(f64, f64, f64, f64)> = ["body1", "body2", "body3", "body4"]
        .iter()
        .map(|b| {
            let t = m.get_transform(&mut ws, &q, b, None).unwrap();
            let marker = format!(r#"class="link" data-config="0" data-body="{b}""#);
            (
                t[(0, 3)],
                t[(1, 3)],
                attr(&svg, &marker, "x2"),
                attr(&svg, &marker, "y2"),
            )
        })
        .collect();
    let (x0, y0, px0, py0) = pts[0];
    let (x1, y1, px1, py1) = pts[2];
    let sx = (px1 - px0) / (x1 - x0);
    let sy = (py1 - py0) / (y1 - y0);
    assert!(
        sx > 0.0 && (sx + sy).abs() < 0.02 * sx,
        "equal scale, y up: {sx} {sy}"
    );
    for (x, y, px, py) in &pts {
        assert!((px0 + sx * (x - x0) - px).abs() < 0.02, "x of ({x}, {y})");
        assert!((py0 - sx * (y - y0) - py).abs() < 0.02, "y of ({x}, {y})");
    }
    // z axes point at the viewer: drawn as dots, not lines.
    assert_eq!(count(&svg, r#"class="axis-z towards""#), 6);
}

fn tree_with_visuals(stl: &std::path::Path) -> RigidBodyTree {
    let mut tree = RigidBodyTree::new("base").unwrap();
    let mut b1 = RigidBody::new("upper").unwrap();
    let mut j1 = Joint::new("j1", JointType::Revolute).unwrap();
    j1.set_fixed_transform(&trvec2tform([0.0, 0.0, 0.1]))
        .unwrap();
    b1.set_joint(j1);
    b1.add_visual(Geometry::new(
        Shape::Box {
            size: [0.5, 0.1, 0.1],
        },
        pose_from_xyz_rpy([0.25, 0.0, 0.0], [0.0; 3]),
    ))
    .unwrap();
    b1.add_visual(Geometry::new(
        Shape::Sphere { radius: 0.05 },
        pose_from_xyz_rpy([0.5, 0.0, 0.0], [0.0; 3]),
    ))
    .unwrap();
    tree.add_body(b1, "base").unwrap();
    let mut b2 = RigidBody::new("fore").unwrap();
    let mut j2 = Joint::prismatic("j2", [1.0, 0.0, 0.0]).unwrap();
    j2.set_fixed_transform(&trvec2tform([0.5, 0.0, 0.0]))
        .unwrap();
    b2.set_joint(j2);
    b2.add_visual(Geometry::new(
        Shape::Cylinder {
            radius: 0.04,
            length: 0.3,
        },
        pose_from_xyz_rpy([0.0; 3], [0.0; 3]),
    ))
    .unwrap();
    b2.add_visual(Geometry::new(
        Shape::Mesh {
            filename: "tet.stl".into(),
            resolved: Some(stl.to_path_buf()),
            scale: [0.1, 0.1, 0.1],
        },
        pose_from_xyz_rpy([0.0; 3], [0.0; 3]),
    ))
    .unwrap();
    b2.add_visual(Geometry::new(
        Shape::Mesh {
            filename: "missing.stl".into(),
            resolved: None,
            scale: [1.0; 3],
        },
        pose_from_xyz_rpy([0.0; 3], [0.0; 3]),
    ))
    .unwrap();
    tree.add_body(b2, "upper").unwrap();
    tree
}

#[test]
fn visuals_are_drawn_per_body_with_culling() {
    let dir = std::env::temp_dir().join(format!("armlab-viz-vis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stl = dir.join("tet.stl");
    // A tetrahedron: 4 outward faces.
    std::fs::write(
        &stl,
        "solid t\n\
         facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n\
         facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n\
         facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n\
         facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\n\
         endsolid t\n",
    )
    .unwrap();
    let m = tree_with_visuals(&stl).compile().unwrap();
    let s = build_scene(&m, &[vec![0.3, 0.1]], &[], &SceneOptions::default()).unwrap();
    assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
    assert!(s.notes[0].contains("missing.stl"));
    let svg = render_svg(&s, &View::default(), Layout::Overlay, &Style::default());
    // A convex solid seen from outside shows between 1 and half-plus-one of its faces: a box 3
    // of 6 in a general view, a 24-sided cylinder 12 sides + 1 cap.
    assert_eq!(
        count(
            &svg,
            r#"class="visual box" data-config="0" data-body="upper""#
        ),
        3
    );
    assert_eq!(
        count(
            &svg,
            r#"class="visual sphere" data-config="0" data-body="upper""#
        ),
        1
    );
    assert_eq!(
        count(
            &svg,
            r#"class="visual cylinder" data-config="0" data-body="fore""#
        ),
        13
    );
    let tet = count(
        &svg,
        r#"class="visual mesh" data-config="0" data-body="fore""#,
    );
    assert!((1..=3).contains(&tet), "{tet} tetrahedron faces");
    assert_eq!(count(&svg, r#"class="joint prismatic""#), 1);
    assert_eq!(count(&svg, r#"class="joint revolute""#), 1);
    // Without visuals, none.
    let bare = build_scene(
        &m,
        &[vec![0.3, 0.1]],
        &[],
        &SceneOptions {
            visuals: false,
            ..SceneOptions::default()
        },
    )
    .unwrap();
    let svg2 = render_svg(&bare, &View::default(), Layout::Overlay, &Style::default());
    assert_eq!(count(&svg2, r#"class="visual"#), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn same_scene_same_bytes_and_a_png_with_the_robot_in_it() {
    let m = armlab::robots::mover6().unwrap().compile().unwrap();
    let q = vec![0.4, -0.3, 0.5, 0.2, -0.6, 0.1];
    let a = render_svg(
        &build_scene(&m, std::slice::from_ref(&q), &[], &SceneOptions::default()).unwrap(),
        &View::three_d(30.0, 20.0),
        Layout::Overlay,
        &Style::default(),
    );
    let b = render_svg(
        &build_scene(&m, &[q], &[], &SceneOptions::default()).unwrap(),
        &View::three_d(30.0, 20.0),
        Layout::Overlay,
        &Style::default(),
    );
    assert_eq!(a, b);
    let png = svg_to_png(&a, 1.0).unwrap();
    let pm = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
    assert_eq!((pm.width(), pm.height()), (640, 560));
    // The link colour #3b5b92 is in the picture.
    let link = pm
        .pixels()
        .iter()
        .filter(|p| {
            (p.red() as i32 - 0x3b).abs() < 12
                && (p.green() as i32 - 0x5b).abs() < 12
                && (p.blue() as i32 - 0x92).abs() < 12
        })
        .count();
    assert!(link > 100, "{link} link-coloured pixels");
}
