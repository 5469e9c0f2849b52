//! `armlab show ROBOT [--config ..]... --out FILE.svg|FILE.png [--view ..]`: the toolbox's `show`.

use crate::common;
use anyhow::{Context, Result};
use armlab_viz::scene::MAX_CONFIGURATIONS;
use armlab_viz::svg::MAX_PANELS;
use armlab_viz::{
    build_scene, render_svg, write_figure, Format, Layout, SceneOptions, Style, View, VizError,
};
use std::path::PathBuf;

/// `on` or `off`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    /// On.
    On,
    /// Off.
    Off,
}

/// Arguments of `armlab show`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// A configuration q1,...,qn (radians unless --degrees) or `home`. Repeat to overlay several
    /// configurations in distinct colours (or panels with --side-by-side), at most 64 (16 side
    /// by side). Default: home.
    #[arg(long, allow_hyphen_values = true)]
    pub config: Vec<String>,
    /// Read --config values in degrees.
    #[arg(long)]
    pub degrees: bool,
    /// The output file; its extension (.svg or .png) sets the format.
    #[arg(long)]
    pub out: PathBuf,
    /// The view: 3d (default), xy, xz or yz.
    #[arg(long, default_value = "3d")]
    pub view: String,
    /// 3-D view azimuth in degrees (MATLAB's `view(az, el)`; default -37.5).
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<f64>,
    /// 3-D view elevation in degrees (default 30).
    #[arg(long, allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    /// Draw each configuration in its own panel, side by side, instead of overlaying them.
    #[arg(long)]
    pub side_by_side: bool,
    /// Write body names beside their frames.
    #[arg(long)]
    pub names: bool,
    /// Do not draw the frame triads.
    #[arg(long)]
    pub no_frames: bool,
    /// Draw the visual geometry (meshes, boxes, cylinders, spheres), lit and depth-sorted
    /// under the frames, as MATLAB's `show(robot, 'Visuals', 'on')`; `off` draws the stick
    /// figure alone.
    #[arg(long, value_enum, default_value = "on")]
    pub visuals: OnOff,
    /// The same as `--visuals off` (kept for older scripts).
    #[arg(long, hide = true, conflicts_with = "visuals")]
    pub no_visuals: bool,
    /// A title over the figure.
    #[arg(long)]
    pub title: Option<String>,
    /// Print JSON: `{"robot", "out", "format": "svg"|"png", "view", "configs": [[..], ..],
    /// "notes": [..]}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    // Check everything cheap before any work: format, view, then the robot and configs.
    let format = Format::from_path(&a.out)?;
    let view = View::parse(&a.view, a.azimuth, a.elevation)?;
    if a.config.len() > MAX_CONFIGURATIONS {
        return Err(VizError::TooManyConfigurations {
            got: a.config.len(),
            max: MAX_CONFIGURATIONS,
        }
        .into());
    }
    if a.side_by_side && a.config.len() > MAX_PANELS {
        return Err(VizError::TooManyPanels {
            got: a.config.len(),
            max: MAX_PANELS,
        }
        .into());
    }
    let tree = common::load_tree(&a.robot, &a.desc)?;
    let model = tree
        .compile()
        .with_context(|| format!("robot '{}' does not compile", a.robot))?;
    let texts: Vec<Option<&str>> = if a.config.is_empty() {
        vec![None]
    } else {
        a.config.iter().map(|s| Some(s.as_str())).collect()
    };
    let mut configs = Vec::with_capacity(texts.len());
    let mut labels = Vec::with_capacity(texts.len());
    for (k, t) in texts.iter().enumerate() {
        // parse_config's own messages name `--config`; only the number is added, and only
        // when there are several.
        let q = match common::parse_config(&model, *t, a.degrees) {
            Err(e) if texts.len() > 1 => {
                let msg = format!("{e:#}");
                let rest = msg.strip_prefix("--config: ").unwrap_or(&msg);
                anyhow::bail!("--config number {}: {rest}", k + 1)
            }
            r => r?,
        };
        labels.push(match t {
            None | Some("home") => "home configuration".to_string(),
            Some(s) => format!("q = [{}]{}", s.trim(), if a.degrees { " deg" } else { "" }),
        });
        configs.push(q);
    }
    let options = SceneOptions {
        frames: !a.no_frames,
        visuals: a.visuals == OnOff::On && !a.no_visuals,
        names: a.names,
        ..SceneOptions::default()
    };
    let scene = build_scene(&model, &configs, &labels, &options)?;
    for note in &scene.notes {
        eprintln!("warning: {note}");
    }
    let layout = if a.side_by_side {
        Layout::SideBySide
    } else {
        Layout::Overlay
    };
    let style = Style {
        title: a.title.clone(),
        ..Style::default()
    };
    let svg = render_svg(&scene, &view, layout, &style);
    write_figure(&a.out, &svg)?;
    if a.json {
        common::print_json(&serde_json::json!({
            "robot": a.robot,
            "out": a.out.display().to_string(),
            "format": match format { Format::Svg => "svg", Format::Png => "png" },
            "view": view.describe(),
            "configs": configs,
            "notes": scene.notes,
        }))
    } else {
        outln!("wrote {}", a.out.display());
        Ok(())
    }
}
