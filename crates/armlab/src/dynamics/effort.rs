//! Joint torques along a trajectory and where they exceed the joints' effort limits (URDF
//! `<limit effort>`).

use crate::error::Result;
use crate::Model;
use nalgebra::DMatrix;

/// One joint's torques along a trajectory against its effort limit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EffortReport {
    /// The joint.
    pub joint: String,
    /// Its effort limit (N m or N), if the description gives one.
    pub limit: Option<f64>,
    /// The largest `|tau|` along the trajectory.
    pub peak: f64,
    /// The time of that peak (s).
    pub peak_time: f64,
    /// How many samples exceed the limit (0 without a limit).
    pub samples_over: usize,
    /// The time of the first sample over the limit.
    pub first_over_time: Option<f64>,
    /// The time of the last sample over the limit.
    pub last_over_time: Option<f64>,
}

impl Model {
    /// Effort limits (URDF `<limit effort>`, N m or N) in configuration order, where known.
    pub fn max_efforts(&self) -> Vec<Option<f64>> {
        let bodies = self.description().bodies();
        self.q_frame
            .iter()
            .map(|&f| bodies[f - 1].joint().max_effort)
            .collect()
    }

    /// The inverse dynamics (no external wrenches) at every sample of a trajectory: `q`, `qd`,
    /// `qdd` are `nq x m` (column `c` one sample, as [`crate::traj::Trajectory`]); returns the
    /// torques, `nq x m`.
    pub fn trajectory_torques(
        &self,
        q: &DMatrix<f64>,
        qd: &DMatrix<f64>,
        qdd: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>> {
        let n = self.nq();
        let m = q.ncols();
        for (what, x) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if x.nrows() != n || x.ncols() != m {
                return Err(crate::Error::BatchShape {
                    what: what.to_string(),
                    len: x.len(),
                    rows: m,
                    width: n,
                });
            }
        }
        let mut ws = self.workspace();
        let mut tau = DMatrix::zeros(n, m);
        for c in 0..m {
            let t = self.inverse_dynamics(
                &mut ws,
                q.column(c).as_slice(),
                Some(qd.column(c).as_slice()),
                Some(qdd.column(c).as_slice()),
                None,
            )?;
            tau.column_mut(c).copy_from_slice(t);
        }
        Ok(tau)
    }

    /// Per joint: the peak torque of `tau` (`nq x m`, at times `t`) and the samples where
    /// `|tau|` exceeds the joint's effort limit ([`Model::max_efforts`]).
    pub fn effort_report(&self, t: &[f64], tau: &DMatrix<f64>) -> Vec<EffortReport> {
        let names = self.config_joint_names();
        self.max_efforts()
            .into_iter()
            .enumerate()
            .map(|(i, limit)| {
                let mut r = EffortReport {
                    joint: names[i].to_string(),
                    limit,
                    peak: 0.0,
                    peak_time: t.first().copied().unwrap_or(0.0),
                    samples_over: 0,
                    first_over_time: None,
                    last_over_time: None,
                };
                for (c, &tc) in t.iter().enumerate().take(tau.ncols()) {
                    let v = tau[(i, c)].abs();
                    if v > r.peak {
                        r.peak = v;
                        r.peak_time = tc;
                    }
                    if limit.is_some_and(|l| v > l) {
                        r.samples_over += 1;
                        r.first_over_time.get_or_insert(tc);
                        r.last_over_time = Some(tc);
                    }
                }
                r
            })
            .collect()
    }
}
