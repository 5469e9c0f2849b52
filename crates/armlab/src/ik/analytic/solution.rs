//! What a closed-form solve returns: branch names, singularities, one solution, and every
//! solution of a pose in a fixed-size array.

/// At most this many solutions per pose: 16, the most a 6R chain can have (Lee and Liang
/// 1988, Raghavan and Roth 1993), for the general search
/// ([`Arrangement::GeneralSearch`](super::Arrangement::GeneralSearch)). The closed-form
/// families have at most 8 (2 shoulder x 2 elbow x 2 wrist).
pub const MAX_SOLUTIONS: usize = 16;

/// The shoulder branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Shoulder {
    /// The wrist centre lies in front of axis 1, on the side the arm faces at the zero
    /// configuration (for the Mover6: the arm reaches towards the target).
    #[default]
    Front,
    /// The wrist centre lies behind axis 1: the arm turned half round and leaning back.
    Back,
}

/// The elbow branch. For [`Arrangement::TwoIntersecting`](super::Arrangement::TwoIntersecting) the names only tell the two roots of
/// `q3` apart (up: `phi + alpha`, down: `phi - alpha`), since no line plays the part of the
/// shoulder-to-wrist line there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Elbow {
    /// The elbow (joint 3's axis) lies above the line from the shoulder (joint 2's axis) to
    /// the wrist centre, "above" meaning along the base frame's +z.
    #[default]
    Up,
    /// The elbow lies below that line.
    Down,
}

/// The wrist branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Wrist {
    /// `theta5 + beta` in `[0, pi]`, where `beta` is the angle from axis 4 to axis 6 about
    /// axis 5 at the zero configuration (0 for the Mover6: not flipped means `q5 >= 0`).
    #[default]
    NotFlipped,
    /// `theta5 + beta` in `(-pi, 0)`: joints 4 and 6 turned half round the other way.
    Flipped,
}

/// The branch of a solution: one of the up to 8 ways an arm of a closed-form family reaches a
/// pose, or for the general search the solution's rank among those it found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Branch {
    /// Shoulder front or back (the default, `Front`, for a search's solution).
    pub shoulder: Shoulder,
    /// Elbow up or down (the default, `Up`, for a search's solution).
    pub elbow: Elbow,
    /// Wrist flipped or not (the default, `NotFlipped`, for a search's solution).
    pub wrist: Wrist,
    /// `Some` for a solution of the general search
    /// ([`Arrangement::GeneralSearch`](super::Arrangement::GeneralSearch)), whose
    /// solutions have no shoulder, elbow or wrist: then only this names it. `None` for the
    /// closed-form families.
    pub search: Option<SearchRoot>,
}

/// The name of one solution of the general search: its rank among the solutions found for
/// the pose, ordered by their joint values wrapped into `(-pi, pi]` (by `q1`, then `q2`,
/// ...), so the same pose gives the same names whatever the reference. The search may miss
/// solutions ([`Solutions::may_miss_solutions`]): `found` counts those it found, not those
/// that exist.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct SearchRoot {
    /// 1-based rank.
    pub index: u8,
    /// How many solutions the search found for the pose.
    pub found: u8,
}

impl std::fmt::Display for SearchRoot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "search solution {} of {} found (the search may miss others)",
            self.index, self.found
        )
    }
}

impl std::fmt::Display for Branch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(r) = &self.search {
            return r.fmt(f);
        }
        let s = match self.shoulder {
            Shoulder::Front => "shoulder front",
            Shoulder::Back => "shoulder back",
        };
        let e = match self.elbow {
            Elbow::Up => "elbow up",
            Elbow::Down => "elbow down",
        };
        let w = match self.wrist {
            Wrist::NotFlipped => "wrist not flipped",
            Wrist::Flipped => "wrist flipped",
        };
        write!(f, "{s}, {e}, {w}")
    }
}

/// The singularities a solution sits on. A continuum (`wrist_aligned`, `shoulder_on_axis`)
/// means infinitely many configurations reach the pose; the solution is one representative:
/// for `wrist_aligned` the member within the joint limits nearest the reference's `(q4, q6)`
/// (the one keeping the reference's `q4` when none is within the limits), for
/// `shoulder_on_axis` the one that keeps `q1` of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Singularities {
    /// Axes 4 and 6 are aligned (`sin(theta5 + beta) = 0`): only `q4 + q6` (or `q4 - q6`, when
    /// the axes point opposite ways) is fixed. Representative: `q4` of the reference.
    pub wrist_aligned: bool,
    /// The wrist centre lies on axis 1: `q1` is free. Representative: `q1` of the reference.
    pub shoulder_on_axis: bool,
    /// The wrist centre lies on the boundary of the shoulder's reach (the two shoulder
    /// branches merge; only arms with a shoulder offset have it).
    pub shoulder_boundary: bool,
    /// The elbow is fully stretched or folded: the two elbow branches merge at the boundary
    /// of the reachable workspace.
    pub elbow_stretched: bool,
}

impl Singularities {
    /// Whether any singularity is present.
    pub fn any(&self) -> bool {
        self.wrist_aligned
            || self.shoulder_on_axis
            || self.shoulder_boundary
            || self.elbow_stretched
    }

    /// Whether the solution is one of a continuum (a free joint).
    pub fn is_continuum(&self) -> bool {
        self.wrist_aligned || self.shoulder_on_axis
    }
}

impl std::fmt::Display for Singularities {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut first = true;
        for (on, name) in [
            (self.wrist_aligned, "wrist aligned (q4 and q6 a continuum)"),
            (
                self.shoulder_on_axis,
                "wrist centre on axis 1 (q1 a continuum)",
            ),
            (self.shoulder_boundary, "shoulder at the edge of its reach"),
            (self.elbow_stretched, "elbow stretched or folded"),
        ] {
            if on {
                if !first {
                    f.write_str(", ")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        if first {
            f.write_str("none")?;
        }
        Ok(())
    }
}

/// One configuration reaching the target.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Solution {
    /// The six chain joints, base first (their configuration indices are
    /// [`AnalyticSolver::q_indices`](super::AnalyticSolver::q_indices)). Each value is the `2 pi` equivalent inside the joint's
    /// limits when there is one (the nearest to the reference if several), otherwise the one
    /// nearest the reference.
    pub q: [f64; 6],
    /// Which branch.
    pub branch: Branch,
    /// Whether every joint is inside its limits.
    pub within_limits: bool,
    /// Singularities of this configuration.
    pub singular: Singularities,
    /// `|p_d - p|` by forward kinematics of the chain ([`AnalyticSolver::chain_pose`](super::AnalyticSolver::chain_pose), the
    /// model's kinematics to rounding), metres.
    pub position_error: f64,
    /// The rotation angle of `R_d R^T`, radians.
    pub orientation_error: f64,
    /// Euclidean distance in joint space from the reference configuration's chain joints.
    pub distance: f64,
}

impl Solution {
    /// The toolbox's `PoseErrorNorm` with unit weights: `|[theta k; p_d - p]|`.
    pub fn pose_error_norm(&self) -> f64 {
        self.position_error.hypot(self.orientation_error)
    }
}

/// Every solution of one pose, in a fixed-size array: within the limits first, each group
/// sorted by [`Solution::distance`] from the reference.
///
/// From a closed-form family these are all the solutions. From the general search
/// ([`Arrangement::GeneralSearch`](super::Arrangement::GeneralSearch)) they are every
/// solution it found, and it may have missed some: see
/// [`may_miss_solutions`](Self::may_miss_solutions).
#[derive(Debug, Clone, Copy, Default)]
pub struct Solutions {
    pub(super) items: [Solution; MAX_SOLUTIONS],
    pub(super) len: usize,
    /// Made by the general search.
    pub(super) searched: bool,
}

/// A blank solution, all zeros (the value `Default` gives), as a constant.
const BLANK: Solution = Solution {
    q: [0.0; 6],
    branch: Branch {
        shoulder: Shoulder::Front,
        elbow: Elbow::Up,
        wrist: Wrist::NotFlipped,
        search: None,
    },
    within_limits: false,
    singular: Singularities {
        wrist_aligned: false,
        shoulder_on_axis: false,
        shoulder_boundary: false,
        elbow_stretched: false,
    },
    position_error: 0.0,
    orientation_error: 0.0,
    distance: 0.0,
};

impl Solutions {
    /// No solution: the start of every solve. A constant, which the compiler writes as a
    /// block of zeros (measured: the derived `Default` of the 16 entries, field by field,
    /// cost about 320 instructions per Mover6 solve).
    pub(super) const EMPTY: Solutions = Solutions {
        items: [BLANK; MAX_SOLUTIONS],
        len: 0,
        searched: false,
    };

    /// No solution, keeping the entries' storage as it is (only `len` counts).
    #[inline(always)]
    pub(super) fn clear(&mut self) {
        self.len = 0;
        self.searched = false;
    }

    /// All solutions (within the limits first, then by distance).
    pub fn as_slice(&self) -> &[Solution] {
        &self.items[..self.len]
    }

    /// Number of solutions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there is none (the pose is out of reach; after the general search, possibly
    /// only as far as the search can tell).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether these solutions may be incomplete: `true` when the general search
    /// ([`Arrangement::GeneralSearch`](super::Arrangement::GeneralSearch)) made them (it
    /// returns every solution it finds, each polished and checked by forward kinematics, but
    /// may miss some: see `docs/ik-analytic.md`), `false` for a closed-form family (all
    /// solutions).
    pub fn may_miss_solutions(&self) -> bool {
        self.searched
    }

    /// The solutions inside the joint limits, nearest first.
    pub fn within_limits(&self) -> impl Iterator<Item = &Solution> {
        self.as_slice().iter().filter(|s| s.within_limits)
    }

    /// The solutions outside the joint limits, nearest first.
    pub fn outside_limits(&self) -> impl Iterator<Item = &Solution> {
        self.as_slice().iter().filter(|s| !s.within_limits)
    }

    /// The nearest solution inside the limits.
    pub fn nearest(&self) -> Option<&Solution> {
        self.within_limits().next()
    }

    /// The nearest solution, inside the limits or not.
    pub fn nearest_any(&self) -> Option<&Solution> {
        self.as_slice()
            .iter()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    /// What [`nearest`](Self::nearest) (`within_limits_only`) or
    /// [`nearest_any`](Self::nearest_any) returns on the [sorted](Self::sort) solutions,
    /// picked from these in any order without sorting them: the least key of
    /// [`sort`](Self::sort) (outside the limits, distance, place), and for `nearest_any`
    /// the least (distance, outside the limits, place).
    pub(super) fn nearest_unsorted(&self, within_limits_only: bool) -> Option<&Solution> {
        // One integer per item, compared without branches: distance bits (non-negative, so
        // they order as the values do), then outside the limits, then the place; excluded
        // items get the largest key.
        let best = (0..self.len.min(MAX_SOLUTIONS))
            .map(|i| {
                let s = &self.items[i];
                let d = u128::from(s.distance.abs().to_bits() & !(1 << 63));
                let outside = u128::from(!s.within_limits);
                let key = (d << 8) | (outside << 4) | i as u128;
                if within_limits_only && !s.within_limits {
                    u128::MAX
                } else {
                    key
                }
            })
            .fold(u128::MAX, u128::min);
        (best != u128::MAX).then(|| &self.items[(best & 0xf) as usize])
    }

    /// Sorts in place: an insertion sort of the solutions by (outside the limits, distance),
    /// moving only the `len` filled entries (no copy of the whole array, which has room for
    /// 16: measured, 2.7% fewer instructions per Mover6 solve than sorting indices and
    /// copying the array). The key is one integer: the bits of the distance (non-negative, so
    /// its bits order as the values do) with the top bit set outside the limits.
    #[inline(always)]
    pub(super) fn sort(&mut self) {
        let n = self.len.min(MAX_SOLUTIONS);
        let key = |s: &Solution| {
            (s.distance.abs().to_bits() & !(1 << 63)) | (u64::from(!s.within_limits) << 63)
        };
        let mut keys = [0u64; MAX_SOLUTIONS];
        for (k, s) in keys.iter_mut().zip(&self.items[..n]) {
            *k = key(s);
        }
        for i in 1..n {
            let (k, x) = (keys[i], self.items[i]);
            let mut j = i;
            while j > 0 && keys[j - 1] > k {
                keys[j] = keys[j - 1];
                self.items[j] = self.items[j - 1];
                j -= 1;
            }
            keys[j] = k;
            self.items[j] = x;
        }
    }
}

/// Equal when the same solutions are listed, in the same order, by the same method (the
/// entries past [`len`](Solutions::len) are storage, not compared).
impl PartialEq for Solutions {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice() && self.searched == other.searched
    }
}

impl<'a> IntoIterator for &'a Solutions {
    type Item = &'a Solution;
    type IntoIter = std::slice::Iter<'a, Solution>;
    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}
