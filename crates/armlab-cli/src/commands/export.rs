//! `armlab export ROBOT [--out FILE]`: writes a robot as URDF.

use crate::common;
use anyhow::Result;

/// Arguments of `armlab export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// The URDF file to write (default: standard output), replaced whole or not at all (a
    /// temporary file beside it and a rename).
    #[arg(long)]
    pub out: Option<String>,
    /// The `<robot name>` (default: ROBOT's file stem or built-in name).
    #[arg(long)]
    pub name: Option<String>,
    /// Print JSON after writing: `{"robot", "out", "links", "joints", "warnings": [..]}`
    /// (requires --out).
    #[arg(long, requires = "out")]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let tree = common::load_tree(&a.robot, &a.desc)?;
    let name = a.name.clone().unwrap_or_else(|| {
        std::path::Path::new(&a.robot)
            .file_stem()
            .map_or_else(|| a.robot.clone(), |s| s.to_string_lossy().into_owned())
    });
    let ex = armlab_urdf::to_urdf_string(&tree, &name);
    for w in &ex.warnings {
        eprintln!("warning: {w}");
    }
    match &a.out {
        None => out!("{}", ex.urdf),
        Some(path) => {
            // Whole or not at all: a full disk leaves the previous file, not a truncated URDF.
            armlab_io::write_atomic(path, ex.urdf.as_bytes())?;
            let links = ex.urdf.matches("<link ").count();
            let joints = ex.urdf.matches("<joint ").count();
            if a.json {
                common::print_json(&serde_json::json!({
                    "robot": name, "out": path, "links": links, "joints": joints,
                    "warnings": ex.warnings,
                }))?;
            } else {
                outln!("wrote {path}: robot '{name}', {links} links, {joints} joints");
            }
        }
    }
    Ok(())
}
