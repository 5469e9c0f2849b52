//! SVG drawing of a [`Scene`] in a [`View`].
//!
//! The document is plain SVG 1.1 with one group per panel. Every element that stands for part of
//! the robot carries its class and `data-` attributes, so a test (or a script) can find it:
//!
//! | element | class | attributes |
//! |---|---|---|
//! | panel group | `panel` | `id="panel-P"` |
//! | link segment (parent origin to body origin) | `link` | `data-config`, `data-body` |
//! | joint marker (circle: revolute, square: prismatic) | `joint revolute` / `joint prismatic` | `data-config`, `data-body`, `data-joint` |
//! | frame triad group (three `line`s or markers, classes `axis-x`, `axis-y`, `axis-z`) | `triad` | `data-config`, `data-frame` |
//! | visual face or sphere (`polygon`, `circle`); merged mesh triangles (`path`) | `visual box` / `visual cylinder` / `visual sphere` / `visual mesh` | `data-config`, `data-body` |
//! | body name | `name` | `data-config`, `data-frame` |
//!
//! `data-config` is the 0-based index of the configuration in the scene. Triad colours are red,
//! green, blue for the x, y, z axes. Coordinates are written with two decimals (pixels; mesh
//! paths with one), so the same scene always gives the same bytes.
//!
//! Depth: visual faces are drawn back to front (painter's algorithm, faces turned away from the
//! viewer culled; `surfaces.rs`), then the stick figure (links, joints, triads; `skeleton.rs`) on
//! top so that it is never hidden inside the geometry, then names.
//!
//! One job per file: this module (`svg/mod.rs`) lays out the document and its panels;
//! `svg/axes.rs` draws the axes (limits, grids, ticks, labels); `svg/surfaces.rs` the visual
//! geometry (primitives and meshes: culling, lighting, depth order, merged mesh paths);
//! `svg/skeleton.rs` the stick figure, triads, names and legend.

mod axes;
mod skeleton;
mod surfaces;

use crate::scene::{Scene, SceneConfig};
use crate::view::View;
use nalgebra::{Vector2, Vector3};
use std::fmt::Write;

/// The most side-by-side panels a figure has: 16 panels of the default 640 px at the PNG scale
/// of 1.5 are 15360 px wide, inside [`crate::png::MAX_PICTURE_SIDE`]. Callers that lay out
/// panels check it ([`crate::VizError::TooManyPanels`]).
pub const MAX_PANELS: usize = 16;

/// How several configurations share the figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// All configurations in one axes, each in its own colour, with a legend.
    #[default]
    Overlay,
    /// One panel per configuration, side by side, on the same axis limits.
    SideBySide,
}

/// Sizes and titles.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Width of one panel in pixels.
    pub panel_width: f64,
    /// Height of one panel in pixels.
    pub panel_height: f64,
    /// Title over the whole figure.
    pub title: Option<String>,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            panel_width: 640.0,
            panel_height: 560.0,
            title: None,
        }
    }
}

/// Link colours of successive configurations (colour-blind-safe palette).
pub const CONFIG_COLOURS: [&str; 6] = [
    "#3b5b92", "#e07b00", "#7b3294", "#1b9e77", "#b8860b", "#555555",
];
/// Colours of the triad axes x, y, z.
pub const AXIS_COLOURS: [&str; 3] = ["#d62728", "#2ca02c", "#1f77b4"];

const FONT: &str = "sans-serif";
const MARGIN_TOP: f64 = 44.0;
const MARGIN_BOTTOM: f64 = 56.0;
const MARGIN_LEFT: f64 = 72.0;
const MARGIN_RIGHT: f64 = 28.0;

/// Two-decimal coordinates, never `-0.00`.
fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" {
        "0.00".into()
    } else {
        s
    }
}

/// XML text escaping.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Axis limits shared by every panel: `[lo, hi]` per world axis and a tick step per axis.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Limits {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    step: [f64; 3],
}

/// Maps projected coordinates (page x, page y in metres) to SVG pixels within a panel.
#[derive(Debug, Clone, Copy)]
struct PageMap {
    scale: f64,
    cx: f64,
    cy: f64,
    px: f64,
    py: f64,
}

impl PageMap {
    fn to_px(self, p: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            self.px + self.scale * (p.x - self.cx),
            self.py - self.scale * (p.y - self.cy),
        )
    }
}

/// The drawing context of one panel.
struct Panel<'a> {
    view: &'a View,
    map: PageMap,
    lim: Limits,
    /// Panel width and height in pixels.
    width: f64,
    height: f64,
}

impl Panel<'_> {
    fn at(&self, p: &Vector3<f64>) -> Vector2<f64> {
        let q = self.view.project(p);
        self.map.to_px(Vector2::new(q.x, q.y))
    }
    fn depth(&self, p: &Vector3<f64>) -> f64 {
        self.view.project(p).z
    }
}

/// Draws `scene` in `view`; returns the SVG document.
pub fn render_svg(scene: &Scene, view: &View, layout: Layout, style: &Style) -> String {
    let groups: Vec<Vec<usize>> = match layout {
        Layout::Overlay => vec![(0..scene.configs.len()).collect()],
        Layout::SideBySide => (0..scene.configs.len()).map(|c| vec![c]).collect(),
    };
    let title_h = if style.title.is_some() { 30.0 } else { 0.0 };
    let width = style.panel_width * groups.len() as f64;
    let height = style.panel_height + title_h;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT}">"#,
        w = n(width),
        h = n(height)
    );
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        n(width),
        n(height)
    );
    if let Some(t) = &style.title {
        let _ = writeln!(
            s,
            r##"<text class="figure-title" x="{}" y="22" font-size="17" text-anchor="middle" fill="#111111">{}</text>"##,
            n(width / 2.0),
            escape(t)
        );
    }
    let base_lim = axes::limits(scene);
    for (p, configs) in groups.iter().enumerate() {
        let x0 = style.panel_width * p as f64;
        let _ = writeln!(
            s,
            r#"<g class="panel" id="panel-{p}" transform="translate({},{})">"#,
            n(x0),
            n(title_h)
        );
        draw_panel(&mut s, scene, view, configs, layout, style, base_lim);
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    s
}

#[allow(clippy::too_many_arguments)]
fn draw_panel(
    s: &mut String,
    scene: &Scene,
    view: &View,
    configs: &[usize],
    layout: Layout,
    style: &Style,
    base_lim: Limits,
) {
    let w = style.panel_width;
    let h = style.panel_height;
    let area_w = w - MARGIN_LEFT - MARGIN_RIGHT;
    let area_h = h - MARGIN_TOP - MARGIN_BOTTOM;
    let mut lim = base_lim;
    let map;
    if let Some((a, b)) = axes::plane_axes(view.kind) {
        // Equal aspect: widen the tighter range so the axes fill the area.
        let (ra, rb) = (lim.hi[a] - lim.lo[a], lim.hi[b] - lim.lo[b]);
        let scale = (area_w / ra).min(area_h / rb);
        let (na, nb) = (area_w / scale, area_h / scale);
        let (ca, cb) = (0.5 * (lim.hi[a] + lim.lo[a]), 0.5 * (lim.hi[b] + lim.lo[b]));
        lim.lo[a] = ca - na / 2.0;
        lim.hi[a] = ca + na / 2.0;
        lim.lo[b] = cb - nb / 2.0;
        lim.hi[b] = cb + nb / 2.0;
        // Page coordinates of a plane view are the world coordinates up to sign; the view
        // matrix handles the sign (Y-Z from +X has y to the right).
        let c = view.project(&(0.5 * (lim.lo + lim.hi)));
        map = PageMap {
            scale,
            cx: c.x,
            cy: c.y,
            px: MARGIN_LEFT + area_w / 2.0,
            py: MARGIN_TOP + area_h / 2.0,
        };
    } else {
        let corners = axes::box_corners(&lim);
        let proj: Vec<Vector3<f64>> = corners.iter().map(|c| view.project(c)).collect();
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in &proj {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let scale =
            ((area_w - 30.0) / (x1 - x0).max(1e-9)).min((area_h - 20.0) / (y1 - y0).max(1e-9));
        map = PageMap {
            scale,
            cx: 0.5 * (x0 + x1),
            cy: 0.5 * (y0 + y1),
            px: MARGIN_LEFT + area_w / 2.0 - 10.0,
            py: MARGIN_TOP + area_h / 2.0,
        };
    }
    let panel = Panel {
        view,
        map,
        lim,
        width: w,
        height: h,
    };
    // Panel title.
    let title = match layout {
        Layout::SideBySide => Some(scene.configs[configs[0]].label.clone()),
        Layout::Overlay if configs.len() == 1 => Some(scene.configs[configs[0]].label.clone()),
        Layout::Overlay => None,
    };
    if let Some(t) = title {
        let _ = writeln!(
            s,
            r##"<text class="panel-title" x="{}" y="24" font-size="15" text-anchor="middle" fill="#222222">{}</text>"##,
            n(w / 2.0),
            escape(&t)
        );
    }
    let _ = writeln!(s, r#"<g class="axes">"#);
    match axes::plane_axes(view.kind) {
        Some((a, b)) => axes::draw_plane_axes(s, &panel, a, b),
        None => axes::draw_box_axes(s, &panel),
    }
    s.push_str("</g>\n");
    for &c in configs {
        draw_config(s, &panel, scene, c);
    }
    if layout == Layout::Overlay && configs.len() > 1 {
        skeleton::draw_legend(s, scene, configs);
    }
    let _ = writeln!(
        s,
        r##"<text class="view-name" x="{}" y="{}" font-size="11" text-anchor="end" fill="#777777">{}</text>"##,
        n(w - 8.0),
        n(h - 8.0),
        escape(&view.describe())
    );
}

fn line(s: &mut String, a: Vector2<f64>, b: Vector2<f64>, attrs: &str) {
    let _ = writeln!(
        s,
        r#"<line x1="{}" y1="{}" x2="{}" y2="{}" {attrs}/>"#,
        n(a.x),
        n(a.y),
        n(b.x),
        n(b.y)
    );
}

fn text(s: &mut String, at: Vector2<f64>, anchor: &str, size: f64, class: &str, body: &str) {
    let _ = writeln!(
        s,
        r##"<text class="{class}" x="{}" y="{}" font-size="{size}" text-anchor="{anchor}" fill="#333333">{}</text>"##,
        n(at.x),
        n(at.y),
        escape(body)
    );
}

/// One configuration: its visuals back to front, then the stick figure, triads and names.
fn draw_config(s: &mut String, p: &Panel, scene: &Scene, ci: usize) {
    let cfg: &SceneConfig = &scene.configs[ci];
    let colour = CONFIG_COLOURS[ci % CONFIG_COLOURS.len()];
    let _ = writeln!(
        s,
        r#"<g class="robot" data-config="{ci}" data-label="{}">"#,
        escape(&cfg.label)
    );
    surfaces::draw_visuals(s, p, cfg, ci);
    if scene.options.skeleton {
        skeleton::draw_links(s, p, cfg, ci, colour);
    }
    if scene.options.frames {
        skeleton::draw_triads(s, p, scene, cfg, ci);
    }
    if scene.options.names {
        skeleton::draw_names(s, p, cfg, ci);
    }
    s.push_str("</g>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_never_print_negative_zero() {
        assert_eq!(n(-0.001), "0.00");
        assert_eq!(n(-1.25), "-1.25");
        assert_eq!(escape("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
    }
}
