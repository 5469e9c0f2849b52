//! The closed form's tolerances: the checks of a solution, the families' geometric
//! tolerances, the roots' merging (the lowest layer: every other file of the closed form may
//! use them).

/// A solution whose forward kinematics misses the target by more than this (metres, or
/// radians of orientation error) is dropped. It only happens at the edge of the workspace,
/// where a branch exists only in the least-squares sense.
pub const VERIFY_TOLERANCE: f64 = 1e-6;

/// A solution polished on the true chain (see
/// [`AnalyticSolver::nominal_deviation`](super::AnalyticSolver::nominal_deviation)) is kept only if its errors end below this (metres,
/// radians). The polish reaches about `1e-15` where the true chain has the solution; at
/// the edge of the workspace a branch of the nominal geometry may have no true counterpart,
/// and Newton's method then ends at a least-squares point (on a Puma-like arm with a wrist
/// `1e-5` off: about `1e-7`), which this drops.
pub const POLISHED_TOLERANCE: f64 = 1e-10;

/// Relative tolerance of the degenerate cases at construction (axes that coincide) and of
/// the position subproblems' roots.
pub(super) const GEOM_TOL: f64 = 1e-9;

/// The tolerance to which a chain must be of a solved family: axes that must be parallel or
/// perpendicular may be off by up to `1e-4` rad (the norm of the cross product, or the
/// cosine), and axes that must meet may miss by up to `1e-4` times the arm's size (the
/// largest distance of a joint origin or the end effector from joint 1's origin, at the
/// zero configuration).
///
/// Why this value: descriptions write `pi/2` as `1.5708` (off by `3.7e-6` rad) or
/// `1.57079632679` (`5e-12`), which this accepts with a margin of 27 or more; a start
/// within `1e-4` of the true solution lets the polish's Newton steps (quadratic:
/// `1e-4 -> 1e-8 -> 1e-16`) reach rounding in two to three steps, while
/// two branches rarely lie close enough to fall onto one solution. A chain that misses by
/// more is not of the family (for example `1.571` for `pi/2`, off by `2e-4`) and is refused
/// with the measured miss. Below [`EXACT_TOL`] the chain is solved as it is.
pub const FAMILY_TOL: f64 = 1e-4;

/// A chain whose nominal geometry moves no line by more than this (unit directions, and
/// points over the arm's size) is solved as it is, with no polish: the Mover6 (about
/// `1e-16`), the UR5 of `example-robot-data` (`5e-12` in its rpy, but only about axes the
/// family keeps).
pub const EXACT_TOL: f64 = 1e-13;
/// Tolerance below which a wrist is taken as aligned (`|sin(theta5 + beta)|`).
pub(super) const WRIST_ALIGNED_TOL: f64 = 1e-10;
/// Relative tolerance at which two roots of a position subproblem merge.
pub(super) const MERGE_TOL: f64 = 1e-12;
/// With a nominal geometry, the position subproblems also give the boundary's root for an
/// equation up to `POLISH_MARGIN` times the chain's deviation beyond it
/// ([`Harmonic::starts`](super::subproblems::Harmonic::starts)): about 100 times the shift of `e / amp` the deviation makes on
/// the tested arms.
pub(super) const POLISH_MARGIN: f64 = 100.0;
/// With a nominal geometry, at most this many corrections of the target per solution
/// (`AnalyticSolver::refine`).
pub(super) const CORRECTIONS: usize = 8;
