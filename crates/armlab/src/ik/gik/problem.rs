//! The generalized IK's least-squares problem: the resolved constraints' residuals and exact
//! Jacobian at a configuration, the algorithms' buffers, and the iteration and time budget.

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

use super::residuals::Term;
use super::ConstraintKind;
use crate::ik::ExitFlag;
use crate::model::{JacobianFrame, Model, QSource, Workspace};
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX};
use std::sync::Arc;
use std::time::Instant;

/// Iterations between two clock reads.
pub(super) const CLOCK_EVERY: usize = 4;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Var {
    Free,
    AtLower,
    AtUpper,
    Frozen,
}

/// Cost and norm at one configuration.
#[derive(Debug, Clone, Copy)]
pub(super) struct Eval {
    /// `f = 1/2 sum w_i r_i^2`.
    pub(super) f: f64,
    /// `|W r|`.
    pub(super) norm: f64,
}

/// The resolved constraints and what evaluating them needs.
#[derive(Debug)]
pub(super) struct Problem {
    pub(super) model: Arc<Model>,
    pub(super) ws: Workspace,
    pub(super) terms: Vec<Term>,
    pub(super) kinds: Vec<ConstraintKind>,
    pub(super) offsets: Vec<usize>,
    /// Residual rows in use (`r`, `w`, `jm` have at least this many; the rest stay zero).
    pub(super) m: usize,
    pub(super) r: DVector<f64>,
    pub(super) w: DVector<f64>,
    pub(super) jm: DMatrix<f64>,
    pub(super) je: Matrix6xX<f64>,
    pub(super) jr: Matrix6xX<f64>,
    /// Intersection of every JointBounds (`+-inf` without one).
    pub(super) jb_lo: Vec<f64>,
    pub(super) jb_hi: Vec<f64>,
    /// Variables that move some constrained frame.
    pub(super) movable: Vec<bool>,
}

impl Problem {
    /// Residuals (and with `jac` their Jacobian) at `x`.
    pub(super) fn eval(&mut self, x: &[f64], jac: bool) -> Eval {
        let Problem {
            model,
            ws,
            terms,
            offsets,
            r,
            w,
            jm,
            je,
            jr,
            ..
        } = self;
        model.fk_unchecked(ws, x);
        let n = x.len();
        let (mut e_frame, mut r_frame) = (usize::MAX, usize::MAX);
        for (t, &off) in terms.iter().zip(offsets.iter()) {
            let k = t.rows();
            let Some((ee, rf)) = t.frames() else {
                continue;
            };
            let rs = &mut r.as_mut_slice()[off..off + k];
            let wsl = &mut w.as_mut_slice()[off..off + k];
            if !jac {
                t.eval(&ws.poses, rs, wsl, None);
                continue;
            }
            let (mut ae, mut ar) = (Matrix6::zeros(), Matrix6::zeros());
            t.eval(&ws.poses, rs, wsl, Some((&mut ae, &mut ar)));
            if ee != e_frame {
                model.jacobian_unchecked(ws, ee, JacobianFrame::Base);
                je.copy_from(&ws.jac);
                e_frame = ee;
            }
            let with_ref = rf != 0;
            if with_ref && rf != r_frame {
                model.jacobian_unchecked(ws, rf, JacobianFrame::Base);
                jr.copy_from(&ws.jac);
                r_frame = rf;
            }
            for i in 0..k {
                for j in 0..n {
                    let mut s = 0.0;
                    for l in 0..6 {
                        s += ae[(i, l)] * je[(l, j)];
                        if with_ref {
                            s += ar[(i, l)] * jr[(l, j)];
                        }
                    }
                    jm[(off + i, j)] = s;
                }
            }
        }
        let (mut f, mut n2) = (0.0, 0.0);
        for i in 0..self.m {
            let wr = self.w[i] * self.r[i];
            f += wr * self.r[i];
            n2 += wr * wr;
        }
        Eval {
            f: 0.5 * f,
            norm: n2.sqrt(),
        }
    }

    /// `g = J^T W r` of the last evaluation with `jac`; frozen variables get 0.
    pub(super) fn gradient(&self, state: &[Var], g: &mut DVector<f64>) {
        for j in 0..g.len() {
            g[j] = if state[j] == Var::Frozen {
                0.0
            } else {
                (0..self.m)
                    .map(|i| self.jm[(i, j)] * self.w[i] * self.r[i])
                    .sum()
            };
        }
    }

    /// Marks the variables on the paths of every constrained frame.
    pub(super) fn mark_movable(&mut self) {
        let model = &*self.model;
        self.movable.iter_mut().for_each(|m| *m = false);
        for t in &self.terms {
            let Some((ee, rf)) = t.frames() else { continue };
            for start in [ee, rf] {
                let mut i = start;
                while i != 0 {
                    match model.qsrc[i] {
                        QSource::Index(k) | QSource::Mimic { index: k, .. } => {
                            self.movable[k] = true
                        }
                        QSource::None => {}
                    }
                    i = model.parent[i];
                }
            }
        }
    }

    /// Row offsets and the row count; grows the buffers if needed (not in the solve loop).
    pub(super) fn layout(&mut self) {
        self.offsets.clear();
        let mut m = 0;
        for t in &self.terms {
            self.offsets.push(m);
            m += t.rows();
        }
        let n = self.model.nq();
        if m > self.r.len() {
            self.r = DVector::zeros(m);
            self.w = DVector::zeros(m);
            self.jm = DMatrix::zeros(m, n);
        }
        self.r.fill(0.0);
        self.w.fill(0.0);
        self.jm.fill(0.0);
        self.m = m;
    }
}

/// The algorithm's buffers.
#[derive(Debug)]
pub(super) struct State {
    pub(super) h: DMatrix<f64>,
    pub(super) x: DVector<f64>,
    pub(super) x_new: DVector<f64>,
    pub(super) g: DVector<f64>,
    pub(super) g_new: DVector<f64>,
    pub(super) s: DVector<f64>,
    pub(super) y: DVector<f64>,
    pub(super) hy: DVector<f64>,
    pub(super) lo: DVector<f64>,
    pub(super) hi: DVector<f64>,
    pub(super) state: Vec<Var>,
}

impl State {
    pub(super) fn new(n: usize) -> Self {
        let v = || DVector::zeros(n);
        State {
            h: DMatrix::identity(n, n),
            x: v(),
            x_new: v(),
            g: v(),
            g_new: v(),
            s: v(),
            y: v(),
            hy: v(),
            lo: v(),
            hi: v(),
            state: vec![Var::Free; n],
        }
    }

    pub(super) fn classify(&mut self, movable: &[bool]) {
        for i in 0..self.x.len() {
            self.state[i] = if !movable[i] || self.lo[i] >= self.hi[i] {
                Var::Frozen
            } else if self.x[i] <= self.lo[i] {
                Var::AtLower
            } else if self.x[i] >= self.hi[i] {
                Var::AtUpper
            } else {
                Var::Free
            };
        }
    }

    /// `H -= H e_i e_i^T H / H_ii`, then exact zeros in row and column `i`.
    pub(super) fn project_out(&mut self, i: usize) {
        let n = self.h.nrows();
        let hii = self.h[(i, i)];
        if hii > 0.0 {
            for k in 0..n {
                self.hy[k] = self.h[(k, i)];
            }
            self.h.ger(-1.0 / hii, &self.hy, &self.hy, 1.0);
        }
        for k in 0..n {
            self.h[(k, i)] = 0.0;
            self.h[(i, k)] = 0.0;
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Budget {
    pub(super) max_iterations: usize,
    pub(super) deadline: Option<Instant>,
}

impl Budget {
    pub(super) fn stop_reason(&self, iterations: usize) -> Option<ExitFlag> {
        if iterations >= self.max_iterations {
            Some(ExitFlag::IterationLimitExceeded)
        } else if iterations % CLOCK_EVERY == 0
            && self.deadline.is_some_and(|d| Instant::now() >= d)
        {
            Some(ExitFlag::TimeLimitExceeded)
        } else {
            None
        }
    }
}
