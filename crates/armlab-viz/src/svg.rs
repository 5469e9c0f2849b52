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
//! | visual face or sphere | `visual box` / `visual cylinder` / `visual sphere` / `visual mesh` | `data-config`, `data-body` |
//! | body name | `name` | `data-config`, `data-frame` |
//!
//! `data-config` is the 0-based index of the configuration in the scene. Triad colours are red,
//! green, blue for the x, y, z axes. Coordinates are written with two decimals (pixels), so the
//! same scene always gives the same bytes.
//!
//! Depth: visual faces are drawn back to front (painter's algorithm, faces turned away from the
//! viewer culled), then the stick figure (links, joints, triads) on top so that it is never
//! hidden inside the geometry, then names.

use crate::scene::{Scene, SceneConfig, Solid};
use crate::ticks;
use crate::view::{View, ViewKind};
use nalgebra::{Vector2, Vector3};
use std::fmt::Write;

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

fn limits(scene: &Scene) -> Limits {
    let pts = scene.points();
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in &pts {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    if !lo.iter().all(|v| v.is_finite()) {
        lo = Vector3::repeat(-1.0);
        hi = Vector3::repeat(1.0);
    }
    let size = (hi - lo).max().max(0.1);
    let pad = 0.08 * size;
    let mut step = [0.0; 3];
    for k in 0..3 {
        // A flat direction (a planar arm's z) still gets a small range around its value.
        let (a, b) = if hi[k] - lo[k] < 0.2 * size {
            let c = 0.5 * (hi[k] + lo[k]);
            (c - 0.1 * size - pad, c + 0.1 * size + pad)
        } else {
            (lo[k] - pad, hi[k] + pad)
        };
        let s = ticks::nice_step(size + 2.0 * pad, 6);
        step[k] = s;
        lo[k] = (a / s).floor() * s;
        hi[k] = (b / s).ceil() * s;
    }
    Limits { lo, hi, step }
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

/// The plane view's two world axes (page x, page y) and their labels.
fn plane_axes(kind: ViewKind) -> Option<(usize, usize)> {
    match kind {
        ViewKind::Xy => Some((0, 1)),
        ViewKind::Xz => Some((0, 2)),
        ViewKind::Yz => Some((1, 2)),
        ViewKind::ThreeD => None,
    }
}

const AXIS_NAMES: [&str; 3] = ["X", "Y", "Z"];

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
    let base_lim = limits(scene);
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
    if let Some((a, b)) = plane_axes(view.kind) {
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
        let corners = box_corners(&lim);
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
    let panel = Panel { view, map, lim };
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
    match plane_axes(view.kind) {
        Some((a, b)) => draw_plane_axes(s, &panel, a, b),
        None => draw_box_axes(s, &panel),
    }
    s.push_str("</g>\n");
    for &c in configs {
        draw_config(s, &panel, scene, c);
    }
    if layout == Layout::Overlay && configs.len() > 1 {
        draw_legend(s, scene, configs);
    }
    let _ = writeln!(
        s,
        r##"<text class="view-name" x="{}" y="{}" font-size="11" text-anchor="end" fill="#777777">{}</text>"##,
        n(w - 8.0),
        n(h - 8.0),
        escape(&view.describe())
    );
}

fn box_corners(lim: &Limits) -> Vec<Vector3<f64>> {
    let mut v = Vec::with_capacity(8);
    for i in 0..8 {
        v.push(Vector3::new(
            if i & 1 == 0 { lim.lo.x } else { lim.hi.x },
            if i & 2 == 0 { lim.lo.y } else { lim.hi.y },
            if i & 4 == 0 { lim.lo.z } else { lim.hi.z },
        ));
    }
    v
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

/// 2-D axes: frame, grid, ticks, tick labels, axis labels.
fn draw_plane_axes(s: &mut String, p: &Panel, a: usize, b: usize) {
    let lim = p.lim;
    let mid = 0.5 * (lim.lo + lim.hi);
    let world = |va: f64, vb: f64| {
        let mut w = mid;
        w[a] = va;
        w[b] = vb;
        w
    };
    let corner = |va: f64, vb: f64| p.at(&world(va, vb));
    // Page x grows with axis a or against it (Y-Z seen from +X: y right; all our planes have
    // both axes increasing right/up), so the lower-left corner is (lo, lo).
    let ll = corner(lim.lo[a], lim.lo[b]);
    let ur = corner(lim.hi[a], lim.hi[b]);
    let (left, right) = (ll.x.min(ur.x), ll.x.max(ur.x));
    let (top, bottom) = (ll.y.min(ur.y), ll.y.max(ur.y));
    let step = lim.step[a].min(lim.step[b]);
    let d = ticks::decimals(step);
    for v in ticks::ticks(lim.lo[a], lim.hi[a], step) {
        let x = corner(v, lim.lo[b]).x;
        line(
            s,
            Vector2::new(x, top),
            Vector2::new(x, bottom),
            r##"class="grid" stroke="#e3e3e3" stroke-width="1""##,
        );
        line(
            s,
            Vector2::new(x, bottom),
            Vector2::new(x, bottom - 6.0),
            r##"class="tick" stroke="#333333" stroke-width="1""##,
        );
        text(
            s,
            Vector2::new(x, bottom + 16.0),
            "middle",
            11.0,
            "tick-label",
            &ticks::label(v, d),
        );
    }
    for v in ticks::ticks(lim.lo[b], lim.hi[b], step) {
        let y = corner(lim.lo[a], v).y;
        line(
            s,
            Vector2::new(left, y),
            Vector2::new(right, y),
            r##"class="grid" stroke="#e3e3e3" stroke-width="1""##,
        );
        line(
            s,
            Vector2::new(left, y),
            Vector2::new(left + 6.0, y),
            r##"class="tick" stroke="#333333" stroke-width="1""##,
        );
        text(
            s,
            Vector2::new(left - 6.0, y + 4.0),
            "end",
            11.0,
            "tick-label",
            &ticks::label(v, d),
        );
    }
    let _ = writeln!(
        s,
        r##"<rect class="frame" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333333" stroke-width="1"/>"##,
        n(left),
        n(top),
        n(right - left),
        n(bottom - top)
    );
    text(
        s,
        Vector2::new(0.5 * (left + right), bottom + 38.0),
        "middle",
        13.0,
        "axis-label",
        &format!("{} (m)", AXIS_NAMES[a]),
    );
    let ly = 0.5 * (top + bottom);
    let _ = writeln!(
        s,
        r##"<text class="axis-label" x="{x}" y="{y}" font-size="13" text-anchor="middle" fill="#333333" transform="rotate(-90 {x} {y})">{} (m)</text>"##,
        AXIS_NAMES[b],
        x = n(left - 50.0),
        y = n(ly)
    );
}

/// 3-D axes: the three back walls with grids, tick labels on the near edges, axis labels.
fn draw_box_axes(s: &mut String, p: &Panel) {
    let lim = p.lim;
    let toward = p.view.towards_viewer();
    // The far side of each axis: the bound farther from the viewer.
    let far: [f64; 3] = std::array::from_fn(|k| {
        if toward[k] >= 0.0 {
            lim.lo[k]
        } else {
            lim.hi[k]
        }
    });
    let near: [f64; 3] = std::array::from_fn(|k| {
        if toward[k] >= 0.0 {
            lim.hi[k]
        } else {
            lim.lo[k]
        }
    });
    let grid = r##"class="grid" stroke="#dddddd" stroke-width="1""##;
    let edge = r##"class="box" stroke="#888888" stroke-width="1""##;
    // Walls: for each axis k, the plane at far[k]; grid lines along the two other axes.
    for k in 0..3 {
        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
        let pt = |vu: f64, vv: f64| {
            let mut w = Vector3::zeros();
            w[k] = far[k];
            w[u] = vu;
            w[v] = vv;
            p.at(&w)
        };
        // Skip walls seen edge-on.
        let area = (pt(lim.hi[u], lim.lo[v]) - pt(lim.lo[u], lim.lo[v]))
            .perp(&(pt(lim.lo[u], lim.hi[v]) - pt(lim.lo[u], lim.lo[v])))
            .abs();
        if area < 4.0 {
            continue;
        }
        let step = lim.step[u].min(lim.step[v]);
        for t in ticks::ticks(lim.lo[u], lim.hi[u], step) {
            line(s, pt(t, lim.lo[v]), pt(t, lim.hi[v]), grid);
        }
        for t in ticks::ticks(lim.lo[v], lim.hi[v], step) {
            line(s, pt(lim.lo[u], t), pt(lim.hi[u], t), grid);
        }
        for (a, b) in [
            ((lim.lo[u], lim.lo[v]), (lim.hi[u], lim.lo[v])),
            ((lim.hi[u], lim.lo[v]), (lim.hi[u], lim.hi[v])),
            ((lim.hi[u], lim.hi[v]), (lim.lo[u], lim.hi[v])),
            ((lim.lo[u], lim.hi[v]), (lim.lo[u], lim.lo[v])),
        ] {
            line(s, pt(a.0, a.1), pt(b.0, b.1), edge);
        }
    }
    let centre = p.at(&(0.5 * (lim.lo + lim.hi)));
    // x ticks on the floor edge nearest the viewer, along x: y = near, z = far (floor).
    // y ticks on the floor edge x = near. z ticks on the vertical edge furthest left on the page.
    let mut zcorner = (lim.lo.x, lim.lo.y);
    let mut best = f64::INFINITY;
    for &x in &[lim.lo.x, lim.hi.x] {
        for &y in &[lim.lo.y, lim.hi.y] {
            let px = p.at(&Vector3::new(x, y, lim.lo.z)).x;
            if px < best - 1e-9 {
                best = px;
                zcorner = (x, y);
            }
        }
    }
    for k in 0..3 {
        // x and y ticks along the bottom edges nearest the viewer.
        let base = match k {
            0 => Vector3::new(0.0, near[1], lim.lo.z),
            1 => Vector3::new(near[0], 0.0, lim.lo.z),
            _ => Vector3::new(zcorner.0, zcorner.1, 0.0),
        };
        let at = |t: f64| {
            let mut w = base;
            w[k] = t;
            w
        };
        let a = p.at(&at(lim.lo[k]));
        let b = p.at(&at(lim.hi[k]));
        if (b - a).norm() < 20.0 {
            continue; // seen end-on
        }
        // The edge the ticks sit on (part of a wall outline in most views, not from below).
        line(s, a, b, edge);
        let mid = 0.5 * (a + b);
        let mut out = mid - centre;
        // Push labels away from the box, perpendicular to the edge.
        let dir = (b - a).normalize();
        out -= dir * out.dot(&dir);
        let out = if out.norm() > 1e-9 {
            out.normalize()
        } else {
            Vector2::new(0.0, 1.0)
        };
        let d = ticks::decimals(lim.step[k]);
        let anchor = if out.x < -0.5 {
            "end"
        } else if out.x > 0.5 {
            "start"
        } else {
            "middle"
        };
        let tick_values = ticks::ticks(lim.lo[k], lim.hi[k], lim.step[k]);
        let widest = tick_values
            .iter()
            .map(|t| ticks::label(*t, d).len())
            .max()
            .unwrap_or(1) as f64;
        for t in tick_values {
            let q = p.at(&at(t));
            line(
                s,
                q,
                q + out * 5.0,
                r##"class="tick" stroke="#555555" stroke-width="1""##,
            );
            // The x and y edges meet in the near bottom corner: label it once, on x.
            if k == 1 && (t - near[1]).abs() < 1e-9 * lim.step[1].max(1.0) {
                continue;
            }
            let lp = q + out * 12.0 + Vector2::new(0.0, 4.0);
            text(s, lp, anchor, 10.0, "tick-label", &ticks::label(t, d));
        }
        // Clear the tick labels: their width counts where they stick out sideways.
        let clear = 26.0 + out.x.abs() * 6.0 * widest;
        let lp = mid + out * clear + Vector2::new(0.0, 4.0);
        text(
            s,
            lp,
            "middle",
            13.0,
            "axis-label",
            &format!("{} (m)", AXIS_NAMES[k]),
        );
    }
}

/// RGBA (0..1) shaded by `light` (0..1) as an SVG colour.
fn shade(rgba: [f64; 4], light: f64) -> String {
    let c = |v: f64| ((v * light).clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(rgba[0]), c(rgba[1]), c(rgba[2]))
}

fn draw_config(s: &mut String, p: &Panel, scene: &Scene, ci: usize) {
    let cfg: &SceneConfig = &scene.configs[ci];
    let colour = CONFIG_COLOURS[ci % CONFIG_COLOURS.len()];
    let _ = writeln!(
        s,
        r#"<g class="robot" data-config="{ci}" data-label="{}">"#,
        escape(&cfg.label)
    );
    // Visuals, back to front.
    let toward = p.view.towards_viewer();
    let light_dir = (toward + Vector3::new(0.3, 0.2, 0.6)).normalize();
    let mut items: Vec<(f64, String)> = Vec::new();
    for v in &cfg.visuals {
        let body = escape(&v.body);
        let opacity = if v.rgba[3] < 1.0 {
            format!(r#" fill-opacity="{:.2}""#, v.rgba[3])
        } else {
            String::new()
        };
        match &v.solid {
            Solid::Faces(faces) => {
                for (poly, normal) in faces {
                    let facing = normal.dot(&toward);
                    if facing <= 1e-9 {
                        continue;
                    }
                    let depth = poly.iter().map(|q| p.depth(q)).sum::<f64>() / poly.len() as f64;
                    let light = 0.55 + 0.45 * normal.dot(&light_dir).max(0.0);
                    let fill = shade(v.rgba, light);
                    let pts: Vec<String> = poly
                        .iter()
                        .map(|q| {
                            let a = p.at(q);
                            format!("{},{}", n(a.x), n(a.y))
                        })
                        .collect();
                    items.push((
                        depth,
                        format!(
                            r#"<polygon class="visual {}" data-config="{ci}" data-body="{body}" points="{}" fill="{fill}"{opacity} stroke="{fill}" stroke-width="0.6" stroke-linejoin="round"/>"#,
                            v.kind,
                            pts.join(" ")
                        ),
                    ));
                }
            }
            Solid::Sphere { center, radius } => {
                let c = p.at(center);
                let fill = shade(v.rgba, 0.9);
                items.push((
                    p.depth(center),
                    format!(
                        r#"<circle class="visual sphere" data-config="{ci}" data-body="{body}" cx="{}" cy="{}" r="{}" fill="{fill}"{opacity} stroke="{}" stroke-width="0.8"/>"#,
                        n(c.x),
                        n(c.y),
                        n(radius * p.map.scale),
                        shade(v.rgba, 0.6)
                    ),
                ));
            }
        }
    }
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, e) in items {
        s.push_str(&e);
        s.push('\n');
    }
    // Links, then joint markers.
    for l in &cfg.links {
        let (a, b) = (p.at(&l.from), p.at(&l.to));
        let _ = writeln!(
            s,
            r#"<line class="link" data-config="{ci}" data-body="{}" x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="3.5" stroke-linecap="round"/>"#,
            escape(&l.body),
            n(a.x),
            n(a.y),
            n(b.x),
            n(b.y)
        );
    }
    for l in &cfg.links {
        if let Some(j) = &l.joint {
            let c = p.at(&j.origin);
            match j.kind {
                armlab::JointType::Prismatic => {
                    let _ = writeln!(
                        s,
                        r##"<rect class="joint prismatic" data-config="{ci}" data-body="{}" data-joint="{}" x="{}" y="{}" width="9" height="9" fill="#ffffff" stroke="{colour}" stroke-width="2"/>"##,
                        escape(&l.body),
                        escape(&j.name),
                        n(c.x - 4.5),
                        n(c.y - 4.5)
                    );
                }
                _ => {
                    let _ = writeln!(
                        s,
                        r##"<circle class="joint revolute" data-config="{ci}" data-body="{}" data-joint="{}" cx="{}" cy="{}" r="5" fill="#ffffff" stroke="{colour}" stroke-width="2"/>"##,
                        escape(&l.body),
                        escape(&j.name),
                        n(c.x),
                        n(c.y)
                    );
                }
            }
        }
    }
    // Triads.
    if scene.options.frames {
        for f in &cfg.frames {
            let o = f.pose.translation.vector;
            let po = p.at(&o);
            let r = f.pose.rotation.matrix();
            let _ = writeln!(
                s,
                r#"<g class="triad" data-config="{ci}" data-frame="{}">"#,
                escape(&f.name)
            );
            let mut axes: Vec<(f64, usize)> = (0..3)
                .map(|k| (p.depth(&(o + r.column(k) * scene.triad_length)), k))
                .collect();
            axes.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (_, k) in axes {
                let tip_w = o + r.column(k) * scene.triad_length;
                let tip = p.at(&tip_w);
                let cls = ["axis-x", "axis-y", "axis-z"][k];
                let col = AXIS_COLOURS[k];
                if (tip - po).norm() < 2.0 {
                    // The axis points at or away from the viewer: a dot or a cross.
                    if p.depth(&tip_w) > p.depth(&o) {
                        let _ = writeln!(
                            s,
                            r##"<circle class="{cls} towards" cx="{}" cy="{}" r="4" fill="#ffffff" stroke="{col}" stroke-width="1.5"/><circle cx="{}" cy="{}" r="1.3" fill="{col}"/>"##,
                            n(po.x),
                            n(po.y),
                            n(po.x),
                            n(po.y)
                        );
                    } else {
                        let _ = writeln!(
                            s,
                            r#"<path class="{cls} away" d="M{} {}L{} {}M{} {}L{} {}" stroke="{col}" stroke-width="1.5"/>"#,
                            n(po.x - 3.0),
                            n(po.y - 3.0),
                            n(po.x + 3.0),
                            n(po.y + 3.0),
                            n(po.x - 3.0),
                            n(po.y + 3.0),
                            n(po.x + 3.0),
                            n(po.y - 3.0)
                        );
                    }
                } else {
                    line(
                        s,
                        po,
                        tip,
                        &format!(
                            r#"class="{cls}" stroke="{col}" stroke-width="2" stroke-linecap="round""#
                        ),
                    );
                }
            }
            s.push_str("</g>\n");
        }
    }
    if scene.options.names {
        for f in &cfg.frames {
            let a = p.at(&f.pose.translation.vector);
            let _ = writeln!(
                s,
                r##"<text class="name" data-config="{ci}" data-frame="{}" x="{}" y="{}" font-size="11" fill="#111111" stroke="#ffffff" stroke-width="3" paint-order="stroke">{}</text>"##,
                escape(&f.name),
                n(a.x + 7.0),
                n(a.y - 7.0),
                escape(&f.name)
            );
        }
    }
    s.push_str("</g>\n");
}

fn draw_legend(s: &mut String, scene: &Scene, configs: &[usize]) {
    let x = MARGIN_LEFT + 10.0;
    let mut y = MARGIN_TOP - 18.0;
    let _ = writeln!(s, r#"<g class="legend">"#);
    for &c in configs {
        let colour = CONFIG_COLOURS[c % CONFIG_COLOURS.len()];
        line(
            s,
            Vector2::new(x, y),
            Vector2::new(x + 22.0, y),
            &format!(r#"stroke="{colour}" stroke-width="3.5" stroke-linecap="round""#),
        );
        text(
            s,
            Vector2::new(x + 30.0, y + 4.0),
            "start",
            12.0,
            "legend-label",
            &scene.configs[c].label,
        );
        y += 17.0;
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
