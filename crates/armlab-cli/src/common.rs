//! Helpers shared by the commands: loading a robot, parsing configurations, printing.

use anyhow::{bail, Context, Result};
use armlab::{Model, RigidBodyTree};

/// Whether ROBOT names a file rather than a built-in robot (the library's one rule,
/// [`armlab_urdf::load::RobotSource::classify`]: it contains a path separator or ends in
/// `.urdf` or `.xacro`).
pub fn is_urdf_path(robot: &str) -> bool {
    armlab_urdf::load::RobotSource::classify(robot).is_file()
}

/// The options every command that takes a ROBOT has for description files: packages and xacro
/// arguments (`--package NAME=DIR`, `--xacro-arg NAME=VALUE`, both repeatable).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct DescriptionArgs {
    /// A ROS package for `$(find NAME)` and `package://NAME/...` in a xacro or URDF ROBOT,
    /// found before the file's own package and ROS_PACKAGE_PATH (repeatable).
    #[arg(long = "package", value_name = "NAME=DIR")]
    pub packages: Vec<String>,
    /// A value for `$(arg NAME)` in a xacro ROBOT, overriding its `xacro:arg` default
    /// (repeatable).
    #[arg(long = "xacro-arg", value_name = "NAME=VALUE")]
    pub xacro_args: Vec<String>,
    /// A directory meshes may be read from, besides the description's own directory and its
    /// packages (repeatable); mesh files anywhere else are refused (reported as not found).
    #[arg(long = "mesh-root", value_name = "DIR")]
    pub mesh_roots: Vec<std::path::PathBuf>,
}

impl DescriptionArgs {
    /// The library's load options from `--package`, `--xacro-arg` and `--mesh-root`.
    pub fn load_options(&self) -> Result<armlab_urdf::load::LoadOptions> {
        let mut o = armlab_urdf::load::LoadOptions::default();
        for p in &self.packages {
            o.add_package_arg(p)?;
        }
        for a in &self.xacro_args {
            o.add_xacro_arg(a)?;
        }
        o.mesh_roots.clone_from(&self.mesh_roots);
        Ok(o)
    }

    /// Import options: `ROS_PACKAGE_PATH` plus the `--package` directories and mesh roots.
    pub fn import_options(&self) -> Result<armlab_urdf::ImportOptions> {
        Ok(self.load_options()?.import_options())
    }

    /// Xacro options: the `--xacro-arg` values.
    pub fn xacro_options(&self) -> Result<armlab_urdf::xacro::XacroOptions> {
        Ok(self.load_options()?.xacro_options())
    }
}

/// Loads ROBOT through the library's one loader ([`armlab_urdf::load::load_robot`]): a
/// built-in name (`mover6`, `lab-task1`), a URDF file or a xacro file, whose `package://`
/// meshes and `$(find ..)` packages are looked up among the `--package` ones, the file's own
/// package (xacro) and along `ROS_PACKAGE_PATH`. The importer's warnings are printed on
/// stderr, one line each.
pub fn load_tree(robot: &str, desc: &DescriptionArgs) -> Result<RigidBodyTree> {
    let loaded = armlab_urdf::load::load_robot(robot, &desc.load_options()?)?;
    for w in loaded.warning_lines() {
        eprintln!("warning: {w}");
    }
    Ok(loaded.tree)
}

/// Loads and compiles ROBOT.
pub fn load_model(robot: &str, desc: &DescriptionArgs) -> Result<Model> {
    let tree = load_tree(robot, desc)?;
    tree.compile()
        .with_context(|| format!("robot '{robot}' does not compile"))
}

/// `ROBOT [--config ..] [--degrees]`, shared by the commands that evaluate one configuration.
#[derive(Debug, clap::Args)]
pub struct RobotAt {
    /// A built-in robot name (mover6, lab-task1), a URDF file or a xacro file.
    pub robot: String,
    #[command(flatten)]
    pub desc: DescriptionArgs,
    /// Joint values q1,...,qn (radians unless --degrees), or `home` (the default).
    #[arg(long, allow_hyphen_values = true)]
    pub config: Option<String>,
    /// Read --config in degrees.
    #[arg(long)]
    pub degrees: bool,
}

impl RobotAt {
    /// The configuration, checked against `model` (see [`parse_config`]).
    pub fn config(&self, model: &Model) -> Result<Vec<f64>> {
        parse_config(model, self.config.as_deref(), self.degrees)
    }
}

/// The body named by `--body`, or the model's last body (the toolbox's usual end effector).
pub fn body_or_last(model: &Model, body: Option<&str>) -> Result<String> {
    match body {
        Some(b) => Ok(b.to_string()),
        None => model
            .last_body()
            .map(|f| model.frame_name(f).to_string())
            .context("the robot has no bodies"),
    }
}

/// Parses `--config`: `home` or comma-separated numbers (radians, or degrees with `degrees`).
/// Checks the length and finiteness, and warns on stderr for values outside the limits.
pub fn parse_config(model: &Model, text: Option<&str>, degrees: bool) -> Result<Vec<f64>> {
    parse_config_as(model, text, degrees, "--config")
}

/// [`parse_config`] for an option spelled `what` (`--q` for `collide` and `dynamics`, whose
/// `--config` is an alias): its errors name `what`.
pub fn parse_config_as(
    model: &Model,
    text: Option<&str>,
    degrees: bool,
    what: &str,
) -> Result<Vec<f64>> {
    let q = match text.map(str::trim) {
        None | Some("home") => model.home_configuration(),
        Some(s) => {
            let mut v = parse_numbers(s, what)?;
            if degrees {
                v.iter_mut().for_each(|x| *x = x.to_radians());
            }
            v
        }
    };
    model.check_config(&q).context(what.to_string())?;
    for w in model.limit_violations(&q) {
        eprintln!("warning: {w}");
    }
    Ok(q)
}

/// Which of `names` (an option and its aliases, `["--q", "--config"]`) the command line used,
/// as `--name VALUE` or `--name=VALUE` before any `--`; `names[0]` if none, so that a message
/// names the option as the user typed it.
pub fn option_used(names: &[&'static str]) -> &'static str {
    let args: Vec<String> = std::env::args_os()
        .skip(1)
        .filter_map(|a| a.into_string().ok())
        .take_while(|a| a != "--")
        .collect();
    names
        .iter()
        .copied()
        .find(|n| {
            args.iter()
                .any(|a| a == n || a.strip_prefix(n).is_some_and(|r| r.starts_with('=')))
        })
        .unwrap_or(names[0])
}

/// Parses comma-separated numbers, naming the option and the bad item in the error.
pub fn parse_numbers(s: &str, what: &str) -> Result<Vec<f64>> {
    if s.trim().is_empty() {
        bail!("{what}: no numbers given");
    }
    s.split(',')
        .map(|item| {
            let t = item.trim();
            let v: f64 = t
                .parse()
                .map_err(|_| anyhow::anyhow!("{what}: '{t}' is not a number"))?;
            if !v.is_finite() {
                bail!("{what}: '{t}' is not a finite number");
            }
            Ok(v)
        })
        .collect()
}

/// A number printed short in messages: integers as they are, floats as [`armlab::error::Short`]
/// (`1e308`, not its 309 digits).
pub trait RangeBound: Copy + PartialOrd + std::str::FromStr + Send + Sync + 'static {
    /// The value as a message shows it.
    fn show(self) -> String;
}

macro_rules! int_bound {
    ($($t:ty),*) => {$(
        impl RangeBound for $t {
            fn show(self) -> String {
                self.to_string()
            }
        }
    )*};
}
int_bound!(u8, u16, u32, u64, usize, i64);

impl RangeBound for f64 {
    fn show(self) -> String {
        armlab::error::Short(self).to_string()
    }
}

/// The one range check of numeric command-line options: a clap value parser that accepts a
/// number in `lo..=hi` (NaN is never in range) and otherwise refuses it with one line, which
/// clap prefixes with the option's name: `invalid value '0' for '--samples <SAMPLES>': 0 is
/// outside 1..=1000000`. Every numeric option of every command goes through it (the ranges
/// are listed in docs/limits.md).
pub fn in_range<T: RangeBound>(
    lo: T,
    hi: T,
) -> impl Fn(&str) -> std::result::Result<T, String> + Clone + Send + Sync + 'static {
    move |s: &str| {
        let t = s.trim();
        let v: T = t.parse().map_err(|_| {
            format!(
                "'{}' is not a number in {}..={}",
                short_text(t),
                lo.show(),
                hi.show()
            )
        })?;
        if v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(format!(
                "{} is outside {}..={}",
                short_text(t),
                lo.show(),
                hi.show()
            ))
        }
    }
}

/// A user's text as a message quotes it: at most 40 characters (then `...`), so that a huge
/// argument does not make a huge message.
pub fn short_text(t: &str) -> String {
    match t.char_indices().nth(40) {
        Some((i, _)) => format!("{}...", &t[..i]),
        None => t.to_string(),
    }
}

/// A 4x4 matrix as 4 rows of 4 numbers (the JSON `tform` layout).
pub fn tform_rows(t: &nalgebra::Matrix4<f64>) -> Vec<Vec<f64>> {
    (0..4)
        .map(|r| (0..4).map(|c| t[(r, c)]).collect())
        .collect()
}

/// Prints a matrix with aligned columns.
pub fn print_matrix<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) {
    for r in 0..m.nrows() {
        let row: Vec<String> = (0..m.ncols())
            .map(|c| {
                let v = m[(r, c)];
                let v = if v.abs() < 5e-16 { 0.0 } else { v };
                format!("{v:>10.6}")
            })
            .collect();
        outln!("{}", row.join(" "));
    }
}

/// Prints a JSON value on stdout.
pub fn print_json(v: &serde_json::Value) -> Result<()> {
    outln!("{}", serde_json::to_string_pretty(v)?);
    Ok(())
}

/// Writes `args` to stdout (what the `outln!` and `out!` macros expand to). A closed stdout (a broken
/// pipe, as in `armlab fk mover6 | head -c1`) is the reader saying it has read enough: the
/// process exits at once with status 0 and prints nothing, rather than panicking as `println!`
/// does. Any other write error ends it with one `error:` line on stderr and status 1.
pub fn write_stdout(args: std::fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}
