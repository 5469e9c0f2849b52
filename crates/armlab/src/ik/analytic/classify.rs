//! Construction: reading the chain and deciding which solved family it belongs to.

use super::angles::*;
use super::chain::{closest_points, line_distance, Chain};
use super::family::{Arrangement, Unsupported};
use super::search::Search;
use super::solver::*;
use super::subproblems::{sp4_coefficients, Angle, Harmonic};
use super::tolerances::*;
use crate::error::{Error, Result};
use crate::ik::IkParams;
use crate::model::{FrameId, Model};
use nalgebra::Vector3;
use std::sync::Arc;

impl AnalyticSolver {
    /// The solver for body `body` of `model` (the end effector).
    ///
    /// ```
    /// use armlab::ik::analytic::AnalyticSolver;
    /// let model = armlab::robots::mover6().unwrap().compile().unwrap();
    /// let solver = AnalyticSolver::new(model.clone(), "link6").unwrap();
    /// let mut ws = model.workspace();
    /// let q = [0.3, -0.2, 0.4, 0.5, 0.6, -0.7];
    /// let target = *model.forward_kinematics(&mut ws, &q).unwrap().pose(model.frame("link6").unwrap());
    /// let sols = solver.solve_all(&mut ws, &target, &model.home_configuration()).unwrap();
    /// assert_eq!(sols.len(), 8); // every branch reaches this pose
    /// assert!(sols.as_slice().iter().all(|s| s.position_error < 1e-12));
    /// ```
    pub fn new(model: impl Into<Arc<Model>>, body: &str) -> Result<Self> {
        let model = model.into();
        let f = model.body_frame(body, "it cannot be an end effector")?;
        Self::for_frame(model, f)
    }

    /// The solver for the body at frame `body`.
    ///
    /// The chain is classified to [`FAMILY_TOL`] (see there); one that is of its family only
    /// to that tolerance is solved through its nominal geometry (the axes snapped to meet,
    /// to be parallel or perpendicular), each solution then polished by Newton's method on
    /// the true chain ([`nominal_deviation`](Self::nominal_deviation)). A chain whose
    /// nominal geometry moves no axis by more than `1e-13` (directions, and points over the
    /// arm's size; the Mover6: about `1e-16`) is solved as it is, without a polish.
    ///
    /// A six-revolute chain of no family is solved by the general search
    /// ([`Arrangement::GeneralSearch`]; why no family applies is
    /// [`closed_form_refusal`](Self::closed_form_refusal)). A chain that is not six revolute
    /// joints on the path (or one the search cannot take either,
    /// [`Unsupported::SearchDegenerate`]) is an error
    /// ([`Error::NoClosedForm`]).
    pub fn for_frame(model: impl Into<Arc<Model>>, body: FrameId) -> Result<Self> {
        let model: Arc<Model> = model.into();
        let truth = Chain::extract(&model, body)?;
        let bname = model.frame_name(body).to_string();
        let names: [String; 6] = std::array::from_fn(|k| truth.joint_name(&model, k).to_string());
        let err = |reason| Error::NoClosedForm {
            body: bname.clone(),
            reason,
        };
        let scale = truth
            .o
            .iter()
            .map(|p| (p - truth.o[0]).norm())
            .chain(std::iter::once(
                (truth.m.translation.vector - truth.o[0]).norm(),
            ))
            .fold(0.0, f64::max)
            .max(1e-3);
        let family = classify(&truth, scale, &names).and_then(|arrangement| {
            let (h, o) = nominal_lines(&truth, arrangement);
            let nominal = truth.with_lines(h, o);
            let deviation = truth.line_deviation(&nominal, scale);
            let (chain, exact) = if deviation <= EXACT_TOL {
                (truth.clone(), None)
            } else {
                (nominal, Some(truth.clone()))
            };
            let no_refusal = None;
            Self::construct(
                model.clone(),
                chain,
                exact,
                arrangement,
                scale,
                deviation,
                &names,
                no_refusal,
            )
        });
        // A chain of no family (or a degenerate member of one) goes to the general search.
        let s = match family {
            Ok(s) => s,
            Err(why) => Self::construct(
                model,
                truth,
                None,
                Arrangement::GeneralSearch,
                scale,
                0.0,
                &names,
                Some(why),
            )
            .map_err(err)?,
        };
        s.self_check()?;
        Ok(s)
    }

    /// The solver's constants from the chain it solves (the true chain, or the nominal one).
    #[allow(clippy::too_many_arguments)]
    fn construct(
        model: Arc<Model>,
        chain: Chain,
        truth: Option<Chain>,
        arrangement: Arrangement,
        scale: f64,
        deviation: f64,
        names: &[String; 6],
        refusal: Option<Unsupported>,
    ) -> std::result::Result<Self, Unsupported> {
        let name = |k: usize| names[k].clone();
        let tol = GEOM_TOL * scale;
        let h = &chain.h;
        let arrangement_err = |why| Unsupported::Arrangement {
            j1: name(0),
            j2: name(1),
            j3: name(2),
            why,
        };
        // The wrist centre (spherical wrists), or where axes 5 and 6 meet (three parallel).
        let w0 = if arrangement == Arrangement::ThreeParallel {
            chain.meeting_point(4, 5)
        } else {
            chain.meeting_point(3, 4)
        };
        let n54 = h[4].cross(&h[3]).normalize();
        let beta = if arrangement == Arrangement::ThreeParallel {
            0.0
        } else {
            h[4].dot(&h[3].cross(&h[5])).atan2(h[3].dot(&h[5]))
        };
        let mut s = AnalyticSolver {
            model: model.clone(),
            params: IkParams::bfgs(),
            arrangement,
            w0,
            w_body: chain.m.inverse_transform_point(&w0.into()).coords,
            rm_t: chain.m.rotation.matrix().transpose(),
            rm_w: chain.m.rotation.matrix().transpose(),
            d1: 0.0,
            s3: 1.0,
            s4: 1.0,
            a_perp: Vector3::zeros(),
            b_perp: Vector3::zeros(),
            ab2: 0.0,
            front: Vector3::zeros(),
            c12: Vector3::zeros(),
            elbow: Harmonic::new(0.0, 0.0),
            hxb: Vector3::zeros(),
            elbow_c0: 0.0,
            sp1_q4: (h[3].cross(&n54), n54 - h[3] * h[3].dot(&n54)),
            sp1_q6: (h[5].cross(&h[4]), h[4] - h[5] * h[5].dot(&h[4])),
            beta: Angle::of(beta),
            flip_shares_check: false,
            beta5: Angle::of(0.0),
            scale,
            lower: [0.0; 6],
            upper: [0.0; 6],
            truth,
            deviation,
            chain,
            search: None,
            refusal,
        };
        for k in 0..6 {
            let i = s.chain.q_index[k];
            s.lower[k] = model.lower[i].clamp(-LIMIT_BOUND, LIMIT_BOUND);
            s.upper[k] = model.upper[i].clamp(-LIMIT_BOUND, LIMIT_BOUND);
        }
        let (h, o) = (&s.chain.h, &s.chain.o);
        match arrangement {
            Arrangement::TwoParallel | Arrangement::ThreeParallel => {
                let three = arrangement == Arrangement::ThreeParallel;
                let h2 = h[1];
                let perp = |v: Vector3<f64>| v - h2 * h2.dot(&v);
                s.s3 = h2.dot(&h[2]).signum();
                s.s4 = h2.dot(&h[3]).signum();
                // The point joints 2 and 3 carry: the wrist centre, or axis 4's origin.
                let carried = if three { o[3] } else { w0 };
                s.a_perp = perp(o[2] - o[1]);
                s.b_perp = perp(carried - o[2]);
                if s.a_perp.norm() < tol {
                    return Err(arrangement_err("axes 2 and 3 coincide"));
                }
                if s.b_perp.norm() < tol {
                    return Err(arrangement_err(if three {
                        "axes 3 and 4 coincide"
                    } else {
                        "the wrist centre lies on axis 3"
                    }));
                }
                s.ab2 = s.a_perp.norm_squared() + s.b_perp.norm_squared();
                s.d1 = h2.dot(&(w0 - o[0]));
                s.hxb = h2.cross(&s.b_perp);
                s.elbow = Harmonic::new(s.a_perp.dot(&s.b_perp), s.a_perp.dot(&s.hxb));
                let mut f = h[0].cross(&h2).normalize();
                if f.dot(&(w0 - o[0])) < 0.0 {
                    f = -f;
                }
                s.front = f;
                if three {
                    // h6 = cos(beta5) h2 + sin(beta5) (h5 x h2).
                    let f5 = h[4].cross(&h2);
                    s.beta5 = Angle::from_sc(f5.dot(&h[5]), h2.dot(&h[5]));
                }
            }
            Arrangement::TwoIntersecting => {
                let c = s.chain.meeting_point(0, 1);
                let (a, b) = (o[2] - c, w0 - o[2]);
                let perp3 = |v: Vector3<f64>| (v - h[2] * h[2].dot(&v)).norm();
                if perp3(a) * perp3(b) < tol * tol {
                    return Err(arrangement_err(
                        "the distance of the wrist centre from where axes 1 and 2 meet does not depend on joint 3",
                    ));
                }
                s.c12 = c;
                s.a_perp = a;
                s.b_perp = b;
                s.ab2 = a.norm_squared() + b.norm_squared();
                let (ca, cb, minus_c0) = sp4_coefficients(&a, &h[2], &b, 0.0);
                s.elbow = Harmonic::new(ca, cb);
                s.elbow_c0 = -minus_c0;
                let mut f = h[0].cross(&h[1]).normalize();
                if f.dot(&(w0 - c)) < 0.0 {
                    f = -f;
                }
                s.front = f;
            }
            Arrangement::GeneralSearch => {
                let search =
                    Search::new(&s.chain, scale).map_err(|why| Unsupported::SearchDegenerate {
                        family: Box::new(s.refusal.clone().unwrap_or(Unsupported::Arrangement {
                            j1: name(0),
                            j2: name(1),
                            j3: name(2),
                            why: "no closed-form family",
                        })),
                        why,
                    })?;
                s.search = Some(Box::new(search));
            }
        }
        if matches!(
            arrangement,
            Arrangement::TwoParallel | Arrangement::TwoIntersecting
        ) {
            s.chain.set_wrist_point(w0, 1e-12 * scale);
            s.fold_wrist();
        }
        Ok(s)
    }

    /// What the solve takes from the chain's wrist basis (none, or one just set or dropped):
    /// `R_M^T` as [`Chain::wrist_rotation`] takes it, and whether the flipped wrist shares
    /// its check ([`Chain::wrist_beta_is_zero`]).
    pub(super) fn fold_wrist(&mut self) {
        self.rm_w = self.chain.wrist_rotation(&self.rm_t);
        self.flip_shares_check =
            self.chain.wrist_beta_is_zero() && self.beta.s == 0.0 && self.beta.c == 1.0;
    }

    /// Construction's guard for the check every solve makes: the chain's own forward
    /// kinematics ([`Chain::fk`], which checks each solution) must reproduce the model's
    /// at a few configurations (other joints of the model at their home values). With a
    /// nominal geometry it is the true chain (the one the polish and the errors use) that is
    /// compared.
    fn self_check(&self) -> Result<()> {
        let model = &*self.model;
        let mut ws = model.workspace();
        let mut q = model.home_configuration();
        let mut miss = 0.0f64;
        for t in [0.0, 0.7, -2.1, 2.9] {
            let mut a = [Angle::of(0.0); 6];
            for k in 0..6 {
                let v = t * (1.0 + 0.37 * k as f64);
                a[k] = Angle::of(v);
                q[self.chain.q_index[k]] = v;
            }
            let (r, p) = self.kinematics().fk(&a);
            let want = *model.forward_kinematics(&mut ws, &q)?.pose(self.chain.body);
            let dr = (r - want.rotation.matrix()).abs().max();
            let dp = (p - want.translation.vector).abs().max() / self.scale;
            miss = miss.max(dr).max(dp);
        }
        if miss > 1e-9 {
            return Err(Error::NoClosedForm {
                body: model.frame_name(self.chain.body).to_string(),
                reason: Unsupported::ChainMismatch { miss },
            });
        }
        Ok(())
    }
}

/// Which family the true chain belongs to, to [`FAMILY_TOL`]: a spherical wrist with one of
/// the two arrangements of the first three axes, or three parallel axes. Refusals carry the
/// measured miss.
fn classify(
    c: &Chain,
    scale: f64,
    names: &[String; 6],
) -> std::result::Result<Arrangement, Unsupported> {
    let name = |k: usize| names[k].clone();
    let (h, o) = (&c.h, &c.o);
    let tol = FAMILY_TOL * scale;
    let parallel = |a: &Vector3<f64>, b: &Vector3<f64>| a.cross(b).norm() < FAMILY_TOL;
    let arrangement_err = |why| Unsupported::Arrangement {
        j1: name(0),
        j2: name(1),
        j3: name(2),
        why,
    };
    let spherical = (|| {
        for (a, b) in [(3, 4), (4, 5)] {
            if parallel(&h[a], &h[b]) {
                return Err(Unsupported::WristAxesParallel {
                    a: name(a),
                    b: name(b),
                });
            }
        }
        let (p4, p5) = closest_points(&o[3], &h[3], &o[4], &h[4]);
        let w0 = (p4 + p5) * 0.5;
        let miss = (p4 - p5).norm().max(line_distance(&w0, &o[5], &h[5]));
        if miss > tol {
            return Err(Unsupported::NotSphericalWrist {
                j4: name(3),
                j5: name(4),
                j6: name(5),
                miss,
            });
        }
        for k in [3, 5] {
            let cos = h[4].dot(&h[k]);
            if cos.abs() > FAMILY_TOL {
                return Err(Unsupported::WristNotOrthogonal {
                    j5: name(4),
                    other: name(k),
                    cos,
                });
            }
        }
        Ok(())
    })();
    if let Err(not_spherical) = spherical {
        if !(parallel(&h[1], &h[2]) && parallel(&h[1], &h[3])) {
            return Err(not_spherical);
        }
        if parallel(&h[0], &h[1]) {
            return Err(arrangement_err(
                "axes 1 to 4 are parallel (axis 4's origin could only move in a plane)",
            ));
        }
        for (a, b) in [(4, 1), (5, 4)] {
            let cos = h[a].dot(&h[b]);
            if cos.abs() > FAMILY_TOL {
                return Err(Unsupported::ThreeParallelNotPerpendicular {
                    a: name(a),
                    b: name(b),
                    cos,
                });
            }
        }
        let (p5, p6) = closest_points(&o[4], &h[4], &o[5], &h[5]);
        let miss = (p5 - p6).norm();
        if miss > tol {
            return Err(Unsupported::ThreeParallelAxesMiss {
                j5: name(4),
                j6: name(5),
                miss,
            });
        }
        return Ok(Arrangement::ThreeParallel);
    }
    if parallel(&h[1], &h[2]) {
        if parallel(&h[0], &h[1]) {
            return Err(arrangement_err(
                "axes 1, 2 and 3 are parallel (the wrist centre could only move in a plane)",
            ));
        }
        Ok(Arrangement::TwoParallel)
    } else if parallel(&h[0], &h[1]) {
        Err(arrangement_err(
            "axes 1 and 2 are parallel and axes 2 and 3 are not (solved: axes 2 and 3 parallel, or axes 1 and 2 intersecting)",
        ))
    } else {
        let (p1, p2) = closest_points(&o[0], &h[0], &o[1], &h[1]);
        if (p1 - p2).norm() > tol {
            return Err(arrangement_err(
                "axes 2 and 3 are not parallel and axes 1 and 2 do not intersect (solved: one or the other)",
            ));
        }
        Ok(Arrangement::TwoIntersecting)
    }
}

/// The nominal geometry of a chain of family `arrangement` (to [`FAMILY_TOL`]): its lines
/// (unit axes `h`, points `o`) snapped to the family's ideal. Spherical wrist: axis 5 made
/// perpendicular to axis 4 (its part along axis 4 removed), then axis 6 perpendicular to
/// the new axis 5, and axes 4 to 6 through the midpoint of the closest points of axes 4
/// and 5; two parallel: `h3 = +-h2`; two intersecting: axes 1 and 2 through the midpoint of
/// their closest points; three parallel: `h3 = +-h2`, `h4 = +-h2`, axis 5 perpendicular to
/// `h2`, axis 6 to the new axis 5, both through the midpoint of the closest points of axes
/// 5 and 6. Each line moves by about its miss.
fn nominal_lines(c: &Chain, arrangement: Arrangement) -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
    let (mut h, mut o) = (c.h, c.o);
    let sign = |a: &Vector3<f64>, b: &Vector3<f64>| a.dot(b).signum();
    let perp_to = |v: Vector3<f64>, k: Vector3<f64>| (v - k * k.dot(&v)).normalize();
    match arrangement {
        Arrangement::ThreeParallel => {
            let b = c.meeting_point(4, 5);
            h[2] = h[1] * sign(&h[1], &h[2]);
            h[3] = h[1] * sign(&h[1], &h[3]);
            h[4] = perp_to(h[4], h[1]);
            h[5] = perp_to(h[5], h[4]);
            o[4] = b;
            o[5] = b;
        }
        _ => {
            let w = c.meeting_point(3, 4);
            h[4] = perp_to(h[4], h[3]);
            h[5] = perp_to(h[5], h[4]);
            o[3] = w;
            o[4] = w;
            o[5] = w;
            if arrangement == Arrangement::TwoParallel {
                h[2] = h[1] * sign(&h[1], &h[2]);
            } else {
                let m = c.meeting_point(0, 1);
                o[0] = m;
                o[1] = m;
            }
        }
    }
    (h, o)
}
