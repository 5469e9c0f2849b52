//! The crate's typed errors.

/// A collision-checking error. Every variant names what it concerns (a body and its element, a
/// world object, a link of an SRDF, a configuration).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A shape's size is out of range (non-positive, non-finite, or past
    /// [`MAX_SHAPE_SIZE`](crate::MAX_SHAPE_SIZE)).
    #[error("{what}: {reason}")]
    BadShape {
        /// The shape, e.g. `body 'link2' collision 0` or `world object 3`.
        what: String,
        /// Why it is refused.
        reason: String,
    },
    /// A pose is not a finite rigid transform.
    #[error("{what}: the pose is not a finite rigid transform ({reason})")]
    BadPose {
        /// The shape whose pose it is.
        what: String,
        /// Why it is refused.
        reason: String,
    },
    /// A mesh's convex hull could not be formed (fewer than 4 points not all in one plane,
    /// duplicate or degenerate input, too many points).
    #[error("{what}: {reason}")]
    BadMesh {
        /// The mesh, e.g. `body 'link2' collision 0 (package://r/meshes/l2.stl)`.
        what: String,
        /// Why.
        reason: String,
    },
    /// A mesh file could not be loaded.
    #[error("{what}: {reason}")]
    MeshLoad {
        /// The mesh.
        what: String,
        /// The loader's message.
        reason: String,
    },
    /// A link or body name that the robot does not have (an SRDF entry, an allowed pair).
    #[error("{context} names link '{link}', which the robot does not have")]
    UnknownLink {
        /// Where the name came from, e.g. `x.srdf:12:5: <disable_collisions>`.
        context: String,
        /// The unknown name.
        link: String,
    },
    /// A description file (URDF, xacro, SRDF, scene) could not be read; the message names the
    /// file, line and column.
    #[error("{0}")]
    Description(String),
    /// A configuration, world or data that does not fit the geometry model.
    #[error("{0}")]
    Mismatch(String),
    /// A query argument out of its range (a resolution, a margin).
    #[error("{what} = {value} {reason}")]
    BadArgument {
        /// The argument.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The range it must be in.
        reason: &'static str,
    },
    /// An error of the kinematics core (a configuration of the wrong length or not finite).
    #[error(transparent)]
    Core(#[from] armlab::Error),
    /// parry has no query for a pair of shapes (every shape armlab makes is convex, so this
    /// is not expected; it names the pair if it happens).
    #[error("no {query} query for the pair {a} and {b}")]
    Unsupported {
        /// The query.
        query: &'static str,
        /// One shape.
        a: String,
        /// The other.
        b: String,
    },
}

/// `Result<T, CollisionError>`.
pub type Result<T> = std::result::Result<T, CollisionError>;
