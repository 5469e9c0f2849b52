//! The robot's collision geometry, compiled once beside its [`Model`].

use crate::error::{CollisionError, Result};
use crate::shape::{check_pose, CollisionShape, Compiled};
use armlab::spatial::Pose;
use armlab::{Model, Shape};
use nalgebra::{Point3, Vector3};
use std::ops::Range;

/// Which adjacent bodies are never checked against each other (the toolbox's
/// `SkippedSelfCollisions`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SkippedSelfCollisions {
    /// `"parent"` (the default): a body and its parent (the base for a root body).
    #[default]
    Parent,
    /// `"adjacent"`: bodies whose indices differ by one (body 1 and the base count as
    /// adjacent), as older toolbox releases did.
    Adjacent,
    /// No pair is skipped for adjacency (only explicitly allowed pairs are).
    None,
}

/// Where the vertices of a [`Shape::Mesh`] come from: the file loader. The core takes it as an
/// argument so that it reads no file itself; [`crate::urdf_meshes`] is the URDF importer's loader
/// (its file policy included).
pub trait MeshSource {
    /// The vertices of `shape` (scale applied), or a message saying why they cannot be had.
    fn vertices(&self, shape: &Shape) -> std::result::Result<Vec<[f64; 3]>, String>;
}

impl<F: Fn(&Shape) -> std::result::Result<Vec<[f64; 3]>, String>> MeshSource for F {
    fn vertices(&self, shape: &Shape) -> std::result::Result<Vec<[f64; 3]>, String> {
        self(shape)
    }
}

/// A [`MeshSource`] that has no meshes: any mesh is an error.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoMeshes;

impl MeshSource for NoMeshes {
    fn vertices(&self, _: &Shape) -> std::result::Result<Vec<[f64; 3]>, String> {
        Err("no mesh loader was given".into())
    }
}

/// One compiled geometry on a frame.
#[derive(Debug, Clone)]
pub(crate) struct Geom {
    /// The model frame (0 = base).
    pub frame: usize,
    /// `body '<name>' collision <k>`.
    pub name: String,
    /// parry's shape frame in the body frame (the element's origin times the shape's fixed
    /// turn).
    pub placement: Pose,
    /// The element's shape frame in the body frame.
    pub origin: Pose,
    pub c: Compiled,
    /// Bounding sphere centre in the body frame.
    pub center: Vector3<f64>,
}

/// A geometry added from code ([`GeometryModel::add_collision`]) or read from the description.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyGeometry {
    /// The frame: 0 the base, `i` body `i`.
    pub frame: usize,
    /// The shape.
    pub shape: CollisionShape,
    /// The shape's frame in the body frame.
    pub origin: Pose,
}

/// The robot's collision geometry, compiled once from a [`Model`]: per frame (base and bodies)
/// its convex shapes in the body frame with their bounding spheres, the pair list of the self
/// check, and the allowed-collision bitset. Immutable during queries and `Send + Sync`; every
/// per-query buffer lives in a [`GeometryData`](crate::GeometryData).
///
/// Frame numbering is the model's: 0 the base, `i` body `i` (the toolbox's body `i`). In
/// MATLAB's result layout ([`crate::GeometryData::sep_dist`]) body `i` is row `i - 1`, the world
/// objects follow, and the base is last.
#[derive(Debug, Clone)]
pub struct GeometryModel {
    pub(crate) model: Model,
    /// The model's frame ids, by index.
    pub(crate) ids: Vec<armlab::FrameId>,
    pub(crate) nframes: usize,
    pub(crate) names: Vec<String>,
    pub(crate) geoms: Vec<Geom>,
    /// Geometries of each frame (`geoms` is sorted by frame).
    pub(crate) frame_geoms: Vec<Range<usize>>,
    /// Per frame: a sphere (body frame) holding all its geometries' spheres; radius 0 when none.
    pub(crate) frame_center: Vec<Vector3<f64>>,
    pub(crate) frame_radius: Vec<f64>,
    /// Per frame: the largest distance from the frame origin to any point of its geometry.
    pub(crate) reach: Vec<f64>,
    /// `nframes^2` flags: pair never checked.
    allowed: Vec<bool>,
    /// The frame pairs of the self check, `a < b`, both with geometry, not allowed.
    pub(crate) self_pairs: Vec<(u32, u32)>,
    skip: SkippedSelfCollisions,
    sources: Vec<BodyGeometry>,
    parents: Vec<usize>,
}

impl GeometryModel {
    /// Compiles the collision geometry of `model`'s description: the base's
    /// [`base_collisions`](armlab::RigidBodyTree::base_collisions) and each body's
    /// [`collisions`](armlab::RigidBody::collisions), several per body; box, cylinder and
    /// sphere as they are, a mesh as the convex hull of the vertices `meshes` gives. Adjacent
    /// bodies are skipped as [`SkippedSelfCollisions::Parent`].
    pub fn new(model: &Model, meshes: &dyn MeshSource) -> Result<Self> {
        let tree = model.description();
        let mut src = Vec::new();
        let mut push = |frame: usize, body: &str, k: usize, g: &armlab::Geometry| {
            let what = format!("body '{body}' collision {k}");
            let shape = match &g.shape {
                Shape::Box { size } => CollisionShape::Box {
                    x: size[0],
                    y: size[1],
                    z: size[2],
                },
                Shape::Sphere { radius } => CollisionShape::Sphere { radius: *radius },
                Shape::Cylinder { radius, length } => CollisionShape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                m @ Shape::Mesh { filename, .. } => CollisionShape::Mesh {
                    vertices: meshes
                        .vertices(m)
                        .map_err(|reason| CollisionError::MeshLoad {
                            what: format!("{what} ({filename})"),
                            reason,
                        })?,
                },
            };
            src.push(BodyGeometry {
                frame,
                shape,
                origin: g.origin,
            });
            Ok::<(), CollisionError>(())
        };
        for (k, g) in tree.base_collisions.iter().enumerate() {
            push(0, tree.base_name(), k, g)?;
        }
        for (i, b) in tree.bodies().iter().enumerate() {
            for (k, g) in b.collisions.iter().enumerate() {
                push(i + 1, b.name(), k, g)?;
            }
        }
        let names: Vec<String> = model.frame_names().to_vec();
        let ids: Vec<armlab::FrameId> = names
            .iter()
            .map(|n| model.frame(n).expect("a model's own frame name"))
            .collect();
        let parents = ids
            .iter()
            .map(|&f| model.parent(f).map_or(usize::MAX, |p| p.index()))
            .collect();
        let mut gm = GeometryModel {
            model: model.clone(),
            ids,
            nframes: model.num_frames(),
            names,
            geoms: Vec::new(),
            frame_geoms: Vec::new(),
            frame_center: Vec::new(),
            frame_radius: Vec::new(),
            reach: Vec::new(),
            allowed: vec![false; model.num_frames() * model.num_frames()],
            self_pairs: Vec::new(),
            skip: SkippedSelfCollisions::Parent,
            sources: Vec::new(),
            parents,
        };
        for s in src {
            gm.push_geometry(s)?;
        }
        gm.rebuild();
        Ok(gm)
    }

    /// The kinematic model this geometry belongs to (a copy made at compile time).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The frame names: 0 the base, then the bodies (the model's).
    pub fn frame_names(&self) -> &[String] {
        &self.names
    }

    /// Number of frames (base and bodies).
    pub fn num_frames(&self) -> usize {
        self.nframes
    }

    /// Number of compiled geometries.
    pub fn num_geometries(&self) -> usize {
        self.geoms.len()
    }

    /// The geometries as given (frame, shape, origin), in the order they were added.
    pub fn geometries(&self) -> &[BodyGeometry] {
        &self.sources
    }

    /// The frame index of a body or base name.
    pub fn frame_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    fn frame_named(&self, name: &str, context: &str) -> Result<usize> {
        self.frame_of(name)
            .ok_or_else(|| CollisionError::UnknownLink {
                context: context.into(),
                link: name.into(),
            })
    }

    fn push_geometry(&mut self, s: BodyGeometry) -> Result<()> {
        let k = self.sources.iter().filter(|g| g.frame == s.frame).count();
        let what = format!("body '{}' collision {k}", self.names[s.frame]);
        check_pose(&s.origin, &what)?;
        let c = s.shape.compile(&what)?;
        let center = (s.origin * Point3::from(c.center)).coords;
        self.geoms.push(Geom {
            frame: s.frame,
            name: what,
            placement: s.origin * c.local,
            origin: s.origin,
            c,
            center,
        });
        self.sources.push(s);
        Ok(())
    }

    /// `addCollision(body, shape, tform)`: attaches `shape` to the body (or base) named `body`
    /// with its frame at `origin` in the body frame. Validates the shape and pose.
    pub fn add_collision(&mut self, body: &str, shape: CollisionShape, origin: Pose) -> Result<()> {
        let frame = self.frame_named(body, "add_collision")?;
        self.push_geometry(BodyGeometry {
            frame,
            shape,
            origin,
        })?;
        self.rebuild();
        Ok(())
    }

    /// `clearCollision(body)`: removes every geometry of the body (or base) named `body`.
    pub fn clear_collision(&mut self, body: &str) -> Result<()> {
        let frame = self.frame_named(body, "clear_collision")?;
        self.sources.retain(|g| g.frame != frame);
        self.geoms.retain(|g| g.frame != frame);
        self.rebuild();
        Ok(())
    }

    /// Chooses which adjacent bodies are skipped (default [`SkippedSelfCollisions::Parent`]).
    pub fn set_skipped_self_collisions(&mut self, skip: SkippedSelfCollisions) {
        self.skip = skip;
        self.rebuild();
    }

    /// Never checks the pair of bodies (or base) named `a` and `b` (an SRDF
    /// `disable_collisions` entry); `context` names the source in the error for an unknown
    /// name.
    pub fn allow_pair(&mut self, a: &str, b: &str, context: &str) -> Result<()> {
        let fa = self.frame_named(a, context)?;
        let fb = self.frame_named(b, context)?;
        self.allowed[fa * self.nframes + fb] = true;
        self.allowed[fb * self.nframes + fa] = true;
        self.rebuild();
        Ok(())
    }

    /// Applies an SRDF: every `disable_collisions` pair (less those `enable_collisions`
    /// re-enables) is never checked. A link the robot does not have is an error naming the
    /// SRDF file, line and column; nothing is applied then.
    pub fn apply_srdf(&mut self, srdf: &armlab_urdf::srdf::Srdf) -> Result<()> {
        for (tag, list) in [
            ("disable_collisions", &srdf.disable_collisions),
            ("enable_collisions", &srdf.enable_collisions),
        ] {
            for p in list {
                for l in [&p.link1, &p.link2] {
                    self.frame_named(l, &format!("{}:{}: <{tag}>", srdf.file, p.pos))?;
                }
            }
        }
        for (a, b) in srdf.allowed_collision_pairs() {
            let (fa, fb) = (self.frame_of(a).unwrap(), self.frame_of(b).unwrap());
            self.allowed[fa * self.nframes + fb] = true;
            self.allowed[fb * self.nframes + fa] = true;
        }
        self.rebuild();
        Ok(())
    }

    /// Whether the pair of frames `a`, `b` is skipped by the self check (allowed, adjacent, the
    /// same frame, or a frame without geometry).
    pub fn is_skipped(&self, a: usize, b: usize) -> bool {
        a == b
            || self.allowed[a * self.nframes + b]
            || self.adjacent(a, b)
            || self.frame_geoms[a].is_empty()
            || self.frame_geoms[b].is_empty()
    }

    fn adjacent(&self, a: usize, b: usize) -> bool {
        match self.skip {
            SkippedSelfCollisions::Parent => self.parents[a] == b || self.parents[b] == a,
            SkippedSelfCollisions::Adjacent => {
                // Body i and i+1, and body 1 with the base.
                a.abs_diff(b) == 1
            }
            SkippedSelfCollisions::None => false,
        }
    }

    /// The frame pairs the self check tests (`a < b`).
    pub fn self_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.self_pairs
            .iter()
            .map(|&(a, b)| (a as usize, b as usize))
    }

    fn rebuild(&mut self) {
        self.geoms.sort_by_key(|g| g.frame);
        let n = self.nframes;
        self.frame_geoms = vec![0..0; n];
        let mut i = 0;
        for f in 0..n {
            let s = i;
            while i < self.geoms.len() && self.geoms[i].frame == f {
                i += 1;
            }
            self.frame_geoms[f] = s..i;
        }
        self.frame_center = vec![Vector3::zeros(); n];
        self.frame_radius = vec![0.0; n];
        self.reach = vec![0.0; n];
        for f in 0..n {
            let gs = &self.geoms[self.frame_geoms[f].clone()];
            if gs.is_empty() {
                continue;
            }
            let (lo, hi) = gs.iter().fold(
                (
                    Vector3::repeat(f64::INFINITY),
                    Vector3::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), g| {
                    let r = Vector3::repeat(g.c.radius);
                    (lo.inf(&(g.center - r)), hi.sup(&(g.center + r)))
                },
            );
            let c = (lo + hi) / 2.0;
            self.frame_center[f] = c;
            self.frame_radius[f] = gs
                .iter()
                .map(|g| (g.center - c).norm() + g.c.radius)
                .fold(0.0, f64::max);
            self.reach[f] = gs
                .iter()
                .map(|g| g.center.norm() + g.c.radius)
                .fold(0.0, f64::max);
        }
        self.self_pairs.clear();
        for a in 0..n {
            for b in a + 1..n {
                if !self.is_skipped(a, b) {
                    self.self_pairs.push((a as u32, b as u32));
                }
            }
        }
    }

    /// Checks that `q` fits the model this geometry was compiled from.
    pub(crate) fn check_q(&self, q: &[f64]) -> Result<()> {
        Ok(self.model.check_config(q)?)
    }
}
