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
/// the 309 digits of `{}` on an `f64`; whatever the value, at most 17 significant digits and
/// 30 characters (`-0.0000000012345678901234567`).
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

/// A number as a message prints it with a fixed number of decimals (`Fixed(x, 3)` is `{:.3}`)
/// while that stays short: at most 12 digits before the point. Larger numbers print with
/// `decimals + 1` significant digits in scientific notation (`Fixed(1e300, 3)` is `1.000e300`,
/// not 301 digits and 3 decimals), and a value that overflowed (a speed of `1e308` rad/s in
/// deg/s) prints as `>1.8e308` / `<-1.8e308` (NaN as `NaN`). So a message quoting a computed value (a speed, a distance, a violation) stays
/// one short line whatever the input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed(pub f64, pub usize);

impl std::fmt::Display for Fixed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Fixed(x, d) = *self;
        let d = d.min(17);
        if x == f64::INFINITY {
            f.write_str(">1.8e308")
        } else if x == f64::NEG_INFINITY {
            f.write_str("<-1.8e308")
        } else if x.is_finite() && x.abs() >= 1e12 {
            write!(f, "{x:.d$e}")
        } else {
            write!(f, "{x:.d$}")
        }
    }
}

/// A user's text as a message quotes it: at most [`Excerpt::MAX_CHARS`] characters, then `...`
/// and the length of the whole, so that a huge input (a 60,000-character expression, a long
/// argument) does not make a huge message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excerpt<'a>(pub &'a str);

impl Excerpt<'_> {
    /// The most characters quoted.
    pub const MAX_CHARS: usize = 40;
}

impl std::fmt::Display for Excerpt<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0.char_indices().nth(Self::MAX_CHARS) {
            Some((i, _)) => write!(
                f,
                "{}... ({} characters)",
                &self.0[..i],
                self.0.chars().count()
            ),
            None => f.write_str(self.0),
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every f64 (a spread of bit patterns, the extremes, subnormals) prints short, and `Short`
    /// round-trips: the class of "a number quoted in a message", not one literal case.
    #[test]
    fn every_number_prints_short() {
        let mut xs = vec![
            0.0,
            -0.0,
            1e308,
            -1e308,
            f64::MAX,
            f64::MIN_POSITIVE,
            1e-320,
            5e-324,
            0.1 + 0.2,
            123456789012.345,
            f64::INFINITY,
            f64::NAN,
        ];
        let mut bits: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            xs.push(f64::from_bits(bits));
        }
        for x in xs {
            let s = Short(x).to_string();
            assert!(s.len() <= 30, "{x:e}: {s}");
            if x.is_finite() {
                assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            }
            let f = Fixed(x, 3).to_string();
            assert!(f.len() <= 24, "{x:e}: {f}");
            if x.is_finite() {
                let back: f64 = f.parse().unwrap();
                // Rounded to 3 decimals or 4 significant digits, whichever is coarser (rounding
                // f64::MAX up to 1.798e308 reads back as inf).
                let tol = (x.abs() * 1e-3).max(5e-4);
                assert!(
                    (back - x).abs() <= tol || (back.is_infinite() && x.abs() > 1.79e308),
                    "{x:e}: {f}"
                );
            }
        }
        assert_eq!(Fixed(1e300, 3).to_string(), "1.000e300");
        assert_eq!(Fixed(2.5, 3).to_string(), "2.500");
        assert_eq!(Fixed(f64::INFINITY, 3).to_string(), ">1.8e308");
    }

    #[test]
    fn an_excerpt_quotes_at_most_forty_characters() {
        assert_eq!(Excerpt("short").to_string(), "short");
        let long = "é".repeat(60_000);
        let e = Excerpt(&long).to_string();
        assert!(e.starts_with(&"é".repeat(40)), "{e}");
        assert!(e.ends_with("... (60000 characters)"), "{e}");
        assert!(e.chars().count() < 70);
    }
}
