//! `armlab import FILE`: validates a URDF file and prints its details and warnings.

use crate::common;
use anyhow::Result;

/// Arguments of `armlab import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The URDF or xacro file. `package://` meshes are looked up among --package, along
    /// ROS_PACKAGE_PATH and --package-path.
    pub file: String,
    /// Extra package search directories (repeatable), searched after ROS_PACKAGE_PATH.
    #[arg(long = "package-path")]
    pub package_path: Vec<String>,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// Print JSON: `{"file", "robot", "base", "num_bodies", "nq", "joints": [names in
    /// configuration order], "lower": [..], "upper": [..] (null for an infinite bound),
    /// "rows": [details rows as in `details --json`], "warnings": [{"line", "column", "element",
    /// "message"}]}`. Errors still print one line on stderr and exit 1.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let mut opts = a.desc.import_options()?;
    for p in &a.package_path {
        opts.search_path.push(p);
    }
    let imp = if armlab_urdf::xacro::is_xacro_path(&a.file) {
        armlab_urdf::import_xacro_file(&a.file, &opts, &a.desc.xacro_options()?)?
    } else {
        armlab_urdf::import_file(&a.file, &opts)?
    };
    let model = imp.tree.compile()?;
    let d = imp.tree.details();
    if a.json {
        let finite = |v: &[f64]| -> Vec<Option<f64>> {
            v.iter().map(|x| x.is_finite().then_some(*x)).collect()
        };
        let warnings: Vec<serde_json::Value> = imp
            .warnings
            .iter()
            .map(|w| {
                serde_json::json!({
                    "line": w.pos.line, "column": w.pos.column,
                    "element": w.element, "message": w.message,
                })
            })
            .collect();
        let v = serde_json::json!({
            "file": a.file,
            "robot": imp.robot.name,
            "base": imp.tree.base_name(),
            "num_bodies": d.num_bodies,
            "nq": model.nq(),
            "joints": model.config_joint_names(),
            "lower": finite(model.lower_limits()),
            "upper": finite(model.upper_limits()),
            "rows": d.rows,
            "warnings": warnings,
        });
        common::print_json(&v)
    } else {
        outln!(
            "{}: robot '{}', base '{}', {} bodies, {} joint variables",
            a.file,
            imp.robot.name,
            imp.tree.base_name(),
            d.num_bodies,
            model.nq()
        );
        for w in &imp.warnings {
            outln!("warning: {}:{w}", w.file.as_deref().unwrap_or(&a.file));
        }
        outln!();
        out!("{d}");
        Ok(())
    }
}
