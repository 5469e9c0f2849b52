"""armlab: robot manipulator kinematics from Rust (type stubs).

Units are metres and radians. Transforms are (4, 4) float64 arrays, ``T_a_b`` maps points in
frame ``b`` to frame ``a``. Jacobians are (6, n), angular rows first, in the base frame.
Array inputs must be float64 and C-contiguous numpy arrays (or lists of numbers); any other
dtype or layout raises ``InputError`` instead of being converted.
"""

from os import PathLike
from typing import Literal, Mapping, Optional, Sequence, Tuple, TypedDict, Union, List, Dict, Any

from typing_extensions import Unpack

import numpy as np
import numpy.typing as npt

__version__: str
BUILTIN_ROBOTS: List[str]

F64 = npt.NDArray[np.float64]
ArrayLike = Union[F64, Sequence[float], Sequence[Sequence[float]], Sequence[Sequence[Sequence[float]]]]
StrPath = Union[str, "PathLike[str]"]
Solver = Literal["bfgs", "lm", "analytic"]
NumericSolver = Literal["bfgs", "lm"]

class IkOptions(TypedDict, total=False):
    """The keyword-only ``**options`` of ``inverse_kinematics``, ``ik_many`` and
    ``generalized_inverse_kinematics``: the toolbox's solver parameters, default the
    algorithm's. Any other name raises ``InputError``."""

    max_iterations: int  # >= 1
    max_time: float  # seconds, > 0
    solution_tolerance: float  # > 0
    enforce_joint_limits: bool
    allow_random_restart: bool
    seed: int  # >= 0, the random restarts' stream

class Error(Exception):
    """The base of every exception armlab raises."""

class InputError(Error, ValueError):
    """Bad input: a wrong shape, dtype or length, a non-finite value, an unknown name, a
    non-rigid transform, bad weights, a tree rule broken."""

class UrdfError(InputError):
    """A URDF file that cannot be read or imported (FILE:LINE:COLUMN: <ELEMENT>: MESSAGE)."""

class NoClosedFormError(Error):
    """solver="analytic" on a chain without a closed-form inverse kinematics."""

class OutputError(Error):
    """A figure that could not be rasterised or written."""

class IkInfo(TypedDict):
    status: Literal["success", "best available"]
    pose_error_norm: float
    iterations: int
    num_random_restarts: int
    exit_flag: int
    warnings: List[str]
    branch: Optional[str]

class IkInfos(TypedDict):
    """``ik_many``'s infos: one column of length N per key, entry ``i`` for target ``i``."""

    status: List[str]
    pose_error_norm: F64
    iterations: npt.NDArray[np.int64]
    num_random_restarts: npt.NDArray[np.int64]
    exit_flag: npt.NDArray[np.int64]
    success: npt.NDArray[np.bool_]
    branch: List[Optional[str]]

class ConstraintViolation(TypedDict):
    type: str
    violation: float

class GikInfo(TypedDict):
    status: Literal["success", "best available"]
    pose_error_norm: float
    iterations: int
    num_random_restarts: int
    exit_flag: int
    warnings: List[str]
    constraint_violations: List[ConstraintViolation]

ConstraintDict = Dict[str, Any]

class PairDistance(TypedDict):
    a: str
    b: str
    distance: float
    point_a: F64
    point_b: F64

class CollisionBox:
    """collisionBox(x, y, z): side lengths (m), centred on its frame."""
    pose: F64
    def __init__(self, x: float, y: float, z: float) -> None: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def z(self) -> float: ...

class CollisionSphere:
    """collisionSphere(r), centred on its frame."""
    pose: F64
    def __init__(self, r: float) -> None: ...
    @property
    def radius(self) -> float: ...

class CollisionCylinder:
    """collisionCylinder(r, length): along its frame's z, centred."""
    pose: F64
    def __init__(self, r: float, length: float) -> None: ...
    @property
    def radius(self) -> float: ...
    @property
    def length(self) -> float: ...

class CollisionCapsule:
    """collisionCapsule(r, length): the segment of length along z, centred, swept by a ball of r."""
    pose: F64
    def __init__(self, r: float, length: float) -> None: ...
    @property
    def radius(self) -> float: ...
    @property
    def length(self) -> float: ...

class CollisionMesh:
    """collisionMesh(vertices): the convex hull of (N, 3) points, N >= 4, not all in one plane."""
    pose: F64
    def __init__(self, vertices: ArrayLike) -> None: ...
    @property
    def vertices(self) -> F64: ...

WorldObject = Union[CollisionBox, CollisionSphere, CollisionCylinder, CollisionCapsule, CollisionMesh]

class Robot:
    """A compiled robot: FK, Jacobians, IK (BFGS, LM, closed form) and batches on every core."""

    @property
    def name(self) -> str: ...
    @property
    def base_name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def body_names(self) -> List[str]: ...
    @property
    def num_joints(self) -> int: ...
    @property
    def lower_limits(self) -> F64: ...
    @property
    def upper_limits(self) -> F64: ...
    @property
    def tree(self) -> RigidBodyTree: ...
    def home_configuration(self) -> F64: ...
    def random_configuration(self, seed: Optional[int] = None) -> F64: ...
    def get_transform(self, q: ArrayLike, body: str, target: Optional[str] = None) -> F64: ...
    def geometric_jacobian(self, q: ArrayLike, body: str) -> F64: ...
    def inverse_kinematics(
        self,
        body: str,
        T: ArrayLike,
        weights: Optional[ArrayLike] = None,
        initial_guess: Optional[ArrayLike] = None,
        solver: Solver = "bfgs",
        **options: Unpack[IkOptions],
    ) -> Tuple[F64, IkInfo]: ...
    def inverse_kinematics_all(
        self,
        body: str,
        T: ArrayLike,
        initial_guess: Optional[ArrayLike] = None,
        include_outside_limits: bool = False,
    ) -> List[Tuple[F64, str]]: ...
    def fk_many(
        self, Q: ArrayLike, body: str, target: Optional[str] = None, *, threads: Optional[int] = None
    ) -> F64: ...
    def ik_many(
        self,
        body: str,
        Ts: ArrayLike,
        weights: Optional[ArrayLike] = None,
        initial_guess: Optional[ArrayLike] = None,
        solver: Solver = "bfgs",
        *,
        threads: Optional[int] = None,
        **options: Unpack[IkOptions],
    ) -> Tuple[F64, IkInfos]: ...
    def generalized_inverse_kinematics(
        self,
        constraints: Sequence[Union[Constraint, ConstraintDict]],
        initial_guess: Optional[ArrayLike] = None,
        solver: NumericSolver = "bfgs",
        **options: Unpack[IkOptions],
    ) -> Tuple[F64, GikInfo]: ...
    def show(
        self,
        path: StrPath,
        q: Optional[ArrayLike] = None,
        *,
        view: Literal["3d", "xy", "xz", "yz"] = "3d",
        azimuth: Optional[float] = None,
        elevation: Optional[float] = None,
        side_by_side: bool = False,
        names: bool = False,
        frames: bool = True,
        visuals: bool = True,
        title: Optional[str] = None,
    ) -> str: ...
    def details(self) -> str: ...
    def to_urdf(self, robot_name: Optional[str] = None) -> str: ...
    # Dynamics (SI units; wrenches [Tx Ty Tz Fx Fy Fz] in the base frame about the base origin,
    # fext (num_bodies, 6) in body_names order).
    @property
    def gravity(self) -> F64: ...
    @property
    def effort_limits(self) -> F64: ...
    def inverse_dynamics(
        self, q: Optional[ArrayLike] = None, qd: Optional[ArrayLike] = None,
        qdd: Optional[ArrayLike] = None, fext: Optional[ArrayLike] = None,
    ) -> F64: ...
    def forward_dynamics(
        self, q: Optional[ArrayLike], qd: Optional[ArrayLike], tau: Optional[ArrayLike],
        fext: Optional[ArrayLike] = None,
    ) -> F64: ...
    def mass_matrix(self, q: Optional[ArrayLike]) -> F64: ...
    def gravity_torque(self, q: Optional[ArrayLike]) -> F64: ...
    def velocity_product(self, q: Optional[ArrayLike], qd: Optional[ArrayLike]) -> F64: ...
    def center_of_mass(self, q: Optional[ArrayLike]) -> Tuple[F64, F64]: ...
    def external_force(self, body: str, wrench: ArrayLike, q: Optional[ArrayLike] = None) -> F64: ...
    def inverse_dynamics_many(
        self, Q: ArrayLike, QD: ArrayLike, QDD: ArrayLike, threads: Optional[int] = None
    ) -> F64: ...
    def forward_dynamics_many(
        self, Q: ArrayLike, QD: ArrayLike, TAU: ArrayLike, threads: Optional[int] = None
    ) -> F64: ...
    def check_collision(
        self, q: ArrayLike, world: Sequence[WorldObject] = (), *, ignore_self: bool = False,
        exhaustive: bool = False,
    ) -> Tuple[Tuple[bool, bool], F64, F64]:
        """MATLAB's checkCollision: ((self, world), sep_dist (K, K), witness (3K, 2K)), K = m + w + 1
        over body_names, the world objects, then the base; NaN colliding, inf skipped."""
    def distances(self, q: ArrayLike, world: Sequence[WorldObject] = ()) -> List[PairDistance]:
        """Every checked pair: a, b (a body name or "world:<i>"), distance (negative: -depth), points."""

class Constraint:
    """A generalized-IK constraint: its ``type`` and fields (attributes; None = the default)."""

    @property
    def type(self) -> str: ...
    def to_dict(self) -> ConstraintDict: ...
    def __getattr__(self, name: str) -> Any: ...
    def __setattr__(self, name: str, value: Any) -> None: ...

class ConstraintPoseTarget(Constraint):
    def __init__(
        self,
        end_effector: Optional[str] = None,
        *,
        reference_body: Optional[str] = None,
        target_transform: Optional[ArrayLike] = None,
        orientation_tolerance: Optional[float] = None,
        position_tolerance: Optional[float] = None,
        weights: Optional[ArrayLike] = None,
    ) -> None: ...

class ConstraintPositionTarget(Constraint):
    def __init__(
        self,
        end_effector: Optional[str] = None,
        *,
        reference_body: Optional[str] = None,
        target_position: Optional[ArrayLike] = None,
        position_tolerance: Optional[float] = None,
        weights: Optional[float] = None,
    ) -> None: ...

class ConstraintOrientationTarget(Constraint):
    def __init__(
        self,
        end_effector: Optional[str] = None,
        *,
        reference_body: Optional[str] = None,
        target_orientation: Optional[ArrayLike] = None,
        orientation_tolerance: Optional[float] = None,
        weights: Optional[float] = None,
    ) -> None: ...

class ConstraintAiming(Constraint):
    def __init__(
        self,
        end_effector: Optional[str] = None,
        *,
        reference_body: Optional[str] = None,
        target_point: Optional[ArrayLike] = None,
        angular_tolerance: Optional[float] = None,
        weights: Optional[float] = None,
    ) -> None: ...

class ConstraintJointBounds(Constraint):
    def __init__(self, bounds: Optional[ArrayLike] = None, *, weights: Optional[ArrayLike] = None) -> None: ...

class ConstraintCartesianBounds(Constraint):
    def __init__(
        self,
        end_effector: Optional[str] = None,
        *,
        reference_body: Optional[str] = None,
        target_transform: Optional[ArrayLike] = None,
        bounds: Optional[ArrayLike] = None,
        weights: Optional[ArrayLike] = None,
    ) -> None: ...

class ConstraintDistanceBounds(Constraint):
    def __init__(
        self,
        end_effector: Optional[str] = None,
        *,
        reference_body: Optional[str] = None,
        bounds: Optional[ArrayLike] = None,
        weights: Optional[float] = None,
    ) -> None: ...

class Joint:
    """A joint (the toolbox's rigidBodyJoint): "fixed", "revolute" or "prismatic"."""

    def __init__(self, name: str, joint_type: Literal["fixed", "revolute", "prismatic"] = "fixed") -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_type(self) -> str: ...
    @property
    def axis(self) -> Optional[F64]: ...
    @axis.setter
    def axis(self, axis: ArrayLike) -> None: ...
    @property
    def position_limits(self) -> Tuple[float, float]: ...
    @position_limits.setter
    def position_limits(self, limits: Tuple[float, float]) -> None: ...
    @property
    def home_position(self) -> float: ...
    @home_position.setter
    def home_position(self, home: float) -> None: ...
    @property
    def joint_to_parent_transform(self) -> F64: ...
    @property
    def child_to_joint_transform(self) -> F64: ...
    def set_fixed_transform(self, input: ArrayLike, notation: Literal["tform", "dh", "mdh"] = "tform") -> None: ...

class RigidBody:
    """A rigid body (the toolbox's rigidBody) with a fixed joint "<name>_jnt"."""

    def __init__(self, name: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def joint(self) -> Joint: ...
    @joint.setter
    def joint(self, joint: Joint) -> None: ...
    @property
    def mass(self) -> float: ...
    @mass.setter
    def mass(self, m: float) -> None: ...
    @property
    def center_of_mass(self) -> F64: ...
    @center_of_mass.setter
    def center_of_mass(self, c: ArrayLike) -> None: ...
    @property
    def inertia(self) -> F64: ...
    @inertia.setter
    def inertia(self, i: ArrayLike) -> None: ...

class RigidBodyTree:
    """A tree of rigid bodies under a base (the toolbox's rigidBodyTree)."""

    def __init__(self, base_name: str = "base") -> None: ...
    @property
    def base_name(self) -> str: ...
    @property
    def num_bodies(self) -> int: ...
    @property
    def body_names(self) -> List[str]: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def gravity(self) -> F64: ...
    @gravity.setter
    def gravity(self, g: ArrayLike) -> None: ...
    def add_body(self, body: RigidBody, parent: str) -> None: ...
    def get_body(self, name: str) -> RigidBody: ...
    def replace_joint(self, body: str, joint: Joint) -> None: ...
    def remove_body(self, name: str) -> RigidBodyTree: ...
    def details(self) -> str: ...
    def compile(self) -> Robot: ...
    def to_urdf(self, robot_name: str = "robot") -> str: ...

def load(
    name_or_path: StrPath,
    srdf: Optional[StrPath] = None,
    *,
    packages: Optional[Mapping[str, StrPath]] = None,
    xacro_args: Optional[Mapping[str, str]] = None,
    mesh_roots: Optional[Sequence[StrPath]] = None,
) -> Robot:
    """A built-in robot ("mover6", "lab-task1"), a URDF file or a xacro file, compiled; an SRDF's
    disable_collisions pairs are skipped by its collision checks."""

def load_scene(path: StrPath, *, base: Optional[str] = None) -> List[WorldObject]:
    """The world objects of a MoveIt PlanningScene YAML file (world.collision_objects)."""

def import_urdf(
    path: StrPath,
    *,
    packages: Optional[Mapping[str, StrPath]] = None,
    xacro_args: Optional[Mapping[str, str]] = None,
    mesh_roots: Optional[Sequence[StrPath]] = None,
) -> RigidBodyTree: ...
def import_urdf_string(text: str, source_name: str = "<string>") -> RigidBodyTree: ...
def export_urdf(robot: Union[Robot, RigidBodyTree], path: StrPath, robot_name: Optional[str] = None) -> None: ...
def trvec2tform(t: ArrayLike) -> F64: ...
def axang2tform(axang: ArrayLike) -> F64: ...
def eul2tform(angles: ArrayLike, sequence: str = "ZYX") -> F64: ...

# Trajectories: waypoints (n, p), one row per joint; q, qd, qdd (n, m), one column per sample.
TrapParamLike = Union[float, ArrayLike]  # a number, (n,) per row, or (n, p-1) per row and segment

def trapveltraj(
    waypoints: ArrayLike,
    num_samples: int,
    *,
    peak_velocity: Optional[TrapParamLike] = None,
    acceleration: Optional[TrapParamLike] = None,
    end_time: Optional[TrapParamLike] = None,
    accel_time: Optional[TrapParamLike] = None,
) -> Tuple[F64, F64, F64, F64]: ...
def cubicpolytraj(
    waypoints: ArrayLike, time_points: ArrayLike, t_samples: ArrayLike, *,
    velocity_boundary_condition: Optional[ArrayLike] = None,
) -> Tuple[F64, F64, F64]: ...
def cubic_spline_traj(
    waypoints: ArrayLike, time_points: ArrayLike, t_samples: ArrayLike,
    v_start: Optional[ArrayLike] = None, v_end: Optional[ArrayLike] = None,
) -> Tuple[F64, F64, F64]: ...
def quinticpolytraj(
    waypoints: ArrayLike, time_points: ArrayLike, t_samples: ArrayLike, *,
    velocity_boundary_condition: Optional[ArrayLike] = None,
    acceleration_boundary_condition: Optional[ArrayLike] = None,
) -> Tuple[F64, F64, F64]: ...
def bsplinepolytraj(control_points: ArrayLike, t_interval: ArrayLike, t_samples: ArrayLike) -> Tuple[F64, F64, F64]: ...
def rottraj(
    R0: ArrayLike, RF: ArrayLike, t_interval: ArrayLike, t_samples: ArrayLike, *,
    time_scaling: Optional[ArrayLike] = None,
) -> Tuple[F64, F64, F64]:
    """(R (m, 3, 3), omega (3, m), alpha (3, m)); time_scaling (3, m) = [s; sd; sdd]."""
def transformtraj(
    T0: ArrayLike, TF: ArrayLike, t_interval: ArrayLike, t_samples: ArrayLike, *,
    time_scaling: Optional[ArrayLike] = None,
) -> Tuple[F64, F64, F64]:
    """(tforms (m, 4, 4), vel (6, m), acc (6, m)), [omega; v] rows, base frame."""
