//! The numeric IK's buffers and its objective: the optimisation core's [`Buffers`] (fixed
//! sizes for 6, 7 and 8 configuration entries, allocated once otherwise), the error Jacobian
//! Levenberg-Marquardt keeps, and the pose residual of [`cost`](super::cost) as an
//! [`Objective`] of the core ([`PoseObjective`]).

use super::cost::{Eval, Evaluator};
use crate::ik::optim::{Buffers, Evaluation, Objective};
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OMatrix, OVector, U6};

impl Evaluation for Eval {
    #[inline]
    fn f(&self) -> f64 {
        self.f
    }
    #[inline]
    fn norm(&self) -> f64 {
        self.norm
    }
}

/// Every buffer a solve needs; `D` is `U6`, `U7` or `U8` for that many configuration entries
/// and `Dyn` otherwise.
#[derive(Debug)]
pub(crate) struct Core<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<U6, D>,
{
    /// The optimisation core's buffers; `b.movable` marks the body's path.
    pub b: Buffers<D>,
    /// Error Jacobian (LM).
    pub je: OMatrix<f64, U6, D>,
    /// `W Je` (LM).
    pub wje: OMatrix<f64, U6, D>,
    /// Which variables turn the body's path only through revolute joints by whole turns (a
    /// change of `2 pi` leaves the body's pose unchanged): the ones a wrap may turn.
    pub periodic: Vec<bool>,
}

impl<D: Dim> Core<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<U6, D>,
{
    pub fn new(d: D) -> Self {
        Core {
            b: Buffers::new(d),
            je: OMatrix::<f64, U6, D>::zeros_generic(U6, d),
            wje: OMatrix::<f64, U6, D>::zeros_generic(U6, d),
            periodic: vec![false; d.value()],
        }
    }

    /// The buffers and the pose objective of `ev` over this core's Jacobian buffers.
    #[cfg(test)]
    pub fn split<'a>(
        &'a mut self,
        ev: &'a mut Evaluator,
    ) -> (&'a mut Buffers<D>, PoseObjective<'a, D>) {
        let (b, obj, _) = self.parts(ev);
        (b, obj)
    }

    /// The buffers, the pose objective of `ev` over this core's Jacobian buffers, and which
    /// variables are periodic.
    #[inline]
    pub fn parts<'a>(
        &'a mut self,
        ev: &'a mut Evaluator,
    ) -> (&'a mut Buffers<D>, PoseObjective<'a, D>, &'a [bool]) {
        (
            &mut self.b,
            PoseObjective {
                ev,
                je: &mut self.je,
                wje: &mut self.wje,
            },
            &self.periodic,
        )
    }
}

/// The toolbox's pose residual `e = [log(R_d R^T); p_d - p]` with weights `W` as an objective
/// of the optimisation core: the cost, the exact gradient through the inverse right Jacobian
/// of SO(3), and the error Jacobian for Levenberg-Marquardt (see [`cost`](super::cost)).
#[derive(Debug)]
pub(crate) struct PoseObjective<'a, D: Dim>
where
    DefaultAllocator: Allocator<U6, D>,
{
    pub ev: &'a mut Evaluator,
    je: &'a mut OMatrix<f64, U6, D>,
    wje: &'a mut OMatrix<f64, U6, D>,
}

impl<D: Dim> Objective<D> for PoseObjective<'_, D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<U6, D>,
{
    type Eval = Eval;

    #[inline]
    fn eval(&mut self, x: &[f64]) -> Eval {
        self.ev.eval(x)
    }

    /// The path FK of the last evaluation is the one at `x`.
    #[inline]
    fn gradient(&mut self, _x: &[f64], at: &Eval, g: &mut OVector<f64, D>) {
        self.ev.gradient(at, g);
    }

    #[inline]
    fn linearize(&mut self, _x: &[f64], at: &Eval, g: &mut OVector<f64, D>) {
        self.ev.error_jacobian(at, self.je, g);
        let n = g.nrows();
        for k in 0..6 {
            for j in 0..n {
                self.wje[(k, j)] = self.ev.w[k] * self.je[(k, j)];
            }
        }
    }

    #[inline]
    fn normal_matrix(&self, h: &mut OMatrix<f64, D, D>) {
        h.gemm_tr(1.0, self.je, self.wje, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::numeric::path::PathFk;
    use crate::ik::optim::{bfgs, Budget};
    use crate::ik::IkParams;
    use nalgebra::Dyn;

    /// The Mover6's link6 against a target away from `x` (no bounds, no handover, the
    /// toolbox's release rule, no cap on the first step), with the gradient at `x` in `c.b.g`.
    fn mover6_run_setup(x: [f64; 6]) -> (Core<Dyn>, Evaluator) {
        let model = crate::robots::mover6().unwrap().compile().unwrap();
        let mut path = PathFk::new(&model);
        path.build(&model, 6);
        let target = crate::spatial::pose_from_xyz_rpy([0.25, -0.1, 0.3], [0.4, 1.2, -0.3]);
        let mut ev = Evaluator {
            path,
            body: 6,
            r_d: *target.rotation.matrix(),
            p_d: target.translation.vector,
            w: [1.0; 6],
        };
        let mut c = Core::<Dyn>::new(Dyn(6));
        for i in 0..6 {
            c.b.x[i] = x[i];
            c.b.lo[i] = f64::NEG_INFINITY;
            c.b.hi[i] = f64::INFINITY;
            c.b.movable[i] = true;
        }
        let e = ev.eval(c.b.x.as_slice());
        ev.gradient(&e, &mut c.b.g);
        (c, ev)
    }

    /// One BFGS iteration from `x0` with `c`'s settings; returns the new point.
    fn one_iteration(c: &mut Core<Dyn>, ev: &mut Evaluator, x0: &[f64; 6]) -> [f64; 6] {
        c.b.x.copy_from_slice(x0);
        let budget = Budget {
            max_iterations: 1,
            deadline: None,
        };
        let (b, mut obj) = c.split(ev);
        let out = bfgs::run(b, &mut obj, &IkParams::bfgs(), budget);
        assert_eq!(out.iterations, 1);
        std::array::from_fn(|i| b.x[i])
    }

    #[test]
    fn a_release_factor_of_zero_drops_an_inward_bound_at_once() {
        let x0 = [0.3, -0.2, 0.5, 0.1, 0.6, -0.4];
        let (mut c, mut ev) = mover6_run_setup(x0);
        // The joint with the smallest gradient gets a bound at x0 on the side its descent
        // leaves: a positive multiplier, but one below 2 |H g| (H = I without that joint).
        let k = (0..6)
            .min_by(|a, b| c.b.g[*a].abs().total_cmp(&c.b.g[*b].abs()))
            .unwrap();
        let gk = c.b.g[k];
        assert!(gk != 0.0);
        if gk > 0.0 {
            c.b.hi[k] = x0[k];
        } else {
            c.b.lo[k] = x0[k];
        }
        let hg_rest = (0..6)
            .filter(|i| *i != k)
            .map(|i| c.b.g[i] * c.b.g[i])
            .sum::<f64>()
            .sqrt();
        assert!(gk.abs() < 2.0 * hg_rest, "{gk} vs {hg_rest}");
        // The toolbox's rule keeps it on its bound for this iteration...
        c.b.release_factor = 2.0;
        let x1 = one_iteration(&mut c, &mut ev, &x0);
        assert_eq!(x1[k], x0[k]);
        assert!((0..6).any(|i| x1[i] != x0[i]));
        // ...a factor of 0 drops it and the joint moves into the box, along -g.
        c.b.release_factor = 0.0;
        let x1 = one_iteration(&mut c, &mut ev, &x0);
        assert!((x1[k] - x0[k]) * gk < 0.0, "{} -> {}", x0[k], x1[k]);
    }

    #[test]
    fn the_first_step_moves_no_variable_by_more_than_its_cap() {
        let x0 = [0.0; 6];
        let (mut c, mut ev) = mover6_run_setup(x0);
        let largest = |x1: &[f64; 6]| (0..6).map(|i| (x1[i] - x0[i]).abs()).fold(0.0, f64::max);
        // From H = I the first step is -g (or a backtracked part of it): more than 0.1 here.
        let uncapped = largest(&one_iteration(&mut c, &mut ev, &x0));
        assert!(uncapped > 0.1, "{uncapped}");
        c.b.first_step_max = 0.1;
        let capped = largest(&one_iteration(&mut c, &mut ev, &x0));
        assert!(capped <= 0.1 + 1e-15, "{capped}");
        assert!(capped > 0.0);
    }
}
