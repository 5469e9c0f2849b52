//! The generalized IK's least-squares problem: the resolved constraints' residuals and exact
//! Jacobian at a configuration, an [`Objective`] of the optimisation core.

// Numeric loops index several parallel buffers by joint.
#![allow(clippy::needless_range_loop)]

use super::residuals::Term;
use super::ConstraintKind;
use crate::ik::optim::{
    least_squares_gradient, least_squares_normal_matrix, Cost as Eval, Objective,
};
use crate::model::{JacobianFrame, Model, QSource, Workspace};
use nalgebra::{DMatrix, DVector, Dyn, Matrix6, Matrix6xX, OMatrix, OVector};
use std::sync::Arc;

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
    pub(super) fn evaluate(&mut self, x: &[f64], jac: bool) -> Eval {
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

impl Objective<Dyn> for Problem {
    type Eval = Eval;

    #[inline]
    fn eval(&mut self, x: &[f64]) -> Eval {
        Problem::evaluate(self, x, false)
    }

    /// The residuals again at `x`, with their Jacobian this time.
    #[inline]
    fn gradient(&mut self, x: &[f64], _at: &Eval, g: &mut OVector<f64, Dyn>) {
        Problem::evaluate(self, x, true);
        least_squares_gradient(
            &self.jm,
            self.w.as_slice(),
            self.r.as_slice(),
            self.m,
            &self.movable,
            g,
        );
    }

    #[inline]
    fn linearize(&mut self, x: &[f64], at: &Eval, g: &mut OVector<f64, Dyn>) {
        self.gradient(x, at, g);
    }

    #[inline]
    fn normal_matrix(&self, h: &mut OMatrix<f64, Dyn, Dyn>) {
        least_squares_normal_matrix(&self.jm, self.w.as_slice(), self.m, h);
    }
}
