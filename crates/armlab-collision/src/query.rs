//! The queries: the fast boolean check, MATLAB's `checkCollision`, and distances.
//!
//! Every query first runs forward kinematics and places the bounding spheres (frame `f`'s
//! sphere centre `T_f c_f`, each geometry's `T_f c_g`); parry's isometries are formed only for
//! the geometries whose spheres meet something.
//!
//! **The conservative fast path.** Two shapes can only touch when their bounding spheres do
//! (each sphere contains its shape), so a pair whose centres are farther apart than the sum
//! of the radii (plus the margin) is separated without any exact test. Spheres are tested per
//! frame (one sphere holding all its shapes), then per shape; parry's exact convex test runs
//! only on the shapes whose spheres overlap. A sphere may overlap when the shapes do not: that
//! costs an exact test, never a wrong answer.

use crate::data::{GeometryData, PairDistance, Target};
use crate::error::{CollisionError, Result};
use crate::model::GeometryModel;
use crate::world::World;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::details::closest_points_support_map_support_map_with_params;
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{Shape, SupportMap};

/// Options of [`GeometryModel::collides`] and [`GeometryModel::check_collision`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CollisionOptions {
    /// `IgnoreSelfCollision`: check only against the world (default `false`).
    pub ignore_self: bool,
    /// `Exhaustive`: check every pair (default `false`: stop at the first collision; the
    /// pairs after it stay unchecked, infinity in `sep_dist`, and a boolean not yet reached
    /// stays `false`).
    pub exhaustive: bool,
    /// A security margin (m, `>= 0`, default 0): pairs closer than this count as colliding
    /// ([`GeometryModel::collides`] only; [`GeometryModel::check_collision`] has MATLAB's zero).
    pub margin: f64,
}

/// What a check found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CollisionStatus {
    /// A pair of robot frames collides.
    pub self_colliding: bool,
    /// A robot frame collides with a world object.
    pub world_colliding: bool,
    /// The first colliding pair found: a frame and the other side.
    pub first: Option<(usize, Target)>,
}

impl CollisionStatus {
    /// Whether anything collides.
    pub fn any(&self) -> bool {
        self.self_colliding || self.world_colliding
    }
}

/// One side pair's answer: the distance and closest points, or the two shapes that collide.
type Side = std::result::Result<(f64, Point3<f64>, Point3<f64>), (usize, Target)>;

/// A narrow-phase answer for one pair of shapes.
enum Near {
    Hit,
    /// Distance and the two closest points (base frame).
    Apart(f64, Point3<f64>, Point3<f64>),
    /// Farther than the bound asked for.
    Beyond,
}

/// The duality gap of a GJK answer: `|p - q|` minus the lower bound `n . (s_B(-n) - s_A(n))`
/// that the separating direction `n = (q - p) / |q - p|` proves (every point of A lies below
/// `n . s_A(n)`, every point of B above `n . s_B(-n)`).
fn gap(
    ia: &Isometry3<f64>,
    sa: &dyn SupportMap,
    ib: &Isometry3<f64>,
    sb: &dyn SupportMap,
    p: &Point3<f64>,
    q: &Point3<f64>,
) -> f64 {
    let d = (q - p).norm();
    if d == 0.0 {
        return 0.0;
    }
    let n = (q - p) / d;
    let pa = sa.support_point(ia, &n);
    let pb = sb.support_point(ib, &-n);
    d - n.dot(&(pb - pa))
}

/// The largest duality gap [`polish`] leaves: `1e-9` m (parry's GJK can stop micrometres short
/// on thin mesh hulls).
const GAP_TOL: f64 = 1e-9;

/// Tightens a GJK distance whose duality gap exceeds [`GAP_TOL`]: restarts GJK from the found
/// direction (at most 4 times), keeping the best answer.
fn polish(
    ia: &Isometry3<f64>,
    sa: &dyn Shape,
    ib: &Isometry3<f64>,
    sb: &dyn Shape,
    p: Point3<f64>,
    q: Point3<f64>,
) -> (f64, Point3<f64>, Point3<f64>) {
    let mut best = ((q - p).norm(), p, q);
    let (Some(ma), Some(mb)) = (sa.as_support_map(), sb.as_support_map()) else {
        return best;
    };
    let pos12 = ia.inv_mul(ib);
    let mut simplex = VoronoiSimplex::new();
    for _ in 0..4 {
        if gap(ia, ma, ib, mb, &best.1, &best.2) <= GAP_TOL {
            break;
        }
        let dir = ia.inverse_transform_vector(&(best.2 - best.1));
        match closest_points_support_map_support_map_with_params(
            &pos12,
            ma,
            mb,
            f64::INFINITY,
            &mut simplex,
            Some(dir),
        ) {
            GJKResult::ClosestPoints(p1, p2, _) => {
                let (p, q) = (ia * p1, ia * p2);
                let d = (q - p).norm();
                if d < best.0 {
                    best = (d, p, q);
                } else {
                    break;
                }
            }
            _ => break,
        }
    }
    best
}

impl GeometryModel {
    /// Runs FK at `q` and places the frames' and shapes' bounding spheres. Every query does
    /// this first; it is public for callers that inspect [`GeometryData::frame_pose`].
    pub fn update(&self, gd: &mut GeometryData, q: &[f64]) -> Result<()> {
        self.check_q(q)?;
        if gd.iso.len() != self.geoms.len() || gd.frames.len() != self.nframes {
            return Err(CollisionError::Mismatch(
                "this GeometryData was made for another GeometryModel (or before geometry was added): make it again with GeometryModel::data".into(),
            ));
        }
        let kin = self.model.forward_kinematics(&mut gd.ws, q)?;
        gd.frames.copy_from_slice(kin.poses());
        gd.gen += 1;
        for (f, r) in self.frame_geoms.iter().enumerate() {
            if r.is_empty() {
                continue;
            }
            let t = &gd.frames[f];
            gd.fcenter[f] = (t * Point3::from(self.frame_center[f])).coords;
            for g in r.clone() {
                gd.gcenter[g] = (t * Point3::from(self.geoms[g].center)).coords;
            }
        }
        Ok(())
    }

    #[inline]
    fn iso(&self, gd: &mut GeometryData, g: usize) -> Isometry3<f64> {
        if gd.stamp[g] != gd.gen {
            let geom = &self.geoms[g];
            gd.iso[g] = crate::shape::to_iso(&(gd.frames[geom.frame] * geom.placement));
            gd.stamp[g] = gd.gen;
        }
        gd.iso[g]
    }

    fn unsupported(
        &self,
        a: usize,
        b: Target,
        world: &World,
        query: &'static str,
    ) -> CollisionError {
        CollisionError::Unsupported {
            query,
            a: self.geoms[a].name.clone(),
            b: match b {
                Target::Frame(g) => self.geoms[g].name.clone(),
                Target::World(k) => world.name(k).to_string(),
            },
        }
    }

    /// The exact test of shape `g` against shape `h` (a geometry index) or world object `k`:
    /// touching or closer than `margin` counts.
    fn exact_hit(
        &self,
        gd: &mut GeometryData,
        g: usize,
        other: Target,
        world: &World,
        margin: f64,
    ) -> Result<bool> {
        let ia = self.iso(gd, g);
        let sa = &*self.geoms[g].c.shape;
        let (ib, sb) = match other {
            Target::Frame(h) => (self.iso(gd, h), &*self.geoms[h].c.shape),
            Target::World(k) => (world.objs[k].iso, &*world.objs[k].c.shape),
        };
        let r = if margin > 0.0 {
            query::closest_points(&ia, sa, &ib, sb, margin)
                .map(|c| !matches!(c, ClosestPoints::Disjoint))
        } else {
            query::intersection_test(&ia, sa, &ib, sb)
        };
        r.map_err(|_| self.unsupported(g, other, world, "intersection"))
    }

    /// Closest points of shape `g` and `other`, or [`Near::Beyond`] past `bound`.
    fn exact_near(
        &self,
        gd: &mut GeometryData,
        g: usize,
        other: Target,
        world: &World,
        bound: f64,
    ) -> Result<Near> {
        let ia = self.iso(gd, g);
        let sa = &*self.geoms[g].c.shape;
        let (ib, sb) = match other {
            Target::Frame(h) => (self.iso(gd, h), &*self.geoms[h].c.shape),
            Target::World(k) => (world.objs[k].iso, &*world.objs[k].c.shape),
        };
        match query::closest_points(&ia, sa, &ib, sb, bound)
            .map_err(|_| self.unsupported(g, other, world, "closest-points"))?
        {
            ClosestPoints::Intersecting => Ok(Near::Hit),
            ClosestPoints::WithinMargin(p, q) => {
                let (d, p, q) = polish(&ia, sa, &ib, sb, p, q);
                Ok(Near::Apart(d, p, q))
            }
            ClosestPoints::Disjoint => Ok(Near::Beyond),
        }
    }

    /// The signed distance and points of two overlapping shapes (parry's contact: minus the
    /// penetration depth).
    fn penetration(
        &self,
        gd: &mut GeometryData,
        g: usize,
        other: Target,
        world: &World,
    ) -> Result<(f64, Point3<f64>, Point3<f64>)> {
        let ia = self.iso(gd, g);
        let sa = &*self.geoms[g].c.shape;
        let (ib, sb) = match other {
            Target::Frame(h) => (self.iso(gd, h), &*self.geoms[h].c.shape),
            Target::World(k) => (world.objs[k].iso, &*world.objs[k].c.shape),
        };
        let c = query::contact(&ia, sa, &ib, sb, 0.0)
            .map_err(|_| self.unsupported(g, other, world, "contact"))?;
        Ok(match c {
            Some(c) => (c.dist.min(0.0), c.point1, c.point2),
            // Touching within rounding: distance 0 at the shapes' sphere centres' midpoint.
            None => {
                let p = Point3::from(gd.gcenter[g]);
                (0.0, p, p)
            }
        })
    }

    /// Whether frame `f` touches world object `k` (spheres first, then exact).
    fn frame_hits_world(
        &self,
        gd: &mut GeometryData,
        f: usize,
        k: usize,
        world: &World,
        m: f64,
    ) -> Result<bool> {
        let o = &world.objs[k];
        for g in self.frame_geoms[f].clone() {
            let r = self.geoms[g].c.radius + o.radius + m;
            if (gd.gcenter[g] - o.center).norm_squared() > r * r {
                continue;
            }
            if self.exact_hit(gd, g, Target::World(k), world, m)? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Whether frames `a` and `b` touch (spheres first, then exact).
    fn frames_hit(&self, gd: &mut GeometryData, a: usize, b: usize, m: f64) -> Result<bool> {
        let r = self.frame_radius[a] + self.frame_radius[b] + m;
        if (gd.fcenter[a] - gd.fcenter[b]).norm_squared() > r * r {
            return Ok(false);
        }
        let empty = World::empty();
        for g in self.frame_geoms[a].clone() {
            // Shape g against frame b's sphere first.
            let rb = self.geoms[g].c.radius + self.frame_radius[b] + m;
            if (gd.gcenter[g] - gd.fcenter[b]).norm_squared() > rb * rb {
                continue;
            }
            for h in self.frame_geoms[b].clone() {
                let r = self.geoms[g].c.radius + self.geoms[h].c.radius + m;
                if (gd.gcenter[g] - gd.gcenter[h]).norm_squared() > r * r {
                    continue;
                }
                if self.exact_hit(gd, g, Target::Frame(h), &empty, m)? {
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }

    /// The fast boolean check at `q` against `world` (the call a planner makes): self pairs
    /// first (in pair order), then each frame against the world objects the broad phase finds
    /// near it. Stops at the first collision unless `opts.exhaustive`, in which case both
    /// booleans are decided (each still stops at its first collision). Uses the per-frame
    /// margins of a motion check when one is running. No distances are computed.
    pub fn collides(
        &self,
        gd: &mut GeometryData,
        q: &[f64],
        world: &World,
        opts: &CollisionOptions,
    ) -> Result<CollisionStatus> {
        if !(opts.margin.is_finite() && opts.margin >= 0.0) {
            return Err(CollisionError::BadArgument {
                what: "margin",
                value: opts.margin,
                reason: "must be finite and non-negative",
            });
        }
        self.update(gd, q)?;
        self.collides_placed(gd, world, opts, false)
    }

    /// [`collides`](Self::collides) on the poses `update` placed; `motion` adds the per-frame
    /// margins of `gd.margin`.
    pub(crate) fn collides_placed(
        &self,
        gd: &mut GeometryData,
        world: &World,
        opts: &CollisionOptions,
        motion: bool,
    ) -> Result<CollisionStatus> {
        let mut st = CollisionStatus::default();
        let mf = |gd: &GeometryData, f: usize| if motion { gd.margin[f] } else { 0.0 };
        if !opts.ignore_self {
            for &(a, b) in &self.self_pairs {
                let (a, b) = (a as usize, b as usize);
                let m = opts.margin + mf(gd, a) + mf(gd, b);
                if self.frames_hit(gd, a, b, m)? {
                    st.self_colliding = true;
                    st.first.get_or_insert((a, Target::Frame(b)));
                    if !opts.exhaustive {
                        return Ok(st);
                    }
                    break;
                }
            }
        }
        if world.is_empty() {
            return Ok(st);
        }
        for f in 0..self.nframes {
            if self.frame_geoms[f].is_empty() {
                continue;
            }
            let m = opts.margin + 2.0 * mf(gd, f);
            let c = gd.fcenter[f];
            let mut err = None;
            let mut hit = None;
            world.query_sphere(&c, self.frame_radius[f] + m, |k| {
                let o = &world.objs[k];
                let r = self.frame_radius[f] + o.radius + m;
                if (c - o.center).norm_squared() > r * r {
                    return false;
                }
                match self.frame_hits_world(gd, f, k, world, m) {
                    Ok(true) => {
                        hit = Some(k);
                        true
                    }
                    Ok(false) => false,
                    Err(e) => {
                        err = Some(e);
                        true
                    }
                }
            });
            if let Some(e) = err {
                return Err(e);
            }
            if let Some(k) = hit {
                st.world_colliding = true;
                st.first.get_or_insert((f, Target::World(k)));
                return Ok(st);
            }
        }
        Ok(st)
    }

    /// The smallest distance between frame `a`'s geometry and `other` (a frame or a world
    /// object): `Err(())`-free; `None` when they collide (with the colliding shapes), else the
    /// distance and points.
    fn side_distance(
        &self,
        gd: &mut GeometryData,
        a: usize,
        other: Target,
        world: &World,
    ) -> Result<Side> {
        let mut best = (f64::INFINITY, Point3::origin(), Point3::origin());
        let (range, frame_b) = match other {
            Target::Frame(b) => (self.frame_geoms[b].clone(), true),
            Target::World(k) => (k..k + 1, false),
        };
        for g in self.frame_geoms[a].clone() {
            for h in range.clone() {
                let (hc, hr, t) = if frame_b {
                    (gd.gcenter[h], self.geoms[h].c.radius, Target::Frame(h))
                } else {
                    (world.objs[h].center, world.objs[h].radius, Target::World(h))
                };
                // The spheres bound the distance from below: skip pairs that cannot beat it.
                let lower = (gd.gcenter[g] - hc).norm() - self.geoms[g].c.radius - hr;
                if lower >= best.0 {
                    continue;
                }
                match self.exact_near(gd, g, t, world, best.0)? {
                    Near::Hit => return Ok(Err((g, t))),
                    Near::Apart(d, p, q) if d < best.0 => best = (d, p, q),
                    _ => {}
                }
            }
        }
        Ok(Ok(best))
    }

    /// MATLAB's `checkCollision(robot, q, world, IgnoreSelfCollision, Exhaustive)`: the
    /// booleans, and in `gd` the `sep_dist` and witness matrices of side
    /// `bodies + world + 1` (bodies, world objects, base last; see [`GeometryData::sep_dist`]).
    /// Every checked pair gets its exact distance (NaN if colliding); skipped pairs stay
    /// infinite. Pairs are checked self first (frame pairs in order), then each frame
    /// (bodies, then the base) against each world object; with `exhaustive` off the check
    /// stops at the first collision and later pairs stay infinite. `opts.margin` is ignored.
    pub fn check_collision(
        &self,
        gd: &mut GeometryData,
        q: &[f64],
        world: &World,
        opts: &CollisionOptions,
    ) -> Result<CollisionStatus> {
        self.update(gd, q)?;
        let nb = self.nframes - 1;
        let n = nb + world.len() + 1;
        gd.n = n;
        gd.sep.clear();
        gd.sep.resize(n * n, f64::INFINITY);
        gd.wit.clear();
        gd.wit.resize(n * n, [Vector3::repeat(f64::INFINITY); 2]);
        let row = |f: usize| if f == 0 { n - 1 } else { f - 1 };
        let nan = [Vector3::repeat(f64::NAN); 2];
        let mut st = CollisionStatus::default();
        let set = |gd: &mut GeometryData, i: usize, j: usize, r: &Side| match r {
            Ok((d, p, q)) => {
                gd.sep[i * n + j] = *d;
                gd.sep[j * n + i] = *d;
                gd.wit[i * n + j] = [p.coords, q.coords];
                gd.wit[j * n + i] = [q.coords, p.coords];
            }
            Err(_) => {
                gd.sep[i * n + j] = f64::NAN;
                gd.sep[j * n + i] = f64::NAN;
                gd.wit[i * n + j] = nan;
                gd.wit[j * n + i] = nan;
            }
        };
        if !opts.ignore_self {
            for &(a, b) in &self.self_pairs {
                let (a, b) = (a as usize, b as usize);
                let r = self.side_distance(gd, a, Target::Frame(b), world)?;
                set(gd, row(a), row(b), &r);
                if r.is_err() {
                    st.self_colliding = true;
                    st.first.get_or_insert((a, Target::Frame(b)));
                    if !opts.exhaustive {
                        return Ok(st);
                    }
                }
            }
        }
        for f in (1..self.nframes).chain(std::iter::once(0)) {
            if self.frame_geoms[f].is_empty() {
                continue;
            }
            for k in 0..world.len() {
                let r = self.side_distance(gd, f, Target::World(k), world)?;
                set(gd, row(f), nb + k, &r);
                if r.is_err() {
                    st.world_colliding = true;
                    st.first.get_or_insert((f, Target::World(k)));
                    if !opts.exhaustive {
                        return Ok(st);
                    }
                }
            }
        }
        Ok(st)
    }

    /// The distance of every checked pair at `q`: the self pairs (unless `ignore_self`), then
    /// every frame with geometry against every world object. Overlapping pairs get a negative
    /// distance (minus the penetration depth). The list lives in `gd`
    /// ([`GeometryData::pair_distances`]).
    pub fn distances<'d>(
        &self,
        gd: &'d mut GeometryData,
        q: &[f64],
        world: &World,
        ignore_self: bool,
    ) -> Result<&'d [PairDistance]> {
        self.update(gd, q)?;
        gd.dists.clear();
        let record = |gd: &mut GeometryData, a: usize, b: Target, r: Side| -> Result<()> {
            let (d, p, q) = match r {
                Ok(x) => x,
                Err((g, t)) => self.penetration(gd, g, t, world)?,
            };
            gd.dists.push(PairDistance {
                a,
                b,
                distance: d,
                point_a: p.coords,
                point_b: q.coords,
            });
            Ok(())
        };
        if !ignore_self {
            for &(a, b) in &self.self_pairs {
                let (a, b) = (a as usize, b as usize);
                let r = self.side_distance(gd, a, Target::Frame(b), world)?;
                record(gd, a, Target::Frame(b), r)?;
            }
        }
        for f in 0..self.nframes {
            if self.frame_geoms[f].is_empty() {
                continue;
            }
            for k in 0..world.len() {
                let r = self.side_distance(gd, f, Target::World(k), world)?;
                record(gd, f, Target::World(k), r)?;
            }
        }
        Ok(&gd.dists)
    }

    /// The bounding sphere of frame `f` at the last query (centre in the base frame, radius),
    /// `None` for a frame without geometry.
    pub fn frame_sphere(&self, gd: &GeometryData, f: usize) -> Option<(Vector3<f64>, f64)> {
        (!self.frame_geoms[f].is_empty()).then(|| (gd.fcenter[f], self.frame_radius[f]))
    }

    /// The bounding sphere of frame `f` in its own frame (centre, radius): it holds every
    /// geometry sphere of the frame. `None` for a frame without geometry.
    pub fn frame_sphere_local(&self, f: usize) -> Option<(Vector3<f64>, f64)> {
        (!self.frame_geoms[f].is_empty()).then(|| (self.frame_center[f], self.frame_radius[f]))
    }

    /// The bounding sphere of every geometry of frame `f` in the body frame (centre, radius):
    /// each contains its shape (a mesh's hull: every hull vertex within the radius).
    pub fn geometry_spheres(&self, f: usize) -> impl Iterator<Item = (Vector3<f64>, f64)> + '_ {
        self.geoms[self.frame_geoms[f].clone()]
            .iter()
            .map(|g| (g.center, g.c.radius))
    }

    /// The hull vertices (body frame) of every mesh geometry of frame `f`, each with its
    /// bounding sphere (centre in the body frame, radius), for containment tests.
    pub fn hull_vertices(&self, f: usize) -> Vec<(Vec<Vector3<f64>>, Vector3<f64>, f64)> {
        self.geoms[self.frame_geoms[f].clone()]
            .iter()
            .filter_map(|g| {
                g.c.hull.as_ref().map(|h| {
                    let v = h
                        .iter()
                        .map(|v| (g.origin * Point3::from(*v)).coords)
                        .collect();
                    (v, g.center, g.c.radius)
                })
            })
            .collect()
    }

    /// The local bounding box of each geometry of frame `f` (parry's, in the shape frame);
    /// used by tests to check the spheres contain the shapes.
    #[doc(hidden)]
    pub fn shape_extents(&self, f: usize) -> Vec<f64> {
        self.geoms[self.frame_geoms[f].clone()]
            .iter()
            .map(|g| g.c.shape.compute_local_aabb().half_extents().norm())
            .collect()
    }
}
