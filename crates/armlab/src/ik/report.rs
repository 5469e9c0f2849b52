//! What a solve answers: the toolbox's report (`solutionInfo`), the solution and warnings.

/// Why the (best) run stopped: the toolbox's exit flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum ExitFlag {
    /// 1: local minimum found (gradient below tolerance, or the pose reached).
    LocalMinimumFound = 1,
    /// 2: iteration limit.
    IterationLimitExceeded = 2,
    /// 3: time limit.
    TimeLimitExceeded = 3,
    /// 4: step below `StepTolerance`.
    StepSizeBelowMinimum = 4,
    /// 5: error change below `ErrorChangeTolerance` (LM).
    ChangeInErrorBelowMinimum = 5,
    /// 6: invalid search direction.
    SearchDirectionInvalid = 6,
    /// 7: Hessian approximation not positive semi-definite (BFGS).
    HessianNotPositiveSemidefinite = 7,
    /// 8: trust-region radius below minimum (unused by these solvers; kept for the enum).
    TrustRegionRadiusBelowMinimum = 8,
    /// 0: closed form: the solution was computed, not iterated.
    ClosedForm = 0,
}

impl ExitFlag {
    /// The toolbox's integer.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// `success` or `best available`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IkStatus {
    /// `PoseErrorNorm < SolutionTolerance`.
    Success,
    /// The best configuration found misses the tolerance.
    BestAvailable,
}

impl IkStatus {
    /// The toolbox's string: `"success"` or `"best available"`.
    pub fn as_str(self) -> &'static str {
        match self {
            IkStatus::Success => "success",
            IkStatus::BestAvailable => "best available",
        }
    }
}

impl std::fmt::Display for IkStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The solver's report (the toolbox's `solutionInfo`), shared by every solver.
#[derive(Debug, Clone, PartialEq)]
pub struct IkReport {
    /// `Iterations`: in all, over every restart.
    pub iterations: usize,
    /// `NumRandomRestarts`.
    pub num_random_restarts: usize,
    /// `PoseErrorNorm`: `|W e|` of the returned configuration.
    pub pose_error_norm: f64,
    /// `ExitFlag` of the best run.
    pub exit_flag: ExitFlag,
    /// `Status`.
    pub status: IkStatus,
}

impl IkReport {
    /// The report of a solve that has not run yet: no iterations, an infinite error, best
    /// available.
    pub const NONE: IkReport = IkReport {
        iterations: 0,
        num_random_restarts: 0,
        pose_error_norm: f64::INFINITY,
        exit_flag: ExitFlag::IterationLimitExceeded,
        status: IkStatus::BestAvailable,
    };
}

/// What every solver answers: the configuration, the toolbox's report, and the warnings of
/// this solve.
///
/// A caller that solves in a loop keeps one `IkSolution` and hands it to
/// [`IkSolver::solve_into`](super::IkSolver::solve_into), which reuses its buffers (no
/// allocation once they have their size).
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint values, configuration order (the model's `nq` entries; joints the solve did not
    /// move keep the initial guess).
    pub config: Vec<f64>,
    /// How the solver got there (the toolbox's `solutionInfo`).
    pub report: IkReport,
    /// What the solver did to its input, or could not do, in this solve.
    pub warnings: Vec<IkWarning>,
    /// For a closed-form solve: the branch taken, its singularities, limits and errors.
    pub branch: Option<super::analytic::Solution>,
}

impl IkSolution {
    /// An empty solution for a model with `nq` configuration entries (buffers sized once).
    pub fn new(nq: usize) -> Self {
        IkSolution {
            config: vec![0.0; nq],
            report: IkReport::NONE,
            warnings: Vec::with_capacity(nq + 1),
            branch: None,
        }
    }

    /// Clears the previous answer and sizes `config` to `nq` (no allocation when it had
    /// that capacity).
    pub(crate) fn reset(&mut self, nq: usize) {
        self.config.resize(nq, 0.0);
        self.warnings.clear();
        self.branch = None;
        self.report = IkReport::NONE;
    }
}

/// Something a solver did to its input that the caller should know about (the toolbox warns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkWarning {
    /// The initial guess of configuration entry `index` was outside the joint's limits and was
    /// clamped into them.
    InitialGuessClamped {
        /// Configuration index (see [`crate::Model::config_joint_names`]).
        index: usize,
        /// The value given.
        given: f64,
        /// The value used.
        clamped: f64,
    },
    /// The closed form found no solution within the joint limits: `outside_limits` solutions
    /// reach the pose outside them (0: the pose is out of reach), and the answer is the
    /// initial guess (clamped into the limits), `best available`.
    NoClosedFormWithinLimits {
        /// How many solutions reach the pose outside the limits.
        outside_limits: usize,
    },
    /// The chain is of no closed-form family and the answer comes from the general search
    /// ([`Arrangement::GeneralSearch`](super::analytic::Arrangement::GeneralSearch)): it
    /// found `found` solutions of the pose (each checked by forward kinematics) and may have
    /// missed others, so a solution nearer the initial guess, or within the limits when none
    /// found is, may exist.
    SearchMayMissSolutions {
        /// How many solutions the search found.
        found: usize,
    },
}

impl std::fmt::Display for IkWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IkWarning::InitialGuessClamped {
                index,
                given,
                clamped,
            } => write!(
                f,
                "initial guess of joint #{index} ({given}) is outside its limits; clamped to {clamped}"
            ),
            IkWarning::NoClosedFormWithinLimits { outside_limits: 0 } => {
                f.write_str("the pose is out of reach: the closed form has no solution")
            }
            IkWarning::NoClosedFormWithinLimits { outside_limits } => write!(
                f,
                "none of the {outside_limits} closed-form solutions is within the joint limits"
            ),
            IkWarning::SearchMayMissSolutions { found } => write!(
                f,
                "no closed-form family: the general search found {found} solutions and may have missed others"
            ),
        }
    }
}
