//! PNG output: the SVG rasterised with resvg, text shaped with a font compiled into the
//! program (Ubuntu Light from `epaint_default_fonts`), so no font needs to be installed.

use crate::error::{Result, VizError};
use std::sync::{Arc, OnceLock};

/// The font database with the embedded font, set as the `sans-serif` family.
fn fontdb() -> Arc<resvg::usvg::fontdb::Database> {
    static DB: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
        let family = db
            .faces()
            .next()
            .and_then(|f| f.families.first().map(|(name, _)| name.clone()));
        if let Some(family) = family {
            db.set_sans_serif_family(family.clone());
            db.set_serif_family(family.clone());
            db.set_monospace_family(family);
        }
        Arc::new(db)
    })
    .clone()
}

/// The longest side of a PNG picture, pixels (16 side-by-side panels at the default size and
/// scale fit: 16 x 960 = 15360).
pub const MAX_PICTURE_SIDE: u32 = 16_384;
/// The most pixels of a PNG picture (about 160 MB of RGBA while it is drawn).
pub const MAX_PICTURE_PIXELS: u64 = 40_000_000;

/// Checks a picture size against [`MAX_PICTURE_SIDE`] and [`MAX_PICTURE_PIXELS`] (sizes in
/// pixels, as `f64` so that an overflowing size is refused rather than wrapped).
pub fn check_picture_size(width: f64, height: f64) -> Result<()> {
    let side = f64::from(MAX_PICTURE_SIDE);
    let ok = width.is_finite()
        && height.is_finite()
        && width <= side
        && height <= side
        && width * height <= MAX_PICTURE_PIXELS as f64;
    if ok {
        return Ok(());
    }
    let px = |v: f64| {
        if v.is_finite() && v >= 0.0 {
            v as u64
        } else {
            u64::MAX
        }
    };
    Err(VizError::PictureTooLarge {
        width: px(width),
        height: px(height),
        max_side: MAX_PICTURE_SIDE,
        max_pixels: MAX_PICTURE_PIXELS,
    })
}

/// Rasterises an SVG document to PNG bytes at `scale` pixels per SVG unit, on white. Pictures
/// larger than [`MAX_PICTURE_SIDE`] a side or [`MAX_PICTURE_PIXELS`] in all are refused
/// ([`VizError::PictureTooLarge`]) before anything is allocated for them.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>> {
    let opts = resvg::usvg::Options {
        fontdb: fontdb(),
        font_family: "sans-serif".into(),
        ..Default::default()
    };
    let tree =
        resvg::usvg::Tree::from_str(svg, &opts).map_err(|e| VizError::Raster(e.to_string()))?;
    let size = tree.size();
    let (wf, hf) = (
        (f64::from(size.width()) * f64::from(scale)).ceil(),
        (f64::from(size.height()) * f64::from(scale)).ceil(),
    );
    check_picture_size(wf, hf)?;
    let (w, h) = (wf as u32, hf as u32);
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w.max(1), h.max(1))
        .ok_or_else(|| VizError::Raster(format!("cannot allocate a {w} x {h} image")))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| VizError::Raster(e.to_string()))
}

/// The number of font faces available to the rasteriser (the embedded one only).
pub fn font_faces() -> usize {
    fontdb().len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_drawn_with_the_embedded_font() {
        assert_eq!(font_faces(), 1);
        // A black "8" on white: some pixels must be dark. Without a font, text draws nothing.
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40"><text x="5" y="35" font-size="36" font-family="sans-serif" fill="#000">8</text></svg>"##;
        let png = svg_to_png(svg, 1.0).unwrap();
        let pm = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
        let dark = pm.pixels().iter().filter(|p| p.red() < 100).count();
        assert!(dark > 30, "only {dark} dark pixels");
    }

    #[test]
    fn bad_svg_is_an_error() {
        assert!(matches!(svg_to_png("<svg", 1.0), Err(VizError::Raster(_))));
    }
}
