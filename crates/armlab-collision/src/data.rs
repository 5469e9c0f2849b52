//! Per-thread buffers of the queries: world poses of the geometries and the results.

use crate::model::GeometryModel;
use armlab::spatial::Pose;
use armlab::Workspace;
use nalgebra::{Isometry3, Vector3};

/// The other side of a checked pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    /// A model frame: 0 the base, `i` body `i`.
    Frame(usize),
    /// World object `i`.
    World(usize),
}

/// The distance of one checked pair, from [`GeometryModel::distances`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairDistance {
    /// The robot frame (0 the base, `i` body `i`).
    pub a: usize,
    /// A frame after `a`, or a world object.
    pub b: Target,
    /// The smallest distance between the two sides' geometry (m); negative where they
    /// overlap: minus the penetration depth (the shortest translation that separates them).
    pub distance: f64,
    /// The closest point on `a` (base frame); where they overlap, `a`'s deepest point.
    pub point_a: Vector3<f64>,
    /// The closest point on `b` (base frame).
    pub point_b: Vector3<f64>,
}

/// Per-thread query buffers for one [`GeometryModel`] (made by [`GeometryModel::data`]):
/// the kinematics workspace, each geometry's world pose and bounding-sphere centre, and the
/// results of the last query. Queries allocate nothing once the buffers have met the largest
/// world they are used with (they grow then, once).
#[derive(Debug, Clone)]
pub struct GeometryData {
    pub(crate) ws: Workspace,
    /// World pose of every frame.
    pub(crate) frames: Vec<Pose>,
    /// parry isometry of every geometry, valid where `stamp[g] == gen`.
    pub(crate) iso: Vec<Isometry3<f64>>,
    pub(crate) stamp: Vec<u64>,
    pub(crate) gen: u64,
    /// World bounding-sphere centre of every geometry and frame.
    pub(crate) gcenter: Vec<Vector3<f64>>,
    pub(crate) fcenter: Vec<Vector3<f64>>,
    /// Per-frame margin of the motion check (0 otherwise).
    pub(crate) margin: Vec<f64>,
    /// MATLAB's outputs: side `n` = bodies + world objects + 1.
    pub(crate) n: usize,
    pub(crate) sep: Vec<f64>,
    pub(crate) wit: Vec<[Vector3<f64>; 2]>,
    pub(crate) dists: Vec<PairDistance>,
    /// Motion-check scratch: the configuration and each frame's travel bound.
    pub(crate) q: Vec<f64>,
    pub(crate) travel: Vec<f64>,
}

impl GeometryModel {
    /// Fresh query buffers for this geometry model.
    pub fn data(&self) -> GeometryData {
        let ng = self.geoms.len();
        let nf = self.nframes;
        GeometryData {
            ws: self.model.workspace(),
            frames: vec![Pose::identity(); nf],
            iso: vec![Isometry3::identity(); ng],
            stamp: vec![0; ng],
            gen: 1,
            gcenter: vec![Vector3::zeros(); ng],
            fcenter: vec![Vector3::zeros(); nf],
            margin: vec![0.0; nf],
            n: 0,
            sep: Vec::new(),
            wit: Vec::new(),
            dists: Vec::new(),
            q: vec![0.0; self.model.nq()],
            travel: vec![0.0; nf],
        }
    }
}

impl GeometryData {
    /// The side of the last [`GeometryModel::check_collision`]'s matrices: bodies, then world
    /// objects, then the base.
    pub fn size(&self) -> usize {
        self.n
    }

    /// MATLAB's `sepDist` of the last [`GeometryModel::check_collision`], row-major, `size()`
    /// square and symmetric: entry `(i, j)` the smallest distance between the geometry of
    /// side `i` and side `j` (rows: bodies `1..N` as rows `0..N-1`, then the world objects, then
    /// the base); NaN where they collide; infinity where the pair is skipped or was not
    /// checked (and on the diagonal).
    pub fn sep_dist(&self) -> &[f64] {
        &self.sep[..self.n * self.n]
    }

    /// Entry `(i, j)` of [`sep_dist`](Self::sep_dist).
    pub fn separation(&self, i: usize, j: usize) -> f64 {
        self.sep[i * self.n + j]
    }

    /// The witness points of entry `(i, j)`: the closest point on side `i` and on side `j`
    /// (base frame); NaN where they collide, infinity where skipped (MATLAB's `witnessPts`
    /// block `(i, j)` holds them as its two columns).
    pub fn witness(&self, i: usize, j: usize) -> [Vector3<f64>; 2] {
        self.wit[i * self.n + j]
    }

    /// The results of the last [`GeometryModel::distances`].
    pub fn pair_distances(&self) -> &[PairDistance] {
        &self.dists
    }

    /// The world pose of frame `f` at the last query's configuration.
    pub fn frame_pose(&self, f: usize) -> &Pose {
        &self.frames[f]
    }
}
