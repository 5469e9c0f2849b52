//! A jerk-limited, time-optimal profile for streaming to an arm, over the `rsruckig` crate
//! (a Rust port of Ruckig: Berscheid and Kroeger, "Jerk-limited Real-time Trajectory
//! Generation with Arbitrary Target States", RSS 2021; MIT licence).
//!
//! No toolbox counterpart. Two forms: [`jerk_limited_traj`] computes the whole motion at once
//! (samples and the piecewise cubic), [`JerkStreamer`] steps it one control cycle at a time and
//! may be given a new target at any cycle (the new motion starts from the current state).

use super::error::{check_finite_slice, check_positive, TrajError, MAX_SAMPLES};
use super::Trajectory;
use crate::error::Result;
use rsruckig::prelude::{
    DataArrayOrVec, InputParameter, OutputParameter, Ruckig, RuckigResult, ThrowErrorHandler,
};

/// Per-joint limits of a jerk-limited profile (all positive and finite): the motion keeps
/// `|v| <= max_velocity`, `|a| <= max_acceleration`, `|j| <= max_jerk` in every joint, provided
/// the start state is itself within them.
#[derive(Debug, Clone, PartialEq)]
pub struct JerkLimits {
    /// Speed limit per joint.
    pub max_velocity: Vec<f64>,
    /// Acceleration magnitude limit per joint.
    pub max_acceleration: Vec<f64>,
    /// Jerk magnitude limit per joint.
    pub max_jerk: Vec<f64>,
}

/// Position, velocity and acceleration of every joint.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicState {
    /// Positions.
    pub position: Vec<f64>,
    /// Velocities.
    pub velocity: Vec<f64>,
    /// Accelerations.
    pub acceleration: Vec<f64>,
}

impl KinematicState {
    /// At rest at `position`.
    pub fn at_rest(position: &[f64]) -> KinematicState {
        KinematicState {
            position: position.to_vec(),
            velocity: vec![0.0; position.len()],
            acceleration: vec![0.0; position.len()],
        }
    }

    fn check(&self, what: &'static str, n: usize) -> Result<(), TrajError> {
        for v in [&self.position, &self.velocity, &self.acceleration] {
            if v.len() != n {
                return Err(TrajError::SizeMismatch {
                    what,
                    expected: format!("{n} values per position, velocity and acceleration"),
                    got: format!("{}", v.len()),
                });
            }
            check_finite_slice(what, v)?;
        }
        Ok(())
    }
}

fn check_limits(l: &JerkLimits) -> Result<usize, TrajError> {
    let n = l.max_velocity.len();
    if n == 0 {
        return Err(TrajError::Empty {
            what: "max_velocity",
            need: 1,
        });
    }
    for (what, v) in [
        ("max_velocity", &l.max_velocity),
        ("max_acceleration", &l.max_acceleration),
        ("max_jerk", &l.max_jerk),
    ] {
        if v.len() != n {
            return Err(TrajError::SizeMismatch {
                what,
                expected: format!("{n} values (one per joint, like max_velocity)"),
                got: format!("{} values", v.len()),
            });
        }
        check_positive(what, v)?;
    }
    Ok(n)
}

fn daov(v: &[f64]) -> DataArrayOrVec<f64, 0> {
    let mut d = DataArrayOrVec::new(Some(v.len()), 0.0);
    d.copy_from_slice(v);
    d
}

fn input(
    n: usize,
    current: &KinematicState,
    target: &KinematicState,
    l: &JerkLimits,
) -> InputParameter<0> {
    let mut inp = InputParameter::<0>::new(Some(n));
    inp.current_position = daov(&current.position);
    inp.current_velocity = daov(&current.velocity);
    inp.current_acceleration = daov(&current.acceleration);
    inp.target_position = daov(&target.position);
    inp.target_velocity = daov(&target.velocity);
    inp.target_acceleration = daov(&target.acceleration);
    inp.max_velocity = daov(&l.max_velocity);
    inp.max_acceleration = daov(&l.max_acceleration);
    inp.max_jerk = daov(&l.max_jerk);
    inp
}

fn ruckig_err(e: impl std::fmt::Display) -> TrajError {
    TrajError::Jerk(e.to_string().replace('\n', " "))
}

/// The time-optimal jerk-limited motion from `current` to `target` (Ruckig with time
/// synchronisation: every joint arrives at the same time, the slowest joint's minimum time),
/// sampled every `dt` seconds (`dt > 0`; the last sample is the end, at most
/// [`MAX_SAMPLES`] samples).
///
/// Each joint's motion is up to seven phases of constant jerk `j_k` (acceleration ramps,
/// constant acceleration, cruise, and back), so position is a piecewise cubic: on a phase
/// starting at `t_k` with state `(p_k, v_k, a_k)`,
///
/// ```text
/// q(t) = p_k + v_k x + a_k x^2 / 2 + j_k x^3 / 6,   x = t - t_k,   |j_k| <= max_jerk
/// ```
///
/// and the returned `pp` (order 4) has the union of every joint's phase boundaries as breaks.
/// Velocity and acceleration are continuous; at the end every joint has the target position,
/// velocity and acceleration. A start state outside the limits is first braked into them.
///
/// ```
/// use armlab::traj::{jerk_limited_traj, JerkLimits, KinematicState};
/// let lim = JerkLimits { max_velocity: vec![1.0], max_acceleration: vec![1.0], max_jerk: vec![1.0] };
/// let tr = jerk_limited_traj(&KinematicState::at_rest(&[0.0]), &KinematicState::at_rest(&[10.0]),
///     &lim, 0.01).unwrap();
/// // Reach 1 rad/s in 2 s (1 s ramping up the acceleration, 1 s down), cruise, brake alike:
/// // 10 = 1 * (T - 2) gives T = 12 s.
/// assert!((tr.t.last().unwrap() - 12.0).abs() < 1e-9);
/// ```
pub fn jerk_limited_traj(
    current: &KinematicState,
    target: &KinematicState,
    limits: &JerkLimits,
    dt: f64,
) -> Result<Trajectory> {
    let n = check_limits(limits)?;
    current.check("current state", n)?;
    target.check("target state", n)?;
    check_positive("dt", &[dt])?;
    let inp = input(n, current, target, limits);
    let mut otg = Ruckig::<0, ThrowErrorHandler>::new(Some(n), dt);
    let mut traj = rsruckig::prelude::Trajectory::<0>::new(Some(n));
    match otg.calculate(&inp, &mut traj).map_err(ruckig_err)? {
        RuckigResult::Working | RuckigResult::Finished => {}
        other => return Err(TrajError::Jerk(format!("no profile found ({other:?})")).into()),
    }
    let duration = traj.get_duration();
    let count = (duration / dt).ceil();
    if !(count.is_finite() && count < MAX_SAMPLES as f64) {
        return Err(TrajError::TooManySamples {
            what: "jerk-limited samples (duration / dt)",
            got: if count.is_finite() {
                count as usize + 1
            } else {
                usize::MAX
            },
            max: MAX_SAMPLES,
        }
        .into());
    }
    let count = count as usize;

    // Phase boundaries of every joint (single section: brake pre-phases, then seven phases).
    let profiles = &traj.get_profiles()[0];
    let mut breaks = vec![0.0, duration];
    for p in profiles.iter() {
        let b = p.brake.duration;
        breaks.push(p.brake.t[0]);
        breaks.push(b);
        breaks.extend(p.t_sum.iter().map(|t| b + t));
    }
    breaks.retain(|&t| (0.0..=duration).contains(&t));
    breaks.sort_by(f64::total_cmp);
    let tol = 1e-12 * duration.max(1.0);
    let mut merged: Vec<f64> = Vec::new();
    for b in breaks {
        if b < duration - tol && merged.last().is_none_or(|&l| b - l > tol) {
            merged.push(b);
        }
    }
    merged.push(if duration > 0.0 { duration } else { 1.0 });
    let pieces = merged.len() - 1;
    let (mut p, mut v, mut a, mut j) = (
        daov(&vec![0.0; n]),
        daov(&vec![0.0; n]),
        daov(&vec![0.0; n]),
        daov(&vec![0.0; n]),
    );
    let mut coefs = vec![0.0; pieces * n * 4];
    for k in 0..pieces {
        let mut section = None;
        traj.at_time(
            0.5 * (merged[k] + merged[k + 1]),
            &mut None,
            &mut None,
            &mut None,
            &mut Some(&mut j),
            &mut section,
        );
        let mut section = None;
        traj.at_time(
            merged[k],
            &mut Some(&mut p),
            &mut Some(&mut v),
            &mut Some(&mut a),
            &mut None,
            &mut section,
        );
        for i in 0..n {
            let at = (k * n + i) * 4;
            coefs[at..at + 4].copy_from_slice(&[j[i] / 6.0, 0.5 * a[i], v[i], p[i]]);
        }
    }
    let pp = super::error::computed_pp(merged, n, 4, coefs)?;
    let mut t: Vec<f64> = (0..count).map(|k| k as f64 * dt).collect();
    t.push(duration);
    let mut tr = Trajectory::sample(pp, &t);
    // The end state is the target exactly.
    let m = t.len() - 1;
    for i in 0..n {
        tr.q[(i, m)] = target.position[i];
        tr.qd[(i, m)] = target.velocity[i];
        tr.qdd[(i, m)] = target.acceleration[i];
    }
    super::error::finite(tr)
}

/// One control cycle's output of [`JerkStreamer::step`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamStatus {
    /// The motion goes on: call `step` again next cycle.
    Moving,
    /// The target state is reached (position, velocity, acceleration).
    Reached,
}

/// An online jerk-limited generator for streaming joint commands at a fixed control period:
/// each [`step`](JerkStreamer::step) advances one period `dt` along the time-optimal profile
/// (as [`jerk_limited_traj`]) and returns the new commanded state; a new target may be set at
/// any cycle, and the profile is recomputed from the current commanded state, so the command
/// stays continuous in position, velocity and acceleration.
#[derive(Debug)]
pub struct JerkStreamer {
    otg: Ruckig<0, ThrowErrorHandler>,
    input: InputParameter<0>,
    output: OutputParameter<0>,
    n: usize,
}

impl JerkStreamer {
    /// A streamer at `current` with `limits`, cycle `dt` seconds (> 0), holding still until
    /// a target is set (its target is `current` at rest).
    pub fn new(current: &KinematicState, limits: &JerkLimits, dt: f64) -> Result<JerkStreamer> {
        let n = check_limits(limits)?;
        current.check("current state", n)?;
        check_positive("dt", &[dt])?;
        let hold = KinematicState::at_rest(&current.position);
        Ok(JerkStreamer {
            otg: Ruckig::new(Some(n), dt),
            input: input(n, current, &hold, limits),
            output: OutputParameter::new(Some(n)),
            n,
        })
    }

    /// Sets the target state (positions, and velocities / accelerations to arrive with,
    /// usually zero); the next [`step`](Self::step) plans from the current commanded state.
    pub fn set_target(&mut self, target: &KinematicState) -> Result<()> {
        target.check("target state", self.n)?;
        self.input.target_position.copy_from_slice(&target.position);
        self.input.target_velocity.copy_from_slice(&target.velocity);
        self.input
            .target_acceleration
            .copy_from_slice(&target.acceleration);
        Ok(())
    }

    /// Advances one cycle: the commanded state is then [`state`](Self::state).
    pub fn step(&mut self) -> Result<StreamStatus> {
        let r = self
            .otg
            .update(&self.input, &mut self.output)
            .map_err(ruckig_err)?;
        self.output.pass_to_input(&mut self.input);
        match r {
            RuckigResult::Working => Ok(StreamStatus::Moving),
            RuckigResult::Finished => Ok(StreamStatus::Reached),
            other => Err(TrajError::Jerk(format!("no profile found ({other:?})")).into()),
        }
    }

    /// The current commanded state (after the last step; the start state before any).
    pub fn state(&self) -> KinematicState {
        KinematicState {
            position: self.input.current_position.to_vec(),
            velocity: self.input.current_velocity.to_vec(),
            acceleration: self.input.current_acceleration.to_vec(),
        }
    }

    /// The duration of the motion planned at the last step (seconds from that plan's start).
    pub fn planned_duration(&self) -> f64 {
        self.output.trajectory.get_duration()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JerkLimits {
        JerkLimits {
            max_velocity: vec![1.0, 0.5, 2.0],
            max_acceleration: vec![2.0, 1.0, 3.0],
            max_jerk: vec![8.0, 5.0, 10.0],
        }
    }

    #[test]
    fn offline_profile_respects_limits_and_reaches_the_target_at_rest() {
        let l = limits();
        let start = KinematicState {
            position: vec![0.0, 1.0, -1.0],
            velocity: vec![0.5, -0.2, 0.0],
            acceleration: vec![0.0, 0.3, -1.0],
        };
        let goal = KinematicState::at_rest(&[2.0, -0.5, 0.3]);
        let dt = 0.002;
        let tr = jerk_limited_traj(&start, &goal, &l, dt).unwrap();
        let m = tr.t.len();
        for c in 0..m {
            for i in 0..3 {
                assert!(tr.qd[(i, c)].abs() <= l.max_velocity[i] * (1.0 + 1e-9));
                assert!(tr.qdd[(i, c)].abs() <= l.max_acceleration[i] * (1.0 + 1e-9));
            }
        }
        let pp = &tr.pp;
        for i in 0..3 {
            // Start state and end state from the piecewise polynomial itself.
            assert!((pp.eval(0.0)[i] - start.position[i]).abs() < 1e-12);
            assert!((pp.eval_derivative(0.0, 1)[i] - start.velocity[i]).abs() < 1e-12);
            assert!((pp.eval_derivative(0.0, 2)[i] - start.acceleration[i]).abs() < 1e-12);
            let end = pp.interval()[1];
            assert!((pp.eval(end)[i] - goal.position[i]).abs() < 1e-9);
            assert!(pp.eval_derivative(end, 1)[i].abs() < 1e-9);
            assert!(pp.eval_derivative(end, 2)[i].abs() < 1e-9);
        }
        // Continuity of q, qd, qdd at every break, and the jerk bound on every piece.
        for (k, &b) in pp.breaks()[1..pp.pieces()].iter().enumerate() {
            for d in 0..3 {
                let left = {
                    let c = (0..3).map(|i| {
                        let co = pp.coef(k, i);
                        let x = b - pp.breaks()[k];
                        let poly = |c: &[f64]| match d {
                            0 => ((c[0] * x + c[1]) * x + c[2]) * x + c[3],
                            1 => (3.0 * c[0] * x + 2.0 * c[1]) * x + c[2],
                            _ => 6.0 * c[0] * x + 2.0 * c[1],
                        };
                        poly(co)
                    });
                    c.collect::<Vec<_>>()
                };
                let right = pp.eval_derivative(b, d);
                for i in 0..3 {
                    assert!(
                        (left[i] - right[i]).abs() < 1e-9,
                        "derivative {d} jumps at {b}"
                    );
                }
            }
            for i in 0..3 {
                assert!(6.0 * pp.coef(k, i)[0].abs() <= l.max_jerk[i] * (1.0 + 1e-9));
            }
        }
    }

    #[test]
    fn streaming_reaches_the_target_and_retargets_continuously() {
        let l = limits();
        let dt = 0.004;
        let mut s = JerkStreamer::new(&KinematicState::at_rest(&[0.0, 0.0, 0.0]), &l, dt).unwrap();
        s.set_target(&KinematicState::at_rest(&[1.0, 1.0, 1.0]))
            .unwrap();
        let mut prev = s.state();
        let mut cycles = 0;
        let mut status = StreamStatus::Moving;
        while status == StreamStatus::Moving {
            status = s.step().unwrap();
            cycles += 1;
            if cycles == 300 {
                // Change of mind half way: go back.
                s.set_target(&KinematicState::at_rest(&[-0.5, 0.2, 0.0]))
                    .unwrap();
            }
            let now = s.state();
            for i in 0..3 {
                assert!(now.velocity[i].abs() <= l.max_velocity[i] * (1.0 + 1e-9));
                assert!(now.acceleration[i].abs() <= l.max_acceleration[i] * (1.0 + 1e-9));
                // Jerk between cycles within the limit (finite difference of acceleration).
                let jerk = (now.acceleration[i] - prev.acceleration[i]) / dt;
                assert!(
                    jerk.abs() <= l.max_jerk[i] * (1.0 + 1e-6),
                    "jerk {jerk} at cycle {cycles}"
                );
                // Position moves by about v dt per cycle: continuity.
                let dp = now.position[i] - prev.position[i];
                assert!((dp - 0.5 * (now.velocity[i] + prev.velocity[i]) * dt).abs() < 1e-6);
            }
            prev = now;
            assert!(cycles < 100_000, "never arrived");
        }
        let end = s.state();
        for (i, &goal) in [-0.5, 0.2, 0.0].iter().enumerate() {
            assert!((end.position[i] - goal).abs() < 1e-9);
            assert!(end.velocity[i].abs() < 1e-9);
            assert!(end.acceleration[i].abs() < 1e-9);
        }
    }

    #[test]
    fn bad_limits_and_states_are_errors() {
        let mut l = limits();
        l.max_jerk[1] = 0.0;
        let s = KinematicState::at_rest(&[0.0; 3]);
        let e = jerk_limited_traj(&s, &s, &l, 0.01).unwrap_err();
        assert_eq!(
            e.to_string(),
            "max_jerk: entry index 2 is 0, but it must be positive"
        );
        let e = jerk_limited_traj(&s, &KinematicState::at_rest(&[0.0; 2]), &limits(), 0.01)
            .unwrap_err();
        assert!(e.to_string().starts_with("target state: expected 3 values"));
        let e = JerkStreamer::new(&s, &limits(), f64::NAN).unwrap_err();
        assert!(e.to_string().starts_with("dt: entry index 1 is NaN"));
        let far = KinematicState::at_rest(&[1e9, 0.0, 0.0]);
        assert!(jerk_limited_traj(&s, &far, &limits(), 1e-6).is_err());
    }
}
