//! The families the closed form solves ([`Arrangement`]), the general search for any other
//! 6R chain, and why a chain is of no family ([`Unsupported`], with the joints and the
//! measured miss).

/// Why a chain has no closed form here.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Unsupported {
    /// The path from the base to the body does not hold exactly six moving joints.
    #[error("the path from the base has {found} moving joints ({joints}); the closed form needs six revolute joints")]
    JointCount {
        /// How many moving joints the path has.
        found: usize,
        /// Their names, base first.
        joints: String,
    },
    /// A prismatic joint on the path.
    #[error("joint '{joint}' is prismatic; the closed form needs six revolute joints")]
    Prismatic {
        /// Joint name.
        joint: String,
    },
    /// A mimic joint on the path.
    #[error("joint '{joint}' is a mimic joint; the closed form needs six independent joints")]
    Mimic {
        /// Joint name.
        joint: String,
    },
    /// Axes 4 and 5, or 5 and 6, are parallel: no spherical wrist.
    #[error("the axes of '{a}' and '{b}' are parallel: no spherical wrist")]
    WristAxesParallel {
        /// First joint.
        a: String,
        /// Second joint.
        b: String,
    },
    /// The last three axes do not meet in one point.
    #[error("the axes of '{j4}', '{j5}' and '{j6}' do not meet in one point (they miss by {miss:.3e} m): no spherical wrist")]
    NotSphericalWrist {
        /// Joint 4.
        j4: String,
        /// Joint 5.
        j5: String,
        /// Joint 6.
        j6: String,
        /// The largest distance between the axes and their common point.
        miss: f64,
    },
    /// The wrist's middle axis is not perpendicular to the other two.
    #[error("the axis of '{j5}' is not perpendicular to the axis of '{other}' (cosine {cos:.3e}); only wrists with the middle axis perpendicular to both others are solved")]
    WristNotOrthogonal {
        /// Joint 5.
        j5: String,
        /// Joint 4 or 6.
        other: String,
        /// The cosine of the angle between the axes.
        cos: f64,
    },
    /// The first three joints are in none of the solved arrangements.
    #[error("the first three axes ('{j1}', '{j2}', '{j3}') are in no solved arrangement: {why}")]
    Arrangement {
        /// Joint 1.
        j1: String,
        /// Joint 2.
        j2: String,
        /// Joint 3.
        j3: String,
        /// What is missing.
        why: &'static str,
    },
    /// Axes 2, 3 and 4 are parallel (the three-parallel family, no spherical wrist), but the
    /// axes of joints 5 and 6 do not meet.
    #[error("axes 2, 3 and 4 are parallel, but the axes of '{j5}' and '{j6}' do not meet (they miss by {miss:.3e} m): neither a spherical wrist nor the three-parallel family")]
    ThreeParallelAxesMiss {
        /// Joint 5.
        j5: String,
        /// Joint 6.
        j6: String,
        /// The distance between the two axes.
        miss: f64,
    },
    /// Axes 2, 3 and 4 are parallel, but axis 5 is not perpendicular to them or axis 6 not
    /// perpendicular to axis 5.
    #[error("axes 2, 3 and 4 are parallel, but the axis of '{a}' is not perpendicular to the axis of '{b}' (cosine {cos:.3e}); the three-parallel family needs axis 5 perpendicular to axes 2 to 4 and axis 6 perpendicular to axis 5")]
    ThreeParallelNotPerpendicular {
        /// Joint 5 or 6.
        a: String,
        /// Joint 2 or 5.
        b: String,
        /// The cosine of the angle between the axes.
        cos: f64,
    },
    /// The chain is of no closed-form family (`family` says why), and the general search
    /// cannot take it either (`why`).
    #[error("{family}; and the general search cannot solve the chain either: {why}")]
    SearchDegenerate {
        /// Why no closed-form family applies.
        family: Box<Unsupported>,
        /// Why the search does not apply.
        why: &'static str,
    },
    /// The chain's product of exponentials does not reproduce the model's forward
    /// kinematics (a check at construction; it would mean a model the extraction misreads).
    #[error("the chain read from the model misses the model's forward kinematics by {miss:.3e} at a test configuration")]
    ChainMismatch {
        /// The largest difference of the 4x4 matrices' entries.
        miss: f64,
    },
}

/// How the chain is solved: the arrangement of a closed-form family (the position subproblem
/// the solver uses), or the general search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Arrangement {
    /// Axes 2 and 3 parallel, axis 1 not parallel to them (any offsets): the Mover6, the Puma
    /// and most industrial arms. Up to 2 (shoulder) x 2 (elbow) wrist-centre solutions.
    TwoParallel,
    /// Axes 1 and 2 intersect and axis 3 is not parallel to axis 2: the distance from their
    /// common point fixes `q3`, then two rotations about intersecting axes give `q1` and `q2`.
    /// Up to 2 x 2 wrist-centre solutions; the elbow names the two roots of `q3` (up: the
    /// first, `phi + alpha`), since such arms have no common naming.
    TwoIntersecting,
    /// No spherical wrist: axes 2, 3 and 4 parallel, axis 1 not parallel to them, axis 5
    /// perpendicular to them, axis 6 perpendicular to axis 5 and meeting it (the UR3, UR5,
    /// UR10 and their e-series, at any offsets). Up to 2 (shoulder: `q1`) x 2 (wrist: `q5`)
    /// x 2 (elbow: `q3`) solutions: `q1` from the height along axis 2 of the point where
    /// axes 5 and 6 meet, `q5` from the angle between axis 2 and axis 6, `q6` and
    /// `q2 + q3 + q4` from the orientation, then the planar two-link problem of joints 2 and
    /// 3 carrying axis 4's origin, and `q4` by difference.
    ThreeParallel,
    /// Any other six-revolute chain (of no family above; why is
    /// [`AnalyticSolver::closed_form_refusal`](super::AnalyticSolver::closed_form_refusal)):
    /// a search over two joints on a uniform grid, the other four in closed form, each
    /// candidate polished by Newton's method and checked by forward kinematics. It returns
    /// every solution it finds (at most [`MAX_SOLUTIONS`](super::MAX_SOLUTIONS) = 16) and
    /// may miss some ([`Solutions::may_miss_solutions`](super::Solutions::may_miss_solutions));
    /// a few milliseconds per pose. Method, limits and measured completeness: the module
    /// `search` (private; its documentation is in `docs/ik-analytic.md`).
    GeneralSearch,
}
