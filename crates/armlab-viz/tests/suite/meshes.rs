//! Meshes in pictures: the Mover6's meshes land on its links (pixels checked through an
//! independent projection), the SVG stays small, and without visuals the picture is the
//! stick figure byte for byte as before meshes were drawn.

use armlab_viz::{build_scene, render_svg, svg_to_png, Layout, SceneOptions, Style, View};
use nalgebra::Vector3;

fn data(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn no_visuals() -> SceneOptions {
    SceneOptions {
        visuals: false,
        ..SceneOptions::default()
    }
}

/// The skeleton pictures were written by the drawing code before meshes existed
/// (`tests/data/*.svg`, from the commit before the SVG module was split); the Mover6 now has
/// meshes, and with visuals off the bytes must not change.
#[test]
fn skeleton_without_visuals_is_byte_identical_to_before() {
    let m6 = armlab::robots::mover6_with_visuals()
        .unwrap()
        .compile()
        .unwrap();
    let q = vec![0.4, -0.3, 0.5, 0.2, -0.6, 0.1];
    let s = build_scene(&m6, &[m6.home_configuration(), q], &[], &no_visuals()).unwrap();
    assert_eq!(
        render_svg(&s, &View::default(), Layout::Overlay, &Style::default()),
        data("mover6-skeleton-3d.svg")
    );
    assert_eq!(
        render_svg(
            &s,
            &View::parse("xz", None, None).unwrap(),
            Layout::SideBySide,
            &Style::default()
        ),
        data("mover6-skeleton-xz-sbs.svg")
    );
    let t1 = armlab::robots::lab_task1().unwrap().compile().unwrap();
    let opts = SceneOptions {
        names: true,
        ..SceneOptions::default()
    };
    let s = build_scene(&t1, &[t1.home_configuration()], &[], &opts).unwrap();
    assert_eq!(
        render_svg(
            &s,
            &View::parse("xy", None, None).unwrap(),
            Layout::Overlay,
            &Style::default()
        ),
        data("task1-names-xy.svg")
    );
}

/// Whether an RGB pixel is green: the colour the Mover6's meshes get in this test, which
/// neither the background (white), the grid and axes (greys) nor anything else drawn has.
fn is_robot_colour(px: [u8; 3]) -> bool {
    let [r, g, b] = px.map(i32::from);
    g > r + 60 && g > b + 60
}

/// The built-in Mover6 with CPR's meshes on every link, all painted green.
fn green_mover6() -> armlab::Model {
    let mut tree = armlab::robots::mover6().unwrap();
    for (link, uri) in armlab::robots::MOVER6_MESHES {
        let mut g = armlab::Geometry::new(
            armlab::Shape::Mesh {
                filename: uri.into(),
                resolved: None,
                scale: armlab::robots::MOVER6_MESH_SCALE,
            },
            armlab::spatial::Pose::identity(),
        );
        g.material = Some(armlab::Material {
            name: "green".into(),
            rgba: Some([0.1, 0.8, 0.2, 1.0]),
            texture: None,
        });
        if link == "base_link" {
            tree.base_visuals.push(g);
        } else {
            tree.body_mut(link).unwrap().add_visual(g).unwrap();
        }
    }
    tree.compile().unwrap()
}

/// The `x2`/`y2` of the link segment of `body` in an SVG: where the drawing put its origin.
fn link_end(svg: &str, body: &str) -> (f64, f64) {
    let marker = format!(r#"class="link" data-config="0" data-body="{body}""#);
    let el = svg.lines().find(|l| l.contains(&marker)).unwrap();
    let attr = |name: &str| -> f64 {
        let key = format!(" {name}=\"");
        let start = el.find(&key).unwrap() + key.len();
        el[start..start + el[start..].find('"').unwrap()]
            .parse()
            .unwrap()
    };
    (attr("x2"), attr("y2"))
}

#[test]
fn mover6_meshes_cover_the_projected_link_origins() {
    let model = green_mover6();
    let bodies = ["link1", "link2", "link3", "link4", "link5", "link6"];
    for (q, view) in [
        (model.home_configuration(), View::default()),
        (
            vec![0.4, -0.3, 0.5, 0.2, -0.6, 0.1],
            View::three_d(30.0, 20.0),
        ),
        (
            vec![-1.0, 0.5, -0.8, 1.2, 0.9, -0.5],
            View::three_d(-120.0, 10.0),
        ),
    ] {
        // No triads in either picture (they would change the axes and cover the origins).
        let sticks = SceneOptions {
            frames: false,
            ..SceneOptions::default()
        };
        let scene = build_scene(&model, std::slice::from_ref(&q), &[], &sticks).unwrap();
        let full = render_svg(&scene, &view, Layout::Overlay, &Style::default());
        // The projection, independently: MATLAB's viewmtx rows (page x, page y) of each FK
        // origin, then one scale and offset (y down on the page) fitted on two links' drawn
        // ends; every other origin must land where that predicts.
        let mut ws = model.workspace();
        let m = view.matrix();
        let page: Vec<(f64, f64)> = bodies
            .iter()
            .map(|b| {
                let t = model.get_transform(&mut ws, &q, b, None).unwrap();
                let p = m * Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
                (p.x, p.y)
            })
            .collect();
        let drawn: Vec<(f64, f64)> = bodies.iter().map(|b| link_end(&full, b)).collect();
        let (i, j) = (0, 4);
        let scale = (drawn[j].0 - drawn[i].0) / (page[j].0 - page[i].0);
        let ox = drawn[i].0 - scale * page[i].0;
        let oy = drawn[i].1 + scale * page[i].1;
        let predicted: Vec<(f64, f64)> = page
            .iter()
            .map(|p| (ox + scale * p.0, oy - scale * p.1))
            .collect();
        for (k, b) in bodies.iter().enumerate() {
            assert!(
                (predicted[k].0 - drawn[k].0).abs() < 0.05
                    && (predicted[k].1 - drawn[k].1).abs() < 0.05,
                "{b}: predicted {:?}, drawn {:?}",
                predicted[k],
                drawn[k]
            );
        }
        // The meshes alone (no stick figure on top), rasterised at 1 pixel per unit: the same
        // scene points, so the same axes and page mapping.
        let meshes_only = SceneOptions {
            frames: false,
            skeleton: false,
            ..SceneOptions::default()
        };
        let scene = build_scene(&model, std::slice::from_ref(&q), &[], &meshes_only).unwrap();
        let svg = render_svg(&scene, &view, Layout::Overlay, &Style::default());
        let png = svg_to_png(&svg, 1.0).unwrap();
        let pm = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
        // The 3 x 3 pixels around each projected origin are robot-coloured (at most one spared
        // for an anti-aliased edge).
        let robot_around = |x: f64, y: f64| -> usize {
            let (x, y) = (x.round() as i64, y.round() as i64);
            let mut hits = 0;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let p = pm.pixel((x + dx) as u32, (y + dy) as u32).unwrap();
                    hits += usize::from(is_robot_colour([p.red(), p.green(), p.blue()]));
                }
            }
            hits
        };
        for (k, b) in bodies.iter().enumerate() {
            let hits = robot_around(predicted[k].0, predicted[k].1);
            assert!(hits >= 8, "{b} at {:?}: {hits} of 9, q {q:?}", predicted[k]);
        }
        // And the base: its origin sits inside the base casting.
        assert!(robot_around(ox, oy) >= 8, "base_link");
    }
}

#[test]
fn mesh_svg_is_merged_into_few_paths() {
    let model = armlab::robots::mover6_with_visuals()
        .unwrap()
        .compile()
        .unwrap();
    let scene = build_scene(
        &model,
        &[model.home_configuration()],
        &[],
        &SceneOptions::default(),
    )
    .unwrap();
    let triangles: usize = scene.configs[0]
        .visuals
        .iter()
        .map(|v| match &v.solid {
            armlab_viz::scene::Solid::Mesh { triangles, .. } => triangles.len(),
            _ => 0,
        })
        .sum();
    // PROVENANCE.md: 23,350 triangles in the seven files.
    assert_eq!(triangles, 23_350);
    let svg = render_svg(&scene, &View::default(), Layout::Overlay, &Style::default());
    let paths = svg.matches(r#"<path class="visual mesh""#).count();
    for body in [
        "base_link",
        "link1",
        "link2",
        "link3",
        "link4",
        "link5",
        "link6",
    ] {
        assert!(
            svg.contains(&format!(
                r#"class="visual mesh" data-config="0" data-body="{body}""#
            )),
            "{body} drawn"
        );
    }
    assert!(paths > 7 && paths < triangles / 10, "{paths} paths");
    assert!(svg.len() < 1_000_000, "{} bytes", svg.len());
    // The stick figure and triads are still on top.
    assert_eq!(svg.matches(r#"class="link""#).count(), 6);
    assert_eq!(svg.matches(r#"class="triad""#).count(), 7);
    let last_mesh = svg.rfind(r#"class="visual mesh""#).unwrap();
    assert!(svg.find(r#"class="link""#).unwrap() > last_mesh);
}
