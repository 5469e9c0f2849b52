//! `armlab lab [--out DIR] [--seed N]`: the whole lab sheet as one report.

use anyhow::Result;
use armlab_lab::{run_lab, LabOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `armlab lab`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The output folder: report.md, report.html and figures/ (created if missing).
    #[arg(long, default_value = "lab-report")]
    pub out: PathBuf,
    /// Seed of Task 4's random configuration, random restarts and initial guesses. The same
    /// seed gives the same report, byte for byte.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON: `{"dir", "markdown", "html", "figures": [..]}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("{bar:30.cyan/blue} {pos}/{len} {msg}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    let out = run_lab(
        &LabOptions {
            out_dir: a.out.clone(),
            seed: a.seed,
        },
        &mut |p| {
            bar.set_length(p.total as u64);
            bar.set_message(p.message.to_string());
            bar.set_position(p.done as u64);
        },
    );
    bar.finish_and_clear();
    let out = out?;
    if a.json {
        crate::common::print_json(&serde_json::json!({
            "dir": out.dir.display().to_string(),
            "markdown": out.markdown.display().to_string(),
            "html": out.html.display().to_string(),
            "figures": out.figures.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
        }))
    } else {
        outln!(
            "lab report written to {}/ (report.md, report.html, figures/: {} pictures as SVG and PNG)",
            out.dir.display().to_string().trim_end_matches('/'),
            out.figures.len() / 2
        );
        Ok(())
    }
}
