//! `armlab gik ROBOT --constraints FILE.json [--initial-guess home|q1,..] [--solver bfgs|lm]
//! [--seed N] [--json]`: generalized IK (the toolbox's `generalizedInverseKinematics`).
//!
//! The constraint file is a JSON list of objects, each with a `type` and the toolbox's property
//! names in snake case (see docs/gik.md); omitted properties take the toolbox's defaults. Every
//! object is read with `deny_unknown_fields`; an error names the constraint's index (from 0),
//! its type and the field. Bounded input: at most [`MAX_FILE_BYTES`] bytes and
//! [`MAX_CONSTRAINTS`] constraints.

use crate::commands::ik::parse_initial_guess;
use crate::common;
use anyhow::{bail, Context, Result};
use armlab::ik::gik::{
    Aiming, CartesianBounds, Constraint, DistanceBounds, JointBounds, OrientationTarget,
    PoseTarget, PositionTarget,
};
use armlab::ik::{Algorithm, IkParams, IkWarning};
use armlab::spatial::{tform_to_pose, Pose, Tform};
use armlab::Model;
use serde::de::DeserializeOwned;
use serde::Deserialize;

/// The largest constraint file read, bytes (1 MiB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// The most constraints in one file.
pub const MAX_CONSTRAINTS: usize = 256;

/// Which solver `--solver` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Solver {
    /// BFGS gradient projection (the toolbox's default).
    Bfgs,
    /// Error-damped Levenberg-Marquardt.
    Lm,
}

/// Arguments of `armlab gik`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot name (mover6, lab-task1) or a URDF file.
    pub robot: String,
    #[command(flatten)]
    pub desc: common::DescriptionArgs,
    /// The constraints: a JSON file holding a list of constraint objects (docs/gik.md).
    #[arg(long)]
    pub constraints: String,
    /// Initial guess: `home` or q1,...,qn (radians).
    #[arg(long, allow_hyphen_values = true, default_value = "home")]
    pub initial_guess: String,
    /// The solver.
    #[arg(long, value_enum, default_value = "bfgs")]
    pub solver: Solver,
    /// Seed of the random-restart stream (the same seed gives the same answer).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON: `{"config": [..], "info": {"iterations": n, "num_random_restarts": n,
    /// "constraint_violations": [{"type": t, "violation": x}], "exit_flag": n,
    /// "status": "success"|"best available"}}`.
    #[arg(long)]
    pub json: bool,
}

// --- the file's objects: every field optional here, so that one field can be checked alone --

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseSpec {
    end_effector: Option<String>,
    reference_body: Option<String>,
    target_transform: Option<[[f64; 4]; 4]>,
    orientation_tolerance: Option<f64>,
    position_tolerance: Option<f64>,
    weights: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PositionSpec {
    end_effector: Option<String>,
    reference_body: Option<String>,
    target_position: Option<[f64; 3]>,
    position_tolerance: Option<f64>,
    weights: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OrientationSpec {
    end_effector: Option<String>,
    reference_body: Option<String>,
    target_orientation: Option<[f64; 4]>,
    orientation_tolerance: Option<f64>,
    weights: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AimingSpec {
    end_effector: Option<String>,
    reference_body: Option<String>,
    target_point: Option<[f64; 3]>,
    angular_tolerance: Option<f64>,
    weights: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointBoundsSpec {
    bounds: Option<Vec<[f64; 2]>>,
    weights: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CartesianSpec {
    end_effector: Option<String>,
    reference_body: Option<String>,
    target_transform: Option<[[f64; 4]; 4]>,
    bounds: Option<[[f64; 2]; 3]>,
    weights: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DistanceSpec {
    end_effector: Option<String>,
    reference_body: Option<String>,
    bounds: Option<[f64; 2]>,
    weights: Option<f64>,
}

/// The `type`s of the file.
const TYPES: &str = "pose_target, position_target, orientation_target, aiming, joint_bounds, cartesian_bounds, distance_bounds";

/// Reads one object as `T`; on failure, finds the field at fault by reading each alone.
fn spec<T: DeserializeOwned>(
    obj: &serde_json::Map<String, serde_json::Value>,
    at: &str,
) -> Result<T> {
    match serde_json::from_value::<T>(serde_json::Value::Object(obj.clone())) {
        Ok(t) => Ok(t),
        Err(whole) => {
            for (k, v) in obj {
                let mut one = serde_json::Map::new();
                one.insert(k.clone(), v.clone());
                if let Err(e) = serde_json::from_value::<T>(serde_json::Value::Object(one)) {
                    bail!("{at}, {k}: {e}");
                }
            }
            bail!("{at}: {whole}")
        }
    }
}

fn required(v: Option<String>, at: &str, field: &str) -> Result<String> {
    v.with_context(|| format!("{at}: missing field `{field}`"))
}

fn transform(v: Option<[[f64; 4]; 4]>, at: &str) -> Result<Pose> {
    match v {
        None => Ok(Pose::identity()),
        Some(rows) => {
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            Ok(tform_to_pose(
                &Tform::from_row_slice(&flat),
                &format!("{at}, target_transform"),
            )?)
        }
    }
}

/// Parses the constraint file's text into constraints for `model` (defaults from the toolbox;
/// the library checks values, bodies and shapes when the constraints are set).
pub fn parse_constraints(model: &Model, text: &str, file: &str) -> Result<Vec<Constraint>> {
    let list: Vec<serde_json::Value> = serde_json::from_str(text)
        .with_context(|| format!("{file}: not a JSON list of constraint objects"))?;
    if list.len() > MAX_CONSTRAINTS {
        bail!(
            "{file}: {} constraints, at most {MAX_CONSTRAINTS} are read",
            list.len()
        );
    }
    let mut out = Vec::with_capacity(list.len());
    for (i, v) in list.into_iter().enumerate() {
        let serde_json::Value::Object(mut obj) = v else {
            bail!("{file}: constraints[{i}] is not an object");
        };
        let kind = match obj.remove("type") {
            Some(serde_json::Value::String(s)) => s,
            Some(other) => bail!("{file}: constraints[{i}], type: expected a string, got {other}"),
            None => bail!("{file}: constraints[{i}]: missing field `type` (one of {TYPES})"),
        };
        let at = format!("{file}: constraints[{i}] ({kind})");
        let c: Constraint = match kind.as_str() {
            "pose_target" => {
                let s: PoseSpec = spec(&obj, &at)?;
                let mut c = PoseTarget::new(required(s.end_effector, &at, "end_effector")?);
                c.reference_body = s.reference_body;
                c.target_transform = transform(s.target_transform, &at)?;
                c.orientation_tolerance = s.orientation_tolerance.unwrap_or(0.0);
                c.position_tolerance = s.position_tolerance.unwrap_or(0.0);
                c.weights = s.weights.unwrap_or([1.0, 1.0]);
                c.into()
            }
            "position_target" => {
                let s: PositionSpec = spec(&obj, &at)?;
                let mut c = PositionTarget::new(required(s.end_effector, &at, "end_effector")?);
                c.reference_body = s.reference_body;
                c.target_position = s.target_position.unwrap_or([0.0; 3]);
                c.position_tolerance = s.position_tolerance.unwrap_or(0.0);
                c.weights = s.weights.unwrap_or(1.0);
                c.into()
            }
            "orientation_target" => {
                let s: OrientationSpec = spec(&obj, &at)?;
                let mut c = OrientationTarget::new(required(s.end_effector, &at, "end_effector")?);
                c.reference_body = s.reference_body;
                c.target_orientation = s.target_orientation.unwrap_or([1.0, 0.0, 0.0, 0.0]);
                c.orientation_tolerance = s.orientation_tolerance.unwrap_or(0.0);
                c.weights = s.weights.unwrap_or(1.0);
                c.into()
            }
            "aiming" => {
                let s: AimingSpec = spec(&obj, &at)?;
                let mut c = Aiming::new(required(s.end_effector, &at, "end_effector")?);
                c.reference_body = s.reference_body;
                c.target_point = s.target_point.unwrap_or([0.0; 3]);
                c.angular_tolerance = s.angular_tolerance.unwrap_or(0.0);
                c.weights = s.weights.unwrap_or(1.0);
                c.into()
            }
            "joint_bounds" => {
                let s: JointBoundsSpec = spec(&obj, &at)?;
                let mut c = JointBounds::new(model);
                if let Some(b) = s.bounds {
                    c.bounds = b;
                }
                if let Some(w) = s.weights {
                    c.weights = w;
                }
                c.into()
            }
            "cartesian_bounds" => {
                let s: CartesianSpec = spec(&obj, &at)?;
                let mut c = CartesianBounds::new(required(s.end_effector, &at, "end_effector")?);
                c.reference_body = s.reference_body;
                c.target_transform = transform(s.target_transform, &at)?;
                c.bounds = s.bounds.unwrap_or([[0.0; 2]; 3]);
                c.weights = s.weights.unwrap_or([1.0; 3]);
                c.into()
            }
            "distance_bounds" => {
                let s: DistanceSpec = spec(&obj, &at)?;
                let mut c = DistanceBounds::new(required(s.end_effector, &at, "end_effector")?);
                c.reference_body = s.reference_body;
                c.bounds = s.bounds.unwrap_or([0.0, 0.0]);
                c.weights = s.weights.unwrap_or(1.0);
                c.into()
            }
            other => bail!("{file}: constraints[{i}]: unknown type '{other}' (one of {TYPES})"),
        };
        out.push(c);
    }
    Ok(out)
}

/// Reads the constraint file: a regular file (never a FIFO, device or folder) of at most
/// [`MAX_FILE_BYTES`] bytes of UTF-8 text, through the one bounded reader.
fn read_file(path: &str) -> Result<String> {
    Ok(armlab_io::read_bounded_text(path, MAX_FILE_BYTES)?)
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = common::load_model(&a.robot, &a.desc)?;
    let text = read_file(&a.constraints)?;
    let constraints = parse_constraints(&model, &text, &a.constraints)?;
    let q0 = parse_initial_guess(&model, &a.initial_guess)?;
    let algorithm = match a.solver {
        Solver::Bfgs => Algorithm::Bfgs,
        Solver::Lm => Algorithm::LevenbergMarquardt,
    };
    let mut params = IkParams::for_algorithm(algorithm);
    params.seed = a.seed;
    let model = std::sync::Arc::new(model);
    // The one constructor of every solver; the end effector only matters to the closed form.
    let ee = model.tool_body().unwrap_or(armlab::FrameId::BASE);
    let mut solver = armlab::ik::new_solver(
        model.clone(),
        armlab::ik::SolverChoice::generalized(algorithm.try_into()?),
        params,
        ee,
    )?;
    let gik = solver
        .as_generalized_mut()
        .context("new_solver built no generalized solver")?;
    let (sol, violations) = gik
        .solve_constraints(&constraints, &q0)
        .with_context(|| a.constraints.clone())?;
    let names = model.config_joint_names();
    for w in &sol.warnings {
        if let IkWarning::InitialGuessClamped {
            index,
            given,
            clamped,
        } = w
        {
            eprintln!(
                "warning: initial guess of joint '{}' ({}) is outside its bounds; clamped to {}",
                names[*index],
                armlab::error::Short(*given),
                armlab::error::Short(*clamped)
            );
        }
    }
    // A violation that overflowed (a target 1e308 m away) is refused, not printed as inf or
    // written as JSON null where the schema says number.
    for (i, v) in violations.as_slice().iter().enumerate() {
        if !v.violation.is_finite() {
            bail!(
                "{}: constraints[{i}] ({}): its violation overflows (is not finite): targets and bounds must be within reach of a finite distance",
                a.constraints,
                v.kind.as_str()
            );
        }
    }
    if let Some(x) = sol.config.iter().find(|x| !x.is_finite()) {
        bail!(
            "{}: the solver returned a non-finite joint value ({})",
            a.constraints,
            armlab::error::Short(*x)
        );
    }
    let r = &sol.report;
    if a.json {
        let v: Vec<serde_json::Value> = violations
            .as_slice()
            .iter()
            .map(|v| serde_json::json!({"type": v.kind.as_str(), "violation": v.violation}))
            .collect();
        common::print_json(&serde_json::json!({
            "config": sol.config,
            "info": {
                "iterations": r.iterations,
                "num_random_restarts": r.num_random_restarts,
                "constraint_violations": v,
                "exit_flag": r.exit_flag.code(),
                "status": r.status.as_str(),
            }
        }))
    } else {
        outln!("configuration ({}):", names.join(" "));
        let vals: Vec<String> = sol.config.iter().map(|v| format!("{v:.6}")).collect();
        outln!("  {}", vals.join(" "));
        outln!("status: {}", r.status);
        outln!("constraint violations:");
        for (i, v) in violations.as_slice().iter().enumerate() {
            outln!("  [{i}] {:<18} {:.3e}", v.kind.as_str(), v.violation);
        }
        outln!(
            "iterations: {}  random restarts: {}  exit flag: {} ({:?})",
            r.iterations,
            r.num_random_restarts,
            r.exit_flag.code(),
            r.exit_flag
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        armlab::robots::mover6().unwrap().compile().unwrap()
    }

    #[test]
    fn omitted_fields_take_the_toolbox_defaults() {
        let m = model();
        let c = parse_constraints(
            &m,
            r#"[{"type": "pose_target", "end_effector": "link6"}, {"type": "joint_bounds"},
                {"type": "distance_bounds", "end_effector": "link6", "bounds": [0.1, 0.2]}]"#,
            "f.json",
        )
        .unwrap();
        assert_eq!(c[0], PoseTarget::new("link6").into());
        assert_eq!(c[1], JointBounds::new(&m).into());
        let mut d = DistanceBounds::new("link6");
        d.bounds = [0.1, 0.2];
        assert_eq!(c[2], d.into());
    }

    #[test]
    fn errors_name_the_index_and_field() {
        let m = model();
        let e = |t: &str| format!("{:#}", parse_constraints(&m, t, "f.json").unwrap_err());
        let s = e(r#"[{"type": "aiming", "end_effector": "link6", "target_pont": [1,2,3]}]"#);
        assert!(
            s.contains("constraints[0] (aiming), target_pont: unknown field"),
            "{s}"
        );
        let s = e(
            r#"[{"type":"aiming","end_effector":"link6"},{"type":"cartesian_bounds","end_effector":"link6","bounds":[[0,1],[0,1]]}]"#,
        );
        assert!(
            s.contains("constraints[1] (cartesian_bounds), bounds: invalid length 2"),
            "{s}"
        );
        let s = e(r#"[{"type": "position_target"}]"#);
        assert!(s.contains("missing field `end_effector`"), "{s}");
        let s = e(r#"[{"type": "wish"}]"#);
        assert!(s.contains("unknown type 'wish'"), "{s}");
        let s = e(r#"{"type": "aiming"}"#);
        assert!(s.contains("not a JSON list"), "{s}");
    }
}
