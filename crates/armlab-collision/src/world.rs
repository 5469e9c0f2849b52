//! World objects (shapes with a pose in the robot's base frame) and the world's broad phase.
//!
//! A [`World`] is compiled once from its [`WorldObject`]s: each shape's parry form, its pose,
//! its bounding sphere in the base frame, and a bounding-volume tree over those spheres' boxes.
//! A robot body asks the tree for the objects whose boxes meet the body's bounding sphere
//! ([`World::query_sphere`]), so a robot among many obstacles tests only the nearby ones; the
//! tree holds only boxes and indices, and swapping it for the plain loop over all objects
//! changes no answer (tested).

use crate::error::Result;
use crate::shape::{check_pose, to_iso, CollisionShape, Compiled};
use armlab::spatial::Pose;
use nalgebra::{Isometry3, Vector3};

/// A world object: a shape and its pose (the shape's frame in the robot's base frame, the
/// toolbox's `Pose` of a collision object).
#[derive(Debug, Clone, PartialEq)]
pub struct WorldObject {
    /// The shape.
    pub shape: CollisionShape,
    /// Shape frame to base frame.
    pub pose: Pose,
    /// An optional name (a scene file's object id); [`World::name`] falls back to `world:<i>`.
    pub name: Option<String>,
}

impl WorldObject {
    /// An unnamed object at `pose`.
    pub fn new(shape: CollisionShape, pose: Pose) -> Self {
        WorldObject {
            shape,
            pose,
            name: None,
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Obj {
    pub c: Compiled,
    pub iso: Isometry3<f64>,
    pub center: Vector3<f64>,
    pub radius: f64,
}

/// A node of the world's tree: a box over its leaves; `first..first+count` of `order` when a
/// leaf node, else children `left` and `left + 1`.
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    left: u32,
    first: u32,
    count: u32,
}

/// The compiled world: objects ready for queries and their bounding-volume tree.
#[derive(Debug, Clone, Default)]
pub struct World {
    pub(crate) objs: Vec<Obj>,
    names: Vec<String>,
    nodes: Vec<Node>,
    order: Vec<u32>,
}

/// Objects per tree leaf.
const LEAF: usize = 4;

impl World {
    /// The empty world.
    pub fn empty() -> Self {
        World::default()
    }

    /// Compiles the objects: validates each shape and pose (errors name `world object <i>`),
    /// forms mesh hulls, and builds the tree. `O(n log n)` in the object count.
    pub fn new(objects: &[WorldObject]) -> Result<Self> {
        let mut objs = Vec::with_capacity(objects.len());
        let mut names = Vec::with_capacity(objects.len());
        for (i, o) in objects.iter().enumerate() {
            let what = match &o.name {
                Some(n) => format!("world object {i} ('{n}')"),
                None => format!("world object {i}"),
            };
            check_pose(&o.pose, &what)?;
            let c = o.shape.compile(&what)?;
            let center = o.pose * nalgebra::Point3::from(c.center);
            let iso = to_iso(&(o.pose * c.local));
            objs.push(Obj {
                radius: c.radius,
                center: center.coords,
                iso,
                c,
            });
            names.push(o.name.clone().unwrap_or_else(|| format!("world:{i}")));
        }
        let mut w = World {
            objs,
            names,
            nodes: Vec::new(),
            order: (0..objects.len() as u32).collect(),
        };
        if !w.objs.is_empty() {
            w.nodes.push(Node {
                lo: Vector3::zeros(),
                hi: Vector3::zeros(),
                left: 0,
                first: 0,
                count: w.objs.len() as u32,
            });
            w.build(0);
        }
        Ok(w)
    }

    fn bounds(&self, first: usize, count: usize) -> (Vector3<f64>, Vector3<f64>) {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for &k in &self.order[first..first + count] {
            let o = &self.objs[k as usize];
            lo = lo.inf(&(o.center - Vector3::repeat(o.radius)));
            hi = hi.sup(&(o.center + Vector3::repeat(o.radius)));
        }
        (lo, hi)
    }

    /// Splits node `n` at the median of its widest axis until leaves hold at most [`LEAF`].
    fn build(&mut self, n: usize) {
        let Node { first, count, .. } = self.nodes[n];
        let (first, count) = (first as usize, count as usize);
        let (lo, hi) = self.bounds(first, count);
        self.nodes[n].lo = lo;
        self.nodes[n].hi = hi;
        if count <= LEAF {
            return;
        }
        let ext = hi - lo;
        let axis = ext.imax();
        let objs = &self.objs;
        self.order[first..first + count].sort_by(|&a, &b| {
            objs[a as usize].center[axis].total_cmp(&objs[b as usize].center[axis])
        });
        let half = count / 2;
        let left = self.nodes.len();
        self.nodes[n].left = left as u32;
        self.nodes[n].count = 0;
        for (f, c) in [(first, half), (first + half, count - half)] {
            self.nodes.push(Node {
                lo: Vector3::zeros(),
                hi: Vector3::zeros(),
                left: 0,
                first: f as u32,
                count: c as u32,
            });
        }
        self.build(left);
        self.build(left + 1);
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objs.len()
    }

    /// Whether the world has no object.
    pub fn is_empty(&self) -> bool {
        self.objs.is_empty()
    }

    /// Object `i`'s name (its own, or `world:<i>`).
    pub fn name(&self, i: usize) -> &str {
        &self.names[i]
    }

    /// Calls `f(i)` for every object whose bounding box comes within `r` of `c` (a superset of
    /// the objects whose bounding spheres meet the sphere `(c, r)`), stopping when `f` returns
    /// `true`; returns whether it stopped. Allocates nothing (the tree walk keeps a fixed stack
    /// of 64 nodes, enough for any tree of up to `2^60` objects).
    pub fn query_sphere(&self, c: &Vector3<f64>, r: f64, mut f: impl FnMut(usize) -> bool) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let n = &self.nodes[stack[top] as usize];
            // Squared distance from c to the box.
            let d = (n.lo - c).sup(&(c - n.hi)).sup(&Vector3::zeros());
            if d.norm_squared() > r * r {
                continue;
            }
            if n.count > 0 {
                for &k in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    if f(k as usize) {
                        return true;
                    }
                }
            } else {
                stack[top] = n.left;
                stack[top + 1] = n.left + 1;
                top += 2;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armlab::spatial::Pose;
    use rand::{Rng, SeedableRng};

    #[test]
    fn tree_finds_what_the_plain_loop_finds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let objs: Vec<WorldObject> = (0..200)
            .map(|_| {
                let t = Vector3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                );
                WorldObject::new(
                    CollisionShape::Sphere {
                        radius: rng.random_range(0.01..0.2),
                    },
                    Pose::from_parts(t.into(), nalgebra::Rotation3::identity()),
                )
            })
            .collect();
        let w = World::new(&objs).unwrap();
        for _ in 0..100 {
            let c = Vector3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            );
            let r = rng.random_range(0.0..0.5);
            let mut got = Vec::new();
            w.query_sphere(&c, r, |k| {
                got.push(k);
                false
            });
            // Every object whose sphere meets (c, r) is among those found.
            for (k, o) in w.objs.iter().enumerate() {
                if (o.center - c).norm() <= o.radius + r {
                    assert!(got.contains(&k));
                }
            }
        }
    }
}
