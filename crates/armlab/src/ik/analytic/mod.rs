//! Closed-form inverse kinematics with every branch, for six-revolute arms with a spherical
//! wrist (the Mover6, the Puma and most industrial arms) or three parallel axes (the UR
//! arms); and for any other six-revolute chain a general search that returns every solution
//! it finds and may miss some ([`Arrangement::GeneralSearch`]).
//!
//! [`AnalyticSolver::new`] reads the chain from the base to an end-effector body at the zero
//! configuration, as a product of exponentials `T(q) = E1(q1) ... E6(q6) M` (axis `h_i` through
//! point `o_i` in the base frame, `M` the body's pose; fixed joints fold in), and decides
//! whether it belongs to a solved family:
//!
//! - six revolute joints on the path (other joints of the model may exist off the path);
//! - axes 4, 5 and 6 meet in one point (the wrist centre), with axis 5 perpendicular to 4 and
//!   to 6;
//! - and either axes 2 and 3 parallel with axis 1 not parallel to them, at any offsets
//!   ([`Arrangement::TwoParallel`]: the Mover6, the Puma), or axes 1 and 2 intersecting with
//!   axis 3 not parallel to axis 2 ([`Arrangement::TwoIntersecting`]);
//! - or, with no spherical wrist, axes 2, 3 and 4 parallel with the conditions of
//!   [`Arrangement::ThreeParallel`] (the UR arms).
//!
//! When it does not, [`AnalyticSolver::closed_form_refusal`] says which joints break which
//! rule ([`Unsupported`]), and a six-revolute chain is solved by the general search
//! ([`Arrangement::GeneralSearch`]: two joints on a 64 x 64 grid, the other four in closed
//! form, each candidate polished by Newton's method and checked by forward kinematics; a few
//! milliseconds per pose; [`Solutions::may_miss_solutions`] is then true and each solution is
//! named by [`Branch::search`]). A chain that is not six revolute joints is refused
//! ([`Error::NoClosedForm`](crate::Error::NoClosedForm)).
//!
//! For a family, [`AnalyticSolver::solve_all`] returns every solution of a pose (at most 8;
//! [`MAX_SOLUTIONS`] = 16 is the room for the search) in a fixed-size [`Solutions`], without
//! allocating: the position of the wrist centre gives `q1`
//! (shoulder front/back), `q3` (elbow up/down) and `q2` (in the order of the arrangement) by
//! the subproblems of Paden and Kahan
//! (in the form of IK-Geo, Elias and Wen 2022); the orientation left gives `q5` up to sign
//! (wrist flipped or not), then `q4` and `q6`. Each solution is checked by forward kinematics
//! (the chain's own product of exponentials, from the sines and cosines the solve computed;
//! [`AnalyticSolver::chain_pose`]; construction makes sure it agrees with the model's),
//! moved by `2 pi` into the joint limits where it can be, marked within or
//! outside the limits, and sorted by distance from a reference configuration. At a
//! singularity the solution says so ([`Singularities`]); for a continuum it is one
//! representative: wrist aligned, the member of `q4 +- q6 = const` within the limits nearest the
//! reference's `(q4, q6)`; wrist centre on axis 1, the one that keeps `q1` of the reference.
//!
//! Through the one IK interface ([`IkSolver`](crate::ik::IkSolver)) the solver answers with
//! the nearest solution within the limits as an ordinary
//! [`IkSolution`](crate::ik::IkSolution), its branch in `branch`.
//!
//! ```
//! use armlab::ik::analytic::{AnalyticSolver, Elbow};
//! let model = armlab::robots::mover6().unwrap().compile().unwrap();
//! let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
//! let mut ws = model.workspace();
//! let home = model.home_configuration();
//! // The home pose: the upper arm up, the forearm forward, the elbow above the line from the
//! // shoulder to the wrist centre.
//! let target = *model.forward_kinematics(&mut ws, &home).unwrap().pose(solver.body());
//! let sols = solver.solve_all(&mut ws, &target, &home).unwrap();
//! let best = sols.nearest().unwrap();
//! assert!(best.distance < 1e-9 && best.branch.elbow == Elbow::Up);
//! // At home axes 4 and 6 are aligned: a continuum, reported as such.
//! assert!(best.singular.wrist_aligned);
//! ```

mod angles;
pub(crate) use angles::fit_limits;
mod atan;
mod chain;
mod classify;
mod family;
mod interface;
mod position;
mod search;
mod solution;
mod solver;
mod subproblems;
mod three_parallel;
mod tolerances;
mod wrist;

pub use family::{Arrangement, Unsupported};
pub use search::{
    SEARCH_GRID, SEARCH_INNER_SAMPLES, SEARCH_INNER_STEPS, SEARCH_MATCH, SEARCH_MAX_POLISH,
    SEARCH_MAX_RESIDUAL,
};
pub use solution::{
    Branch, Elbow, SearchRoot, Shoulder, Singularities, Solution, Solutions, Wrist, MAX_SOLUTIONS,
};
pub use solver::AnalyticSolver;
pub use tolerances::{EXACT_TOL, FAMILY_TOL, POLISHED_TOLERANCE, VERIFY_TOLERANCE};
