//! Pictures are bounded (issue #18): hundreds of side-by-side panels once built a
//! 384,000-pixel-wide PNG in 2.8 GB. Sizes past the documented maxima are refused before any
//! pixel is allocated.

use armlab_viz::png::{check_picture_size, MAX_PICTURE_PIXELS, MAX_PICTURE_SIDE};
use armlab_viz::scene::MAX_CONFIGURATIONS;
use armlab_viz::svg::MAX_PANELS;
use armlab_viz::{
    build_scene, render_svg, svg_to_png, Layout, SceneOptions, Style, View, VizError,
};

fn blank(w: u64, h: u64) -> String {
    format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}"></svg>"#)
}

#[test]
fn pictures_past_the_maxima_are_refused_before_drawing() {
    // 400 panels of 640 px at scale 1.5: 384,000 px wide.
    let e = svg_to_png(&blank(256_000, 560), 1.5).unwrap_err();
    assert!(
        matches!(
            e,
            VizError::PictureTooLarge {
                width: 384_000,
                height: 840,
                ..
            }
        ),
        "{e}"
    );
    assert!(e
        .to_string()
        .contains("at most 16384 pixels a side and 40000000 pixels"));
    // Each bound alone: a side, then the area with both sides allowed.
    assert!(check_picture_size(f64::from(MAX_PICTURE_SIDE), 10.0).is_ok());
    assert!(check_picture_size(f64::from(MAX_PICTURE_SIDE) + 1.0, 10.0).is_err());
    assert!(check_picture_size(10_000.0, 4_000.0).is_ok());
    assert!(check_picture_size(10_000.0, 4_001.0).is_err());
    assert_eq!(MAX_PICTURE_PIXELS, 10_000 * 4_000);
    assert!(check_picture_size(f64::INFINITY, 1.0).is_err());
    // A small picture still renders.
    assert!(svg_to_png(&blank(20, 10), 1.5)
        .unwrap()
        .starts_with(b"\x89PNG"));
}

#[test]
fn the_widest_side_by_side_figure_fits_in_a_png() {
    let m = armlab::robots::lab_task1().unwrap().compile().unwrap();
    let configs = vec![m.home_configuration(); MAX_PANELS];
    let s = build_scene(&m, &configs, &[], &SceneOptions::default()).unwrap();
    let svg = render_svg(&s, &View::default(), Layout::SideBySide, &Style::default());
    // 16 panels x 640 px x 1.5 = 15,360 px wide: inside the side bound (not rasterised here).
    let style = Style::default();
    let w = style.panel_width * MAX_PANELS as f64 * f64::from(armlab_viz::output::PNG_SCALE);
    assert!(w <= f64::from(MAX_PICTURE_SIDE), "{w}");
    assert!(svg.contains(&format!("width=\"{}.00\"", 640 * MAX_PANELS)));
    // More configurations than a scene draws are refused.
    let many = vec![m.home_configuration(); MAX_CONFIGURATIONS + 1];
    let e = build_scene(&m, &many, &[], &SceneOptions::default()).unwrap_err();
    assert!(
        matches!(e, VizError::TooManyConfigurations { got: 65, max: 64 }),
        "{e}"
    );
}
