//! `armlab`: robot manipulator kinematics from the terminal.
//!
//! Every command prints human-readable text by default and a stable JSON document with `--json`
//! (schemas in `docs/cli-json.md`). Errors print one line on stderr and exit with status 1 (2 for
//! usage errors).

/// `println!` for the CLI's output: see [`common::write_stdout`] (a broken pipe exits quietly).
macro_rules! outln {
    () => {
        $crate::common::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::common::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` for the CLI's output: see [`common::write_stdout`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::common::write_stdout(format_args!($($arg)*))
    };
}

mod commands;
mod common;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Robot manipulator kinematics: rigid body trees, FK, Jacobians, IK.
#[derive(Debug, Parser)]
#[command(name = "armlab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the tree's details table (the toolbox's `showdetails`).
    Details(commands::details::Args),
    /// Write a robot as URDF (the toolbox's `exportrobot`).
    Export(commands::export::Args),
    /// Validate a URDF file and print its details, warnings or errors (the toolbox's `importrobot`).
    Import(commands::import::Args),
    /// Collision check at one configuration (MATLAB's `checkCollision`): self and world
    /// (`--scene`, a MoveIt PlanningScene YAML), with an SRDF's disabled pairs.
    Collide(commands::collide::Args),
    /// Forward kinematics: the pose of a body, optionally relative to another frame.
    Fk(commands::fk::Args),
    /// Inverse kinematics: a configuration that puts a body at a target pose.
    Ik(commands::ik::Args),
    /// Generalized IK: a configuration that meets a list of constraints (JSON file).
    Gik(commands::gik::Args),
    /// Reliability and speed of the IK solvers on random reachable poses.
    Bench(commands::bench::Args),
    /// The geometric Jacobian of a body (6 x n, angular rows first, base frame).
    Jacobian(commands::jacobian::Args),
    /// Rigid-body dynamics: joint torques, accelerations, the mass matrix or the centre of mass.
    Dynamics(commands::dynamics::Args),
    /// A random configuration within the joint limits (seeded, reproducible).
    Random(commands::random::Args),
    /// Drive the Mover6 (or a simulated one): status, enable, reference, jog, move.
    Robot(commands::robot::Args),
    /// A simulated Mover6 served over socketcand (TCP) for `armlab robot`.
    Sim(commands::sim::Args),
    /// Run the whole lab sheet and write its report with figures (default folder lab-report/).
    Lab(commands::lab::Args),
    /// The Mover6 bridge node on ROS 2 (ros2-client over RustDDS; no ROS install needed).
    Ros2(commands::ros::Args),
    /// The Mover6 bridge node on ROS 1 (rosrust; needs a ROS master).
    Ros1(commands::ros::Args),
    /// Draw the robot (the toolbox's `show`) to an SVG or PNG file.
    Show(commands::show::Args),
    /// Joint trajectories through waypoints: trapvel, cubic, quintic, bspline (the toolbox's
    /// `trapveltraj`, `cubicpolytraj`, `quinticpolytraj`, `bsplinepolytraj`).
    Traj(commands::traj::Args),
    /// Serve the robot in the browser: sliders, an IK-dragged marker, branches, stored
    /// configurations, the live arm (MATLAB's `interactiveRigidBodyTree`).
    View(commands::view::Args),
}

/// The command line, with negative numbers taken as values by every command: `--samples -5` then
/// reaches the option's range check and is refused naming the range, rather than being
/// reported by clap as an unknown argument `-5`.
fn command() -> clap::Command {
    fn negative_numbers(c: clap::Command) -> clap::Command {
        c.allow_negative_numbers(true)
            .mut_subcommands(negative_numbers)
    }
    negative_numbers(Cli::command())
}

fn main() -> ExitCode {
    let parsed = command()
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    let cli = match parsed {
        Ok(cli) => cli,
        // --help and --version print as clap formats them, on stdout.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            eprintln!("{}", usage_error_line(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Details(a) => commands::details::run(a),
        Command::Export(a) => commands::export::run(a),
        Command::Import(a) => commands::import::run(a),
        Command::Collide(a) => commands::collide::run(a),
        Command::Fk(a) => commands::fk::run(a),
        Command::Ik(a) => commands::ik::run(a),
        Command::Gik(a) => commands::gik::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Jacobian(a) => commands::jacobian::run(a),
        Command::Dynamics(a) => commands::dynamics::run(a),
        Command::Random(a) => commands::random::run(a),
        Command::Robot(a) => commands::robot::run(a),
        Command::Sim(a) => commands::sim::run(a),
        Command::Ros2(a) => commands::ros::run(a, commands::ros::Flavour::Ros2),
        Command::Ros1(a) => commands::ros::run(a, commands::ros::Flavour::Ros1),
        Command::Show(a) => commands::show::run(a),
        Command::View(a) => commands::view::run(a),
        Command::Lab(a) => commands::lab::run(a),
        Command::Traj(a) => commands::traj::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, the whole cause chain, no backtrace.
            let msg = format!("{e:#}").replace('\n', " ");
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

/// A command-line usage error as one line: clap's message, its tip and the usage it prints on
/// separate lines are joined; the "For more information" trailer is dropped.
fn usage_error_line(rendered: &str) -> String {
    let mut parts = Vec::new();
    for line in rendered.lines().map(str::trim) {
        if line.is_empty() || line.starts_with("For more information") {
            continue;
        }
        match line.strip_prefix("Usage:") {
            Some(usage) => parts.push(format!("(usage: {})", usage.trim())),
            None => parts.push(line.to_string()),
        }
    }
    parts.join(" ")
}
