//! Any other 6R chain ([`Arrangement::GeneralSearch`](super::Arrangement::GeneralSearch)):
//! a two-dimensional search over two joints, the other four solved in closed form, every
//! candidate polished by Newton's method on the chain and checked by forward kinematics. It
//! returns every solution it finds and says that it may miss some
//! ([`Solutions::may_miss_solutions`](super::Solutions::may_miss_solutions)).
//!
//! # Method
//!
//! The search works on the chain `T(q) = E1 ... E6 M` or on its reverse
//! (`T^-1 = M^-1 E6(-q6) ... E1(-q1)`, again a 6R chain, with `q1 .. q6` in reverse order),
//! and searches joints 1 and 2 or joints 1 and 6 of it: four decompositions, of which
//! construction takes one (see [`Search::new`]). Joints are counted from 1 here, in the
//! order of the chain searched, and written for joints 1 and 2 searched; with joints 1 and 6
//! searched, joints 2 to 4 play the part of 3 to 5 below and joint 5 that of 6.
//!
//! 1. *A point `p` of axis 6* is fixed by joint 6, so `E1 ... E5 p = c = T_d M^-1 p`; and
//!    `R1 ... R5 h6 = u = R_d R_M^T h6` (joint 6 turns about `h6`). These two are the whole
//!    pose: with both, `q6` follows by subproblem 1. (`p` is the point nearest axis 5
//!    moved by `0` or `+-` the arm's size along `h6`, whichever conditions step 3 best.)
//! 2. *The grid.* The two searched joints run over a uniform `SEARCH_GRID x SEARCH_GRID`
//!    grid of the torus. At each point, `c' = (E1 E2)^-1 c` and `u' = (R1 R2)^T u` (joints
//!    1 and 6: `c' = E1^-1 T_d M^-1 E6^-1 p`, `u' = R1^T R_d R_M^T R6^T h5`).
//! 3. *Joints 3 to 5 for the position* (the three-revolute position problem,
//!    `E3 E4 E5 p = c'`, up to 8 roots here). Joint 3 keeps the distance from a point `o3` of
//!    its axis and the height along `h3`, so `v = E4 E5 p` must satisfy
//!    `|v - o3|^2 = |c' - o3|^2` and `h3 . (v - o3) = h3 . (c' - o3)`; with
//!    `v = o4 + R4 x`, `x = E5 p - o4` (affine in `cos q5`, `sin q5`), both are linear in
//!    `(cos q4, sin q4)`: `a_i cos q4 + b_i sin q4 = g_i`, whose coefficients depend on `q5`
//!    only and whose right sides on the grid point only through the two numbers above.
//!    - In general, Cramer's rule gives `(cos q4, sin q4) = (Dc, Ds) / D`, and
//!      `F(q5) = Dc^2 + Ds^2 - D^2 = 0` (a trigonometric polynomial of degree 4 in `q5`) is
//!      the condition that it is a unit vector. `F` is sampled at `SEARCH_INNER_SAMPLES`
//!      values of `q5` (its coefficients tabulated at construction), each sign change
//!      bracketed and refined by the Illinois variant of regula falsi
//!      (`SEARCH_INNER_STEPS` steps at most), then `q4` from Cramer's rule.
//!    - When axes 3 and 4 meet (the distance from their common point involves neither
//!      joint) or are parallel (the height along them involves neither), one equation holds
//!      `q5` alone and the other then gives `q4`: two equations `a cos + b sin = e`, up to 4
//!      roots in closed form, where `D` vanishes identically.
//!
//!    Then `q3` by subproblem 1.
//! 4. *The residual* of each root is `e = |R3 R4 R5 h6 - u'|`, the miss of axis 6's
//!    direction: zero exactly at a solution. A root is a candidate where `e` is a local
//!    minimum of the grid: no lower than the same branch (the neighbour's root nearest in
//!    `q3 .. q5`, within `SEARCH_MATCH` rad) at each of the 8 neighbouring grid points, and
//!    below `SEARCH_MAX_RESIDUAL`.
//! 5. *Polish and check.* The candidates, lowest `e` first (at most `SEARCH_MAX_POLISH`),
//!    complete with `q6` (subproblem 1) and are polished by Newton's method on the model's
//!    chain ([`Chain::polish`]); one is kept if forward kinematics of the chain then misses
//!    the target by at most [`POLISHED_TOLERANCE`] (metres, radians), and once when several
//!    reach the same configuration.
//!
//! # What it may miss
//!
//! A sign change of `F` between two samples is found; two roots between the same two samples
//! (a tangency: the three-revolute position problem at the edge of its reach) are not. A
//! solution whose grid cells hold no root of its branch (the set of searched angles where
//! the inner problem has roots is thin near it) gives no candidate. Two solutions in one
//! grid cell on one branch give one minimum; the polish from a minimum may end on a solution
//! already found. A chain whose inner problem is degenerate in all four decompositions
//! (every axis parallel, for example) is refused at construction. Measured (the suite's
//! `ik_general` tests): on random chains in general position the configuration a target
//! was made from is found for 200 of 200 targets (398 of 400 on another draw), 4.3
//! solutions per target; on chains just beyond a family's tolerance 47 to 50 of 50.
//!
//! # Cost
//!
//! Bounded: `SEARCH_GRID^2` grid points, each with `SEARCH_INNER_SAMPLES` samples of `F` and
//! at most `SEARCH_INNER_STEPS` refinement steps per root (or the closed form of the special
//! cases), then at most `SEARCH_MAX_POLISH` polishes of at most `POLISH_MAX_STEPS` steps: a
//! few milliseconds per pose. One allocation per solve (the grid's roots, 4096 cells of
//! 8 roots); none in the loops (the candidates are a fixed array of `SEARCH_MAX_POLISH`).

use super::chain::{closest_points, Chain};
use super::solution::MAX_SOLUTIONS;
use super::subproblems::{rotate, sp1, Angle, Harmonic};
use super::tolerances::{FAMILY_TOL, GEOM_TOL, POLISHED_TOLERANCE};
use crate::spatial::{angdiff, wrap_to_pi, Pose};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{PI, TAU};

/// Grid points per turn of each of the two searched joints: `64 x 64 = 4096` points, a
/// spacing of `2 pi / 64 = 0.098` rad. Two solutions of one branch closer than about a
/// spacing may show as one minimum.
pub const SEARCH_GRID: usize = 64;
/// Samples per turn of the inner joint (`q5` of the searched chain) at which the sign of the
/// position condition `F` is tested: a spacing of `0.196` rad. Two roots closer than that
/// (near a tangency) are missed. Measured on the suite's random chains: 64 samples found the
/// same generating configurations (398 of 400) in about 1.8 times the time (one run each).
pub const SEARCH_INNER_SAMPLES: usize = 32;
/// At most this many refinement steps (Illinois) per bracketed root of `F`; they stop earlier
/// at a bracket of `1e-8` rad. The root only needs to be good to a small fraction of the
/// grid's spacing (its residual is compared with the neighbours'): the polish does the rest.
pub const SEARCH_INNER_STEPS: usize = 10;
/// At most this many candidates (local minima of the residual) are polished per pose, lowest
/// residual first.
pub const SEARCH_MAX_POLISH: usize = 96;
/// A root at a neighbouring grid point is the same branch if each of `q3 .. q5` differs by
/// at most this (radians).
pub const SEARCH_MATCH: f64 = 0.6;
/// Only local minima with a residual `e = |R3 R4 R5 h6 - u'|` (a chord of the unit sphere,
/// at most 2) below this are polished.
pub const SEARCH_MAX_RESIDUAL: f64 = 0.6;
/// At most this many roots of `F` per grid point (`F` has degree 4 in `q5`: at most 8
/// roots).
const INNER_MAX: usize = 8;
/// Two polished solutions are the same if every joint agrees to this, modulo `2 pi`.
const SAME_TOL: f64 = 1e-7;

/// The coefficients of the two equations in `(cos q4, sin q4)` at one value of `q5`:
/// `a1 c + b1 s = r2 + g1`, `a2 c + b2 s = d + g2`, with `r2 = |c' - o3|^2` and
/// `d = h3 . (c' - o3)` from the grid point. Also `x = E5 p - o4`.
#[derive(Debug, Clone, Copy, Default)]
struct Inner {
    a1: f64,
    b1: f64,
    g1: f64,
    a2: f64,
    b2: f64,
    g2: f64,
}

/// What the search needs of the chain, computed at construction.
#[derive(Debug, Clone)]
pub(super) struct Search {
    /// The chain searched: the solver's, or its reverse.
    chain: Chain,
    /// Whether `chain` is the reverse (its joint `k` is the solver's joint `5 - k`).
    reversed: bool,
    /// Which two joints are searched: 1 and 2 (`false`; the inner problem is joints 3 to 5
    /// carrying a point of axis 6), or 1 and 6 (`true`; joints 2 to 4 carrying a point of
    /// axis 5). Joints counted from 1 in the searched chain.
    ends: bool,
    /// The axes of the inner problem's three joints and of the joint that fixes `p`:
    /// `h3 .. h6` (or `h2 .. h5` with `ends`), named `h3 .. h6` below.
    ih: [Vector3<f64>; 4],
    /// `M^-1` of the searched chain (the solver's `M^-1`, or `M` for the reverse).
    m_inv: Pose,
    /// The point of axis 6 the position condition carries (see [`Search::new`]).
    p: Vector3<f64>,
    /// `x(q5) = a0 + cos q5 a1 + sin q5 a2`.
    x0: Vector3<f64>,
    x1: Vector3<f64>,
    x2: Vector3<f64>,
    /// How joints 3 to 5 are solved at a grid point.
    mode: Mode,
    /// The points of axes 3 and 4 the conditions use (their common point in
    /// [`Mode::Meet`]), and `g = o4 - o3`.
    o3: Vector3<f64>,
    g: Vector3<f64>,
    /// [`Mode::Meet`] and [`Mode::Parallel`]: the equation of `q5` alone,
    /// `k0 + harmonic(q5) = e(grid point)`.
    k0: f64,
    q5_eq: Harmonic,
    /// [`Inner`] at the samples `q5 = -pi + 2 pi k / SEARCH_INNER_SAMPLES`.
    table: Box<[Inner; SEARCH_INNER_SAMPLES]>,
}

/// How the inner problem (joints 3 to 5 for the position of `p`) is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Axes 3 and 4 in general position: `F(q5)` sampled and its roots refined.
    General,
    /// Axes 3 and 4 meet in `o` (to [`FAMILY_TOL`] of the arm's size): the distance from
    /// `o`, which joints 3 and 4 keep, gives `q5` (`|x(q5)|^2 = |c' - o|^2`, subproblem 3 as
    /// `a cos + b sin = e`), then the height along `h3` gives `q4`; closed form, up to 4
    /// roots.
    Meet,
    /// Axes 3 and 4 parallel (to [`FAMILY_TOL`]): the height along `h3`, which joint 4
    /// keeps, gives `q5`, then the distance from `o3` gives `q4`; up to 4 roots.
    Parallel,
}

/// An inner problem whose conditioning (mean `|D| / scale^3` for [`Mode::General`], the
/// amplitude of `q5`'s equation over `scale^2` or `scale` for the others) is at most this is
/// degenerate and not used.
const DEGENERATE: f64 = 1e-6;

/// One root of the inner problem at a grid point: `q3, q4, q5` and the residual `e`.
#[derive(Debug, Clone, Copy, Default)]
struct Root {
    q: [f64; 3],
    e: f64,
}

/// The roots at one grid point.
#[derive(Debug, Clone, Copy, Default)]
struct Cell {
    n: u8,
    roots: [Root; INNER_MAX],
}

impl Cell {
    /// Adds a root, unless the cell holds [`INNER_MAX`] already.
    #[inline(always)]
    fn push(&mut self, root: Root) {
        if (self.n as usize) < INNER_MAX {
            self.roots[self.n as usize] = root;
            self.n += 1;
        }
    }
}

/// The value `-pi + 2 pi k / n`.
fn grid_angle(k: usize, n: usize) -> f64 {
    -PI + TAU * k as f64 / n as f64
}

impl Search {
    /// The search of `chain` or of its reverse, searching joints 1 and 2 or 1 and 6, with
    /// the point `p` of axis 6 (5) at `t = -scale, 0, +scale` along its axis from the point
    /// nearest the axis before: of these twelve, one whose axes 3 and 4 (2 and 3) meet or
    /// are parallel to [`FAMILY_TOL`] if any ([`Mode::Meet`], [`Mode::Parallel`]: the inner
    /// problem in closed form, the largest amplitude of `q5`'s equation first), else the one
    /// whose inner problem is best conditioned (the largest mean `|D|` over the samples, over
    /// `scale^3`; it grows with `p`'s distance from the axis that turns it: the point nearest
    /// that axis alone missed the generating configuration for 5% of the suite's random
    /// targets, `+-scale` for 0.5%). `Err` with the reason when all are degenerate
    /// ([`DEGENERATE`]).
    pub(super) fn new(chain: &Chain, scale: f64) -> std::result::Result<Search, &'static str> {
        let mut general: Option<(f64, Search)> = None;
        let mut special: Option<(f64, Search)> = None;
        let rev = reverse(chain);
        for (c, reversed, m_inv, ends) in [
            (chain, false, chain.m.inverse(), false),
            (chain, false, chain.m.inverse(), true),
            (&rev, true, chain.m, false),
            (&rev, true, chain.m, true),
        ] {
            let (h, o) = (&c.h, &c.o);
            let i = if ends { 1 } else { 2 };
            let mode = if h[i].cross(&h[i + 1]).norm() < FAMILY_TOL {
                Mode::Parallel
            } else {
                let (a, b) = closest_points(&o[i], &h[i], &o[i + 1], &h[i + 1]);
                if (a - b).norm() < FAMILY_TOL * scale {
                    Mode::Meet
                } else {
                    Mode::General
                }
            };
            for t in [-1.0, 0.0, 1.0] {
                let of = |mode| Search::of(c.clone(), reversed, m_inv, ends, t * scale, mode);
                let s = of(Mode::General);
                let k = s.conditioning(scale);
                // NaN (a degenerate chain) compares false: never taken.
                if general.as_ref().is_none_or(|(b, _)| k > *b) {
                    general = Some((k, s));
                }
                if mode != Mode::General {
                    let s = of(mode);
                    let k =
                        s.q5_eq.amplitude() / scale.powi(if mode == Mode::Meet { 2 } else { 1 });
                    if special.as_ref().is_none_or(|(b, _)| k > *b) {
                        special = Some((k, s));
                    }
                }
            }
        }
        if let Some((_, s)) = special.filter(|(k, _)| *k > DEGENERATE) {
            return Ok(s);
        }
        if let Some((_, s)) = general.filter(|(k, _)| *k > DEGENERATE) {
            return Ok(s);
        }
        Err("its three-revolute position subproblem is degenerate in all four decompositions (the chain or its reverse, joints 1 and 2 or 1 and 6 searched), as when every axis is parallel")
    }

    /// The search of `chain` (`reversed` if it is the solver's reverse, `M^-1` its `M`'s
    /// inverse) with `p` at `t` along axis 6 from the point nearest axis 5 (from `o6` when
    /// the two axes are parallel), its inner problem solved by `mode`.
    fn of(chain: Chain, reversed: bool, m_inv: Pose, ends: bool, t: f64, mode: Mode) -> Search {
        let i = if ends { 1 } else { 2 };
        let ih = [chain.h[i], chain.h[i + 1], chain.h[i + 2], chain.h[i + 3]];
        let [o3, o4, o5, o6] = [chain.o[i], chain.o[i + 1], chain.o[i + 2], chain.o[i + 3]];
        let h = &ih;
        let p = if h[2].cross(&h[3]).norm() > 1e-6 {
            closest_points(&o5, &h[2], &o6, &h[3]).1
        } else {
            o6
        } + h[3] * t;
        let (o3, o4) = if mode == Mode::Meet {
            let m = chain.meeting_point(i, i + 1);
            (m, m)
        } else {
            (o3, o4)
        };
        // E5 p - o4 = (o5 - o4) + R5 (p - o5).
        let w = p - o5;
        let along = h[2] * h[2].dot(&w);
        let (x0, x1, x2) = (o5 - o4 + along, w - along, h[2].cross(&w));
        // Meet: |x|^2 = |x0|^2 + |x1|^2 + 2 cos q5 x0.x1 + 2 sin q5 x0.x2 (x1, x2 orthogonal,
        // of one length). Parallel: h3 . x = h3 . x0 + cos q5 h3.x1 + sin q5 h3.x2.
        let (k0, q5_eq) = match mode {
            Mode::Meet => (
                x0.norm_squared() + x1.norm_squared(),
                Harmonic::new(2.0 * x0.dot(&x1), 2.0 * x0.dot(&x2)),
            ),
            _ => (h[0].dot(&x0), Harmonic::new(h[0].dot(&x1), h[0].dot(&x2))),
        };
        let mut s = Search {
            x0,
            x1,
            x2,
            o3,
            g: o4 - o3,
            mode,
            k0,
            q5_eq,
            p,
            table: Box::new([Inner::default(); SEARCH_INNER_SAMPLES]),
            m_inv,
            reversed,
            ends,
            ih,
            chain,
        };
        for k in 0..SEARCH_INNER_SAMPLES {
            let (sn, cs) = grid_angle(k, SEARCH_INNER_SAMPLES).sin_cos();
            s.table[k] = s.inner(sn, cs);
        }
        s
    }

    /// The mean of `|D|` over the samples, over `scale^3` (dimensionless).
    fn conditioning(&self, scale: f64) -> f64 {
        let sum: f64 = self
            .table
            .iter()
            .map(|i| (i.a1 * i.b2 - i.a2 * i.b1).abs())
            .sum();
        sum / SEARCH_INNER_SAMPLES as f64 / (scale * scale * scale)
    }

    /// `x = E5 p - o4` at `(sin q5, cos q5)`.
    #[inline(always)]
    fn x(&self, s: f64, c: f64) -> Vector3<f64> {
        self.x0 + self.x1 * c + self.x2 * s
    }

    /// The coefficients at `(sin q5, cos q5)` ([`Inner`]): with `k = h4`,
    /// `g . R4 x = (g.k)(k.x) + cos q4 (g.x - (g.k)(k.x)) + sin q4 g.(k x x)`, for `g` twice
    /// `o4 - o3` (the distance) and for `h3` (the height).
    #[inline(always)]
    fn inner(&self, s: f64, c: f64) -> Inner {
        let (h, k) = (&self.ih[0], &self.ih[1]);
        let x = self.x(s, c);
        let kx = k.dot(&x);
        let kxx = k.cross(&x);
        let (gk, hk) = (self.g.dot(k), h.dot(k));
        Inner {
            a1: 2.0 * (self.g.dot(&x) - gk * kx),
            b1: 2.0 * self.g.dot(&kxx),
            g1: -self.g.norm_squared() - x.norm_squared() - 2.0 * gk * kx,
            a2: h.dot(&x) - hk * kx,
            b2: h.dot(&kxx),
            g2: -h.dot(&self.g) - hk * kx,
        }
    }

    /// The solver's joints from the searched chain's.
    fn to_solver(&self, q: [f64; 6]) -> [f64; 6] {
        if self.reversed {
            std::array::from_fn(|k| q[5 - k])
        } else {
            q
        }
    }
}

/// `(D, Dc, Ds)` of Cramer's rule for the equations at `i` with right sides `(r2, d)`.
#[inline(always)]
fn cramer(i: &Inner, r2: f64, d: f64) -> (f64, f64, f64) {
    let (e1, e2) = (r2 + i.g1, d + i.g2);
    (
        i.a1 * i.b2 - i.a2 * i.b1,
        e1 * i.b2 - e2 * i.b1,
        i.a1 * e2 - i.a2 * e1,
    )
}

/// The condition `F = Dc^2 + Ds^2 - D^2`, zero where `(cos q4, sin q4)` is a unit vector:
/// its sign, for the samples.
#[inline(always)]
fn condition_sign(i: &Inner, r2: f64, d: f64) -> f64 {
    let (dd, dc, ds) = cramer(i, r2, d);
    dc * dc + ds * ds - dd * dd
}

/// [`condition_sign`] as `|(Dc, Ds)| - |D|`: the same sign, closer to linear near a root,
/// for the refinement.
#[inline(always)]
fn condition(i: &Inner, r2: f64, d: f64) -> f64 {
    let (dd, dc, ds) = cramer(i, r2, d);
    (dc * dc + ds * ds).sqrt() - dd.abs()
}

/// The reverse of `chain`: `T^-1 = M^-1 E6(-q6) ... E1(-q1) M M^-1`, whose joint `k` turns
/// about the solver's axis `5 - k` seen from the body at zero, reversed (`-R_M^T h`, through
/// `M^-1 o`), by the solver's `q[5 - k]`, with `M^-1` as its `M`.
fn reverse(c: &Chain) -> Chain {
    let mi = c.m.inverse();
    let h = std::array::from_fn(|k| -(mi.rotation * c.h[5 - k]));
    let o = std::array::from_fn(|k| mi.transform_point(&c.o[5 - k].into()).coords);
    let mut frames = c.frames;
    frames.reverse();
    let mut q_index = c.q_index;
    q_index.reverse();
    Chain::from_lines(c.body, frames, q_index, h, o, mi)
}

impl Search {
    /// Every solution the search finds for `target` (see the module's documentation) on the
    /// solver's `chain` of size `scale`, polished to the rotation `r_g = R_d R_M^T` and the
    /// position `p_d` of the target: written into `found` (joints wrapped into `(-pi, pi]`)
    /// with their position and orientation errors in `errs`, in `(q1, q2, ...)` order; returns
    /// how many.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn find(
        &self,
        chain: &Chain,
        scale: f64,
        target: &Pose,
        r_g: &Matrix3<f64>,
        p_d: &Vector3<f64>,
        found: &mut [[f64; 6]; MAX_SOLUTIONS],
        errs: &mut [(f64, f64); MAX_SOLUTIONS],
    ) -> usize {
        let search = self;
        let sc = &search.chain;
        // The target of the searched chain, T_d M^-1 (or T_d^-1 M for the reverse).
        let g = if search.reversed {
            target.inverse() * search.m_inv
        } else {
            target * search.m_inv
        };
        let n = SEARCH_GRID;
        let mut cells = vec![Cell::default(); n * n];
        let grid: [Angle; SEARCH_GRID] = std::array::from_fn(|k| Angle::of(grid_angle(k, n)));
        let (p, h6) = (search.p, search.ih[3]);
        // The point and axis the inner problem must reach, for each value of the second
        // searched joint b: `G p` and `G h6` (joints 1, 2), or `G E6(b)^-1 p` and
        // `G R6(b)^T h6` (joints 1, 6); seen from `E1(a)` (and `E2(b)`) in the loop.
        let (o6, k6) = (sc.o[5], sc.h[5]);
        let reach: [(Vector3<f64>, Vector3<f64>); SEARCH_GRID] = std::array::from_fn(|j| {
            if search.ends {
                let b = grid[j];
                let q = o6 + rotate(&k6, -b.s, b.c, &(p - o6));
                (
                    g.transform_point(&q.into()).coords,
                    g.rotation * rotate(&k6, -b.s, b.c, &h6),
                )
            } else {
                (g.transform_point(&p.into()).coords, g.rotation * h6)
            }
        });
        for (i, a1) in grid.iter().enumerate() {
            let e1 = sc.first(*a1);
            for (j, a2) in grid.iter().enumerate() {
                let pre = if search.ends {
                    e1
                } else {
                    sc.push(&e1, 1, *a2)
                };
                let (c, u) = &reach[j];
                let cp = pre.r.tr_mul(&(c - pre.p));
                let up = pre.r.tr_mul(u);
                cells[i * n + j] = search.cell(scale, &cp, &up);
            }
        }
        // The local minima: the SEARCH_MAX_POLISH lowest, in a fixed array (the worst one
        // replaced when it is full), then lowest residual first.
        let mut cands = [(f64::INFINITY, [0.0; 6]); SEARCH_MAX_POLISH];
        let mut nc = 0;
        for i in 0..n {
            for j in 0..n {
                let cell = &cells[i * n + j];
                for r in &cell.roots[..cell.n as usize] {
                    if r.e < SEARCH_MAX_RESIDUAL && is_local_min(&cells, i, j, r) {
                        let (a, b, [q3, q4, q5]) = (grid[i].q, grid[j].q, r.q);
                        // The joint left (6, or 5 with `ends`) is found by `complete`.
                        let q = if search.ends {
                            [a, q3, q4, q5, 0.0, b]
                        } else {
                            [a, b, q3, q4, q5, 0.0]
                        };
                        if nc < SEARCH_MAX_POLISH {
                            cands[nc] = (r.e, q);
                            nc += 1;
                        } else if let Some(worst) =
                            cands.iter_mut().max_by(|a, b| a.0.total_cmp(&b.0))
                        {
                            if r.e < worst.0 {
                                *worst = (r.e, q);
                            }
                        }
                    }
                }
            }
        }
        let cands = &mut cands[..nc];
        cands.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut nf = 0;
        for (_, q) in cands.iter() {
            if nf >= MAX_SOLUTIONS {
                break;
            }
            let mut q = search.to_solver(complete(search, q, &g));
            let (pe, oe) = chain.polish(&mut q, r_g, p_d, scale);
            if !(pe <= POLISHED_TOLERANCE && oe <= POLISHED_TOLERANCE) {
                continue;
            }
            let q = q.map(wrap_to_pi);
            let same = |f: &[f64; 6]| (0..6).all(|k| angdiff(f[k], q[k]).abs() <= SAME_TOL);
            if found[..nf].iter().any(same) {
                continue;
            }
            found[nf] = q;
            errs[nf] = (pe, oe);
            nf += 1;
        }
        // In lexicographic order of the wrapped joints (the names' ranks).
        let mut order: [usize; MAX_SOLUTIONS] = std::array::from_fn(|k| k);
        order[..nf].sort_unstable_by(|&a, &b| {
            let (x, y) = (&found[a], &found[b]);
            (0..6)
                .map(|k| x[k].total_cmp(&y[k]))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let (f0, e0) = (*found, *errs);
        for (rank, &k) in order[..nf].iter().enumerate() {
            found[rank] = f0[k];
            errs[rank] = e0[k];
        }
        nf
    }

    /// The roots of the inner problem at one grid point, `c'` and `u'` the target point and
    /// axis seen from `E1 E2`.
    #[inline(always)]
    fn cell(&self, scale: f64, cp: &Vector3<f64>, up: &Vector3<f64>) -> Cell {
        let s = self;
        let t = cp - s.o3;
        let (r2, d) = (t.norm_squared(), s.ih[0].dot(&t));
        let mut cell = Cell::default();
        if s.mode != Mode::General {
            s.cell_special(scale, r2, d, &t, up, &mut cell);
            return cell;
        }
        let m = SEARCH_INNER_SAMPLES;
        let mut f0 = condition_sign(&s.table[0], r2, d);
        let first = f0;
        for k in 0..m {
            let next = (k + 1) % m;
            let f1 = if next > 0 {
                condition_sign(&s.table[next], r2, d)
            } else {
                first
            };
            if (f0 <= 0.0) != (f1 <= 0.0) && f0.is_finite() && f1.is_finite() {
                let (a, b) = (grid_angle(k, m), grid_angle(k, m) + TAU / m as f64);
                let fa = condition(&s.table[k], r2, d);
                let fb = condition(&s.table[next], r2, d);
                let q5 = refine(s, r2, d, a, b, fa, fb);
                if let Some(root) = s.root(q5, r2, d, &t, up) {
                    cell.push(root);
                }
            }
            f0 = f1;
        }
        cell
    }

    /// The roots at one grid point for axes 3 and 4 meeting or parallel ([`Mode::Meet`],
    /// [`Mode::Parallel`]): `q5` from its own equation, `q4` from the other, each by
    /// `a cos + b sin = e`.
    #[inline(always)]
    fn cell_special(
        &self,
        scale: f64,
        r2: f64,
        d: f64,
        t: &Vector3<f64>,
        up: &Vector3<f64>,
        cell: &mut Cell,
    ) {
        let s = self;
        let meet = s.mode == Mode::Meet;
        let e5 = if meet { r2 } else { d - s.ih[0].dot(&s.g) };
        let amp5 = if meet { scale * scale } else { scale } * GEOM_TOL;
        let (q5s, n5) = s.q5_eq.roots(e5 - s.k0, amp5, 1e-12).isolated();
        for a5 in &q5s[..n5] {
            let i = s.inner(a5.s, a5.c);
            let (a, b, e) = if meet {
                (i.a2, i.b2, d + i.g2)
            } else {
                (i.a1, i.b1, r2 + i.g1)
            };
            let amp4 = if meet { scale } else { scale * scale } * GEOM_TOL;
            let (q4s, n4) = Harmonic::new(a, b).roots(e, amp4, 1e-12).isolated();
            for a4 in &q4s[..n4] {
                if let Some(root) = s.finish_root(*a4, *a5, t, up) {
                    cell.push(root);
                }
            }
        }
    }

    /// `q4` from a root `q5` of `F` (Cramer's rule), then [`finish_root`](Self::finish_root).
    #[inline(always)]
    fn root(&self, q5: f64, r2: f64, d: f64, t: &Vector3<f64>, up: &Vector3<f64>) -> Option<Root> {
        let s = self;
        let a5 = Angle::of(q5);
        let (dd, dc, ds) = cramer(&s.inner(a5.s, a5.c), r2, d);
        if dd == 0.0 || !dd.is_finite() {
            return None;
        }
        let a4 = Angle::from_sc(ds / dd, dc / dd);
        s.finish_root(a4, a5, t, up)
    }

    /// `q3` from `q4` and `q5` (subproblem 1 about axis 3 turning `v - o3` onto
    /// `t = c' - o3`), and the residual `|R3 R4 R5 h6 - u'|`.
    #[inline(always)]
    fn finish_root(
        &self,
        a4: Angle,
        a5: Angle,
        t: &Vector3<f64>,
        up: &Vector3<f64>,
    ) -> Option<Root> {
        let s = self;
        let h = &s.ih;
        let v = s.g + rotate(&h[1], a4.s, a4.c, &s.x(a5.s, a5.c));
        let a3 = sp1(&h[0], &v, t);
        let y = rotate(&h[2], a5.s, a5.c, &h[3]);
        let y = rotate(&h[1], a4.s, a4.c, &y);
        let y = rotate(&h[0], a3.s, a3.c, &y);
        let e = (y - up).norm();
        e.is_finite().then_some(Root {
            q: [a3.q, a4.q, a5.q],
            e,
        })
    }
}

/// The searched chain's six joints from a candidate with the joint that fixes `p` left out
/// (joint 6, or 5 with `ends`; its entry in `q` is ignored): that joint `j` by subproblem 1,
/// turning a vector `m` perpendicular to its axis onto
/// `(R1 ... R(j-1))^T R_g (R(j+1) ... R6)^T m`, `R_g` the rotation of `g` (what
/// `R1 ... R6` must be).
fn complete(s: &Search, q: &[f64; 6], g: &Pose) -> [f64; 6] {
    let h = &s.chain.h;
    let j = if s.ends { 4 } else { 5 };
    let m = h[j].cross(&if h[j].x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    });
    let back = |y: Vector3<f64>, k: usize| {
        let (sn, cs) = q[k].sin_cos();
        rotate(&h[k], -sn, cs, &y)
    };
    let y = (j + 1..6).fold(m, back);
    let y = (0..j).fold(g.rotation * y, back);
    let mut out = *q;
    out[j] = sp1(&h[j], &m, &y).q;
    out
}

/// A root of `F` in `[a, b]` (`fa`, `fb` of opposite signs): the Illinois variant of regula
/// falsi, at most [`SEARCH_INNER_STEPS`] steps, stopping at a bracket of `1e-8` rad.
fn refine(s: &Search, r2: f64, d: f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    let mut side = 0;
    for _ in 0..SEARCH_INNER_STEPS {
        if (b - a).abs() < 1e-8 {
            break;
        }
        let x = (a * fb - b * fa) / (fb - fa);
        let x = if x.is_finite() && x > a && x < b {
            x
        } else {
            0.5 * (a + b)
        };
        let (sn, cs) = x.sin_cos();
        let fx = condition(&s.inner(sn, cs), r2, d);
        if !fx.is_finite() {
            break;
        }
        if (fx <= 0.0) == (fb <= 0.0) {
            (b, fb) = (x, fx);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (x, fx);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() {
        a
    } else {
        b
    }
}

/// Whether root `r` at grid point `(i, j)` has a residual no higher than its branch's at each
/// of the 8 neighbours (the torus wraps; a neighbour without the branch does not count).
fn is_local_min(cells: &[Cell], i: usize, j: usize, r: &Root) -> bool {
    let n = SEARCH_GRID;
    for di in [n - 1, 0, 1] {
        for dj in [n - 1, 0, 1] {
            if di == 0 && dj == 0 {
                continue;
            }
            let nb = &cells[((i + di) % n) * n + (j + dj) % n];
            let near = nb.roots[..nb.n as usize]
                .iter()
                .map(|b| {
                    let d = (0..3)
                        .map(|k| angdiff(b.q[k], r.q[k]).abs())
                        .fold(0.0, f64::max);
                    (d, b.e)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((d, e)) = near {
                if d <= SEARCH_MATCH && e < r.e {
                    return false;
                }
            }
        }
    }
    true
}
