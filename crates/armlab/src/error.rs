//! The library's typed errors.
//!
//! Every variant names what it concerns (the body, the joint, the frame, the value), so that a
//! command-line front end can print it as one line.

use thiserror::Error;

/// Everything that can go wrong while building a tree, compiling a model or querying it.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A joint axis of zero length (or containing NaN/inf) was given.
    #[error("joint '{joint}': the axis [{}, {}, {}] is not a non-zero finite vector", Short(*.x), Short(*.y), Short(*.z))]
    ZeroAxis {
        /// Joint name.
        joint: String,
        /// Axis x component.
        x: f64,
        /// Axis y component.
        y: f64,
        /// Axis z component.
        z: f64,
    },
    /// An axis was set on a fixed joint.
    #[error("joint '{joint}' is fixed: it has no axis")]
    AxisOnFixedJoint {
        /// Joint name.
        joint: String,
    },
    /// Limits were set on a fixed joint.
    #[error("joint '{joint}' is fixed: its position limits are [0, 0] and cannot be set")]
    LimitsOnFixedJoint {
        /// Joint name.
        joint: String,
    },
    /// Position limits with lower above upper, or NaN.
    #[error("joint '{joint}': position limits [{}, {}] must be non-decreasing numbers", Short(*.lower), Short(*.upper))]
    BadLimits {
        /// Joint name.
        joint: String,
        /// Lower bound given.
        lower: f64,
        /// Upper bound given.
        upper: f64,
    },
    /// A home position outside the joint's limits.
    #[error("joint '{joint}': home position {} is outside the limits [{}, {}]", Short(*.home), Short(*.lower), Short(*.upper))]
    HomeOutsideLimits {
        /// Joint name.
        joint: String,
        /// The rejected home position.
        home: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A name that is empty.
    #[error("a {what} name must not be empty")]
    EmptyName {
        /// "body", "joint" or "base".
        what: &'static str,
    },
    /// A 4x4 matrix that is not a rigid transform (bottom row, orthonormal rotation, finite).
    #[error("{context}: not a rigid transform ({reason})")]
    NotRigid {
        /// What the transform was for (a joint name, "target", ...).
        context: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A body name already used in the tree.
    #[error("a body named '{0}' is already in the tree")]
    DuplicateBody(String),
    /// A joint name already used in the tree.
    #[error("a joint named '{joint}' is already in the tree (on body '{body}')")]
    DuplicateJoint {
        /// Joint name.
        joint: String,
        /// Body that already carries it.
        body: String,
    },
    /// A body (or frame) name not in the tree.
    #[error("no body or frame named '{name}' (known: {known})")]
    UnknownBody {
        /// The name asked for.
        name: String,
        /// The names that exist, comma separated.
        known: String,
    },
    /// A joint name not in the model.
    #[error("no joint named '{name}' (known: {known})")]
    UnknownJoint {
        /// The name asked for.
        name: String,
        /// The names that exist, comma separated.
        known: String,
    },
    /// The base was used where a body is needed.
    #[error("'{0}' is the base of the tree, not a body: {1}")]
    BaseNotABody(String, &'static str),
    /// A configuration of the wrong length.
    #[error("configuration has {got} values but the robot has {expected} moving joints")]
    ConfigLength {
        /// Number of moving joints.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A NaN or infinite joint value.
    #[error("joint '{joint}' has the non-finite value {}", Short(*.value))]
    NonFiniteConfig {
        /// Joint name.
        joint: String,
        /// The value.
        value: f64,
    },
    /// A mimic joint that refers to a joint that does not exist or does not move.
    #[error("joint '{joint}' mimics '{target}', which {reason}")]
    BadMimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it mimics.
        target: String,
        /// Why it cannot.
        reason: String,
    },
    /// A non-finite or negative physical property.
    #[error("body '{body}': {what} must be finite{extra}")]
    BadInertial {
        /// Body name.
        body: String,
        /// Which property.
        what: &'static str,
        /// Additional constraint.
        extra: &'static str,
    },
    /// Geometry with a non-positive or non-finite dimension.
    #[error("body '{body}': {reason}")]
    BadGeometry {
        /// Body name.
        body: String,
        /// What is wrong.
        reason: String,
    },
    /// A non-finite number where a finite one is needed.
    #[error("{what} must be finite, got {}", Short(*.value))]
    NonFinite {
        /// What the number is.
        what: String,
        /// The value.
        value: f64,
    },
    /// A string that is not a known Euler sequence.
    #[error("unknown Euler sequence '{0}' (expected one of ZYX ZYZ ZXY ZXZ YXY YZX YXZ YZY XYX XYZ XZX XZY)")]
    UnknownEulerSequence(String),
    /// [`Algorithm::Analytic`](crate::ik::Algorithm::Analytic) given to the numeric solver.
    #[error(
        "the closed form is not a numeric method: use the analytic solver (ik::new_solver with SolverKind::Analytic)"
    )]
    NotNumeric,
    /// A model without moving joints given to an algorithm that moves joints.
    #[error("the robot has no moving joints: nothing for {0} to solve")]
    NoMovingJoints(&'static str),
    /// A body with no moving joint between it and the base, given as an end effector.
    #[error(
        "body '{body}' has no moving joint between it and the base '{base}': nothing to solve"
    )]
    NoMovingJointToBody {
        /// The end-effector body.
        body: String,
        /// The base's name.
        base: String,
    },
    /// A flat buffer of a batch ([`crate::batch`]) whose length is not its rows times its width.
    #[error("{what}: {len} values, expected {rows} rows of {width}")]
    BatchShape {
        /// Which buffer.
        what: String,
        /// Its length.
        len: usize,
        /// The batch's rows.
        rows: usize,
        /// Values per row.
        width: usize,
    },
    /// A joint that exists but takes no configuration entry (fixed, or a mimic joint).
    #[error("joint '{name}' is fixed or a mimic joint: it has no configuration entry (moving joints: {moving})")]
    NotAConfigJoint {
        /// The joint asked for.
        name: String,
        /// The moving joints, comma separated.
        moving: String,
    },
    /// A workspace made by another model.
    #[error("this workspace was made for another model; use model.workspace()")]
    ForeignWorkspace,
    /// A negative or non-finite IK weight.
    #[error("IK weight #{index} is {}: weights [orientation xyz, position xyz] must be finite and non-negative", Short(*.value))]
    BadWeight {
        /// Index in `[orientation x y z, position x y z]`.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// Six zero weights.
    #[error("IK weights are all zero: nothing to solve")]
    ZeroWeights,
    /// A built-in robot name that does not exist.
    #[error("unknown robot '{name}' (built-in robots: {known})")]
    UnknownRobot {
        /// The name asked for.
        name: String,
        /// The built-in names, comma separated.
        known: String,
    },
    /// A generalized-IK constraint that cannot be used: `constraints[index]` of type `kind`,
    /// its field `field`, and why.
    #[error("constraints[{index}] ({kind}), {field}: {reason}")]
    BadConstraint {
        /// Position in the constraint list (from 0).
        index: usize,
        /// The constraint's type (`pose_target`, `aiming`, ...).
        kind: &'static str,
        /// The field (snake case, as in the CLI's constraint file).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A generalized-IK solve without constraints.
    #[error("generalized IK needs at least one constraint, got none")]
    NoConstraints,
    /// The chain from the base to `body` is outside the families armlab solves in closed form.
    #[error("no closed-form IK for body '{body}': {reason}")]
    NoClosedForm {
        /// The end-effector body.
        body: String,
        /// Which rule the chain breaks.
        reason: crate::ik::analytic::Unsupported,
    },
    /// A joint without a speed limit where one is needed (a limits-first trajectory).
    #[error("joint '{joint}' has no speed limit in the model: give the velocity limits")]
    NoSpeedLimit {
        /// Joint name.
        joint: String,
    },
    /// A trajectory request that cannot be met (see [`crate::traj::TrajError`]).
    #[error(transparent)]
    Traj(#[from] crate::traj::TrajError),
    /// A dynamics request that cannot be met (see [`crate::dynamics::DynamicsError`]).
    #[error(transparent)]
    Dynamics(#[from] crate::dynamics::DynamicsError),
}

/// A number as error messages print it: Rust's shortest round-trip form, in scientific notation
/// (`1e308`, `2.5e-12`) when plain notation would run past about 16 digits (`|x| >= 1e16` or
/// `0 < |x| < 1e-9`); `inf`, `-inf` and `NaN` as they are. `Short(1e308)` prints `1e308`, not
/// the 309 digits of `{}` on an `f64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let a = x.abs();
        if x.is_finite() && (a >= 1e16 || (a > 0.0 && a < 1e-9)) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}

/// A list of numbers as `[a, b, c]`, each printed [`Short`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortList<'a>(pub &'a [f64]);

impl std::fmt::Display for ShortList<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("[")?;
        for (k, x) in self.0.iter().enumerate() {
            if k > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}", Short(*x))?;
        }
        f.write_str("]")
    }
}

/// A conversion that cannot fail (so that a constructor taking `impl TryInto<Method>` accepts
/// a [`Method`](crate::ik::Method) as well as an [`Algorithm`](crate::ik::Algorithm)).
impl From<std::convert::Infallible> for Error {
    fn from(never: std::convert::Infallible) -> Self {
        match never {}
    }
}

/// Short for `Result<T, armlab::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Join names for an error message, truncated after a dozen.
pub(crate) fn join_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let v: Vec<&str> = names.collect();
    if v.len() > 12 {
        format!("{}, ... ({} in all)", v[..12].join(", "), v.len())
    } else {
        v.join(", ")
    }
}
