//! The trajectory generators' typed errors, converted into [`crate::Error::Traj`].

use crate::error::Short;
use thiserror::Error;

/// The most samples any generator evaluates in one call (`numSamples` or the length of
/// `tSamples`): 1,000,000 samples (for 6 joints, three 48 MB matrices).
pub const MAX_SAMPLES: usize = 1_000_000;

/// What can be wrong with a trajectory request. Every variant names the argument and the entry
/// (waypoint, row, segment, sample) concerned and prints as one line.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TrajError {
    /// An argument with no entries (no waypoints, no rows, no samples).
    #[error("{what}: nothing given (at least {need} needed)")]
    Empty {
        /// The argument (`waypoints`, `tSamples`, ...).
        what: &'static str,
        /// How many entries it needs at least.
        need: usize,
    },
    /// Too few entries (for example one waypoint where a segment needs two).
    #[error("{what}: {got} given but at least {need} are needed")]
    TooFew {
        /// The argument.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Entries needed.
        need: usize,
    },
    /// A NaN or infinite entry.
    #[error("{what}: entry {at} is {}, not a finite number", Short(*.value))]
    NonFinite {
        /// The argument.
        what: &'static str,
        /// Which entry, as "row R, waypoint W" or "index I" (1-based, as MATLAB counts).
        at: String,
        /// The value.
        value: f64,
    },
    /// Times that do not strictly increase.
    #[error("{what}: time {index} ({}) is not after time {prev_index} ({})", Short(*.value), Short(*.prev))]
    NonIncreasingTimes {
        /// The argument (`timePoints`, `tInterval`, ...).
        what: &'static str,
        /// 1-based index of the offending time.
        index: usize,
        /// Its value.
        value: f64,
        /// 1-based index of the time before it.
        prev_index: usize,
        /// The time before it.
        prev: f64,
    },
    /// Arguments whose sizes disagree.
    #[error("{what}: expected {expected}, got {got}")]
    SizeMismatch {
        /// The argument.
        what: &'static str,
        /// The size it must have (for example "2 x 5 (rows x waypoints)").
        expected: String,
        /// The size given.
        got: String,
    },
    /// A limit, duration or parameter that must be positive.
    #[error("{what}: entry {at} is {}, but it must be positive", Short(*.value))]
    NonPositive {
        /// The argument (`PeakVelocity`, `max_acceleration`, ...).
        what: &'static str,
        /// Which entry (1-based).
        at: String,
        /// The value.
        value: f64,
    },
    /// More samples than [`MAX_SAMPLES`].
    #[error("{what}: {got} samples asked for, at most {max} are allowed")]
    TooManySamples {
        /// The argument (`numSamples`, `tSamples`).
        what: &'static str,
        /// Samples asked for.
        got: usize,
        /// The bound, [`MAX_SAMPLES`].
        max: usize,
    },
    /// Trapezoid parameters that no trapezoidal profile satisfies on a segment.
    #[error("segment {segment}, row {row}: {reason}")]
    Infeasible {
        /// 1-based segment (waypoint k to k+1).
        segment: usize,
        /// 1-based row (dimension, joint).
        row: usize,
        /// Why, with the numbers.
        reason: String,
    },
    /// More than two of PeakVelocity / Acceleration / EndTime / AccelTime given.
    #[error("trapveltraj: {0} of PeakVelocity, Acceleration, EndTime, AccelTime given; at most two define a segment")]
    TooManyTrapezoidParameters(usize),
    /// The request was valid but its result overflowed: a sample that is not finite
    /// (waypoints or times so far apart, or times so close together, that positions,
    /// velocities or accelerations pass `f64::MAX`). Refused rather than returned as
    /// `inf` / `NaN`.
    #[error("the trajectory overflows: {what} at sample {sample} is not finite (times too far apart or too close together for these waypoints)")]
    NonFiniteResult {
        /// `t`, `q`, `qd` or `qdd`.
        what: &'static str,
        /// 1-based sample.
        sample: usize,
    },
    /// The jerk-limited profile generator refused the request.
    #[error("jerk-limited profile: {0}")]
    Jerk(String),
}

/// `Err(NonFinite)` for the first non-finite entry of a column-major `rows x cols` matrix.
pub(crate) fn check_finite_matrix(
    what: &'static str,
    m: &nalgebra::DMatrix<f64>,
    col_name: &str,
) -> Result<(), TrajError> {
    for c in 0..m.ncols() {
        for r in 0..m.nrows() {
            let v = m[(r, c)];
            if !v.is_finite() {
                return Err(TrajError::NonFinite {
                    what,
                    at: format!("row {}, {col_name} {}", r + 1, c + 1),
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// `Err(NonFinite)` for the first non-finite entry of a vector.
pub(crate) fn check_finite_slice(what: &'static str, v: &[f64]) -> Result<(), TrajError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(TrajError::NonFinite {
            what,
            at: format!("index {}", i + 1),
            value: v[i],
        }),
        None => Ok(()),
    }
}

/// Checks that `t` is finite and strictly increasing.
pub(crate) fn check_increasing(what: &'static str, t: &[f64]) -> Result<(), TrajError> {
    check_finite_slice(what, t)?;
    for i in 1..t.len() {
        if t[i] <= t[i - 1] {
            return Err(TrajError::NonIncreasingTimes {
                what,
                index: i + 1,
                value: t[i],
                prev_index: i,
                prev: t[i - 1],
            });
        }
    }
    Ok(())
}

/// Checks a sample vector: non-empty, at most [`MAX_SAMPLES`], finite.
pub(crate) fn check_samples(what: &'static str, t: &[f64]) -> Result<(), TrajError> {
    if t.is_empty() {
        return Err(TrajError::Empty { what, need: 1 });
    }
    if t.len() > MAX_SAMPLES {
        return Err(TrajError::TooManySamples {
            what,
            got: t.len(),
            max: MAX_SAMPLES,
        });
    }
    check_finite_slice(what, t)
}

/// Checks that every entry is finite and positive.
pub(crate) fn check_positive(what: &'static str, v: &[f64]) -> Result<(), TrajError> {
    check_finite_slice(what, v)?;
    match v.iter().position(|&x| x <= 0.0) {
        Some(i) => Err(TrajError::NonPositive {
            what,
            at: format!("index {}", i + 1),
            value: v[i],
        }),
        None => Ok(()),
    }
}

/// The trajectory if every sample of `t`, `q`, `qd` and `qdd` is finite, else
/// [`TrajError::NonFiniteResult`] naming the first one: every generator's last step, so that
/// no caller (CLI, Python, viewer) sees `inf` or `NaN`.
pub(crate) fn finite(tr: super::Trajectory) -> Result<super::Trajectory, crate::Error> {
    if let Some(k) = tr.t.iter().position(|x| !x.is_finite()) {
        return Err(TrajError::NonFiniteResult {
            what: "t",
            sample: k + 1,
        }
        .into());
    }
    for (what, m) in [("q", &tr.q), ("qd", &tr.qd), ("qdd", &tr.qdd)] {
        if let Some(i) = m.iter().position(|x| !x.is_finite()) {
            return Err(TrajError::NonFiniteResult {
                what,
                sample: i / m.nrows().max(1) + 1,
            }
            .into());
        }
    }
    Ok(tr)
}

/// A generator's piecewise polynomial from its computed coefficients: a coefficient that
/// overflowed (segments so short or so long that a velocity or acceleration passes `f64::MAX`)
/// is [`TrajError::NonFiniteResult`], not the "bad coefficient" a caller's own polynomial
/// would get.
pub(crate) fn computed_pp(
    breaks: Vec<f64>,
    dims: usize,
    order: usize,
    coefs: Vec<f64>,
) -> Result<super::PiecewisePolynomial, crate::Error> {
    if coefs.iter().any(|c| !c.is_finite()) {
        return Err(TrajError::NonFiniteResult {
            what: "q",
            sample: 1,
        }
        .into());
    }
    Ok(super::PiecewisePolynomial::new(breaks, dims, order, coefs)?)
}
