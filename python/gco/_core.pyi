# Type stubs for gco._core. Each area keeps its own section so merges stay easy.
from __future__ import annotations

import enum
from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

__version__: str

class Demonstration:
    def __init__(self, time: ArrayLike, positions: ArrayLike, orientations: ArrayLike) -> None: ...
    @property
    def time(self) -> FloatArray: ...
    @property
    def positions(self) -> FloatArray: ...
    @property
    def orientations(self) -> FloatArray: ...
    def __len__(self) -> int: ...

# ---------------------------------------------------------------- preprocessing
class AlignedSet:
    def __init__(self, positions: ArrayLike, orientations: ArrayLike) -> None: ...
    @property
    def positions(self) -> FloatArray: ...
    """(m, n, 3) metres"""
    @property
    def orientations(self) -> FloatArray: ...
    """(m, n, 4) unit quaternions (x, y, z, w)"""
    @property
    def demonstrations(self) -> int: ...
    @property
    def samples(self) -> int: ...
    def __len__(self) -> int: ...

class AlignmentReference(enum.Enum):
    Medoid = ...
    First = ...

class PreprocessOptions:
    samples: int
    eps_position: float
    eps_angle: float
    idle_position: float
    idle_angle: float
    angle_scale: float
    band: int
    reference: AlignmentReference
    smooth: bool
    smoothing_max_period: float
    reject_outliers: bool
    outlier_threshold: float
    outlier_ratio: float
    outlier_path_ratio: float
    outlier_path_floor: float
    outlier_end_floor: float
    min_demonstrations: int
    trusted: list[int]
    end_tolerance: float
    end_angle_tolerance: float
    max_disagreement: float
    def __init__(
        self,
        *,
        samples: int = 1500,
        eps_position: float = 1e-3,
        eps_angle: float = 0.01,
        idle_position: float = 1e-5,
        idle_angle: float = 1e-5,
        angle_scale: float = 0.1,
        band: int = -1,
        reference: AlignmentReference = ...,
    ) -> None: ...

class PreprocessReport:
    @property
    def raw_samples(self) -> IntArray: ...
    @property
    def idle_removed(self) -> IntArray: ...
    @property
    def keypoints(self) -> IntArray: ...
    @property
    def dtw_costs(self) -> FloatArray: ...
    @property
    def eps_position_used(self) -> FloatArray: ...
    @property
    def eps_angle_used(self) -> FloatArray: ...
    @property
    def reference(self) -> int: ...
    @property
    def noise_position(self) -> FloatArray: ...
    @property
    def noise_angle(self) -> FloatArray: ...
    @property
    def path_score(self) -> FloatArray: ...
    @property
    def end_score(self) -> FloatArray: ...
    @property
    def kept(self) -> IntArray: ...
    @property
    def dropped(self) -> IntArray: ...
    @property
    def drop_reasons(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...

class Preprocessed:
    @property
    def aligned(self) -> AlignedSet: ...
    @property
    def report(self) -> PreprocessReport: ...
    @property
    def positions(self) -> FloatArray: ...
    @property
    def orientations(self) -> FloatArray: ...

class Smoothed:
    @property
    def demo(self) -> Demonstration: ...
    @property
    def strength_position(self) -> float: ...
    @property
    def strength_orientation(self) -> float: ...
    @property
    def rms_position(self) -> float: ...
    @property
    def rms_angle(self) -> float: ...

def smooth(demo: Demonstration, max_period: float = 1.0) -> Smoothed: ...
def rdp_keypoints(
    demo: Demonstration, eps_position: float = 1e-3, eps_angle: float = 0.01
) -> IntArray: ...
def remove_idle(
    demo: Demonstration, idle_position: float = 1e-5, idle_angle: float = 1e-5
) -> Demonstration: ...
def resample(
    demo: Demonstration,
    n: int = 1500,
    keypoints: ArrayLike | None = None,
    angle_scale: float = 0.1,
) -> Demonstration: ...
def dtw(a: ArrayLike, b: ArrayLike, band: int = -1) -> tuple[float, IntArray]: ...
def align(
    demos: Sequence[Demonstration],
    reference: AlignmentReference = ...,
    band: int = -1,
) -> tuple[AlignedSet, FloatArray, int]: ...
def preprocess(
    demos: Sequence[Demonstration], options: PreprocessOptions | None = None
) -> Preprocessed: ...
# ---------------------------------------------------------------- end preprocessing

# ---------------------------------------------------------------- robot (bind_robot.cpp)

class IkStatus(enum.Enum):
    Converged = 0
    MaxIterations = 1
    JointLimits = 2
    Unreachable = 3
    Discontinuity = 4
    SolverError = 5

class IkResult:
    @property
    def q(self) -> FloatArray: ...  # (dof,)
    @property
    def status(self) -> IkStatus: ...
    @property
    def position_error(self) -> float: ...
    @property
    def orientation_error(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    def ok(self) -> bool: ...
    def __bool__(self) -> bool: ...

class PathIkResult:
    @property
    def q(self) -> FloatArray: ...  # (N, dof)
    @property
    def status(self) -> list[IkStatus]: ...
    @property
    def converged(self) -> npt.NDArray[np.bool_]: ...  # (N,)
    @property
    def position_error(self) -> FloatArray: ...  # (N,)
    @property
    def orientation_error(self) -> FloatArray: ...  # (N,)
    @property
    def first_failure(self) -> int: ...  # -1 if none
    @property
    def max_joint_step(self) -> float: ...
    def ok(self) -> bool: ...
    def __bool__(self) -> bool: ...
    def __len__(self) -> int: ...

class Robot:
    @staticmethod
    def from_urdf_file(path: str, base_link: str = "base_link", tip_link: str = "tcp") -> Robot: ...
    @staticmethod
    def from_urdf_string(xml: str, base_link: str = "base_link", tip_link: str = "tcp") -> Robot: ...
    def __copy__(self) -> Robot: ...
    def __deepcopy__(self, memo: dict[Any, Any]) -> Robot: ...
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def lower_limits(self) -> FloatArray: ...
    @property
    def upper_limits(self) -> FloatArray: ...
    @property
    def velocity_limits(self) -> FloatArray: ...
    @property
    def reach(self) -> float: ...
    @property
    def base_pose(self) -> FloatArray: ...  # (7,) x, y, z, qx, qy, qz, qw
    @base_pose.setter
    def base_pose(self, pose: ArrayLike) -> None: ...
    def nominal_configuration(self) -> FloatArray: ...
    def forward_kinematics(self, q: ArrayLike) -> FloatArray: ...  # (dof,) -> (7,); (N, dof) -> (N, 7)
    def inverse_kinematics(
        self,
        target: ArrayLike,
        seed: Optional[ArrayLike] = None,
        *,
        position_tolerance: float = 1e-7,
        orientation_tolerance: float = 1e-6,
        max_iterations: int = 200,
        restarts: int = 20,
        orientation_weight: float = 1.0,
        max_joint_step: float = 0.35,
        rng_seed: int = 0,
    ) -> IkResult: ...
    def inverse_kinematics_path(
        self,
        waypoints: ArrayLike,
        seed: Optional[ArrayLike] = None,
        *,
        position_tolerance: float = 1e-7,
        orientation_tolerance: float = 1e-6,
        max_iterations: int = 200,
        restarts: int = 20,
        orientation_weight: float = 1.0,
        max_joint_step: float = 0.35,
        rng_seed: int = 0,
    ) -> PathIkResult: ...
    def collision_shapes(self) -> list[dict[str, Any]]: ...  # link, kind, size (3,), origin (7,)
    def collision_links(self) -> list[str]: ...
    def link_poses(self, q: ArrayLike) -> FloatArray: ...  # (L, 7)

def time_parameterize(
    q: ArrayLike,
    velocity_limits: ArrayLike,
    acceleration_limits: ArrayLike,
    velocity_scale: float = 1.0,
) -> FloatArray: ...

class Trajectory:
    @property
    def time(self) -> FloatArray: ...  # (N,)
    @property
    def positions(self) -> FloatArray: ...  # (N, dof)
    @property
    def velocities(self) -> FloatArray: ...
    @property
    def accelerations(self) -> FloatArray: ...

def timed_trajectory(
    q: ArrayLike,
    velocity_limits: ArrayLike,
    acceleration_limits: ArrayLike,
    velocity_scale: float = 1.0,
) -> Trajectory: ...

# ---------------------------------------------------------------- end robot

# ---------------------------------------------------------------- scene and volume
class OrientedBox:
    name: str
    def __init__(self, name: str, size: ArrayLike, pose: ArrayLike) -> None: ...
    @property
    def size(self) -> FloatArray: ...
    @size.setter
    def size(self, value: ArrayLike) -> None: ...
    @property
    def pose(self) -> FloatArray: ...
    @pose.setter
    def pose(self, value: ArrayLike) -> None: ...
    def volume(self) -> float: ...

def intersection_volume(a: OrientedBox, b: OrientedBox) -> float: ...
def volumetric_difference(desired: OrientedBox, placed: OrientedBox) -> float: ...
def volumetric_threshold(tile_size: ArrayLike) -> float: ...

class Collision:
    @property
    def waypoint(self) -> int: ...
    @property
    def fraction(self) -> float: ...
    @property
    def body(self) -> str: ...
    @property
    def obstacle(self) -> str: ...

class SweepReport:
    @property
    def collision_free(self) -> bool: ...
    @property
    def first(self) -> Collision | None: ...
    @property
    def colliding_waypoints(self) -> IntArray: ...
    @property
    def min_distance(self) -> float: ...
    def __bool__(self) -> bool: ...

class Scene:
    contact_tolerance: float
    resolution: float
    def __init__(self) -> None: ...
    def __copy__(self) -> Scene: ...
    def __deepcopy__(self, memo: dict[Any, Any]) -> Scene: ...
    def add_obstacle(self, box: OrientedBox) -> None: ...
    def add_obstacles(self, boxes: Sequence[OrientedBox]) -> None: ...
    @property
    def obstacles(self) -> list[OrientedBox]: ...
    def set_carried(self, component_in_tool_frame: OrientedBox) -> None: ...
    @property
    def carried(self) -> OrientedBox | None: ...
    def clear_carried(self) -> None: ...
    def set_robot(self, robot: Robot) -> None: ...
    @property
    def has_robot(self) -> bool: ...
    def clear_robot(self) -> None: ...
    def check_pose(self, tool_pose: ArrayLike) -> Collision | None: ...
    def check_configuration(self, q: ArrayLike) -> Collision | None: ...
    def sweep_poses(self, tool_path: ArrayLike, continuous: bool = True,
                    measure_distance: bool = True) -> SweepReport: ...
    def sweep_joints(self, q_path: ArrayLike, continuous: bool = True,
                     measure_distance: bool = True) -> SweepReport: ...
    def distance(self, tool_pose: ArrayLike) -> float: ...
    def distance_configuration(self, q: ArrayLike) -> float: ...
# ---------------------------------------------------------------- end scene and volume
# ---- cylinder / orientation (bind_cylinder.cpp, bind_orientation.cpp) -------------------------

from typing import Union, overload

F64 = npt.NDArray[np.float64]

class GeneralizedCylinder:
    @staticmethod
    def encode(
        positions: Union[ArrayLike, Sequence[ArrayLike], Any],
        orientations: Optional[ArrayLike] = None,
        minimum_radius: float = 1e-3,
        boundary_samples: int = 64,
        tangent_span: float = 5e-3,
    ) -> GeneralizedCylinder: ...
    @property
    def sections(self) -> int: ...
    @property
    def axis(self) -> F64: ...
    @property
    def areas(self) -> F64: ...
    @property
    def minimum_radius(self) -> float: ...
    @property
    def positions(self) -> F64: ...
    @property
    def orientations(self) -> Optional[F64]: ...
    def __len__(self) -> int: ...
    def frame(self, s: int) -> F64: ...
    def frames(self) -> F64: ...
    @overload
    def boundary_radius(self, s: int, angle: float) -> float: ...
    @overload
    def boundary_radius(self, s: int, angle: ArrayLike) -> F64: ...
    def boundary_point(self, s: int, angle: float) -> F64: ...
    def area(self, s: int) -> float: ...
    def degenerate(self, s: int) -> bool: ...
    def local(self, s: int, p: ArrayLike) -> F64: ...
    def contains(self, p: ArrayLike) -> Union[bool, npt.NDArray[np.bool_]]: ...
    def section_of(self, p: ArrayLike) -> Optional[int]: ...
    def nearest_section(self, p: ArrayLike) -> int: ...
    def sample(self, s: int, seed: int = 0) -> F64: ...
    def mesh(self, boundary_samples: int = 64) -> F64: ...

class Reproduction:
    @property
    def positions(self) -> F64: ...
    similarity_ratio: float
    start_section: int
    def __len__(self) -> int: ...

def reproduce(
    gc: GeneralizedCylinder,
    p0: ArrayLike,
    start: int = 0,
    first_waypoint: Optional[ArrayLike] = None,
) -> Reproduction: ...
def average_quaternion(q: ArrayLike, weights: Optional[ArrayLike] = None) -> F64: ...
def insertion_point(gc: GeneralizedCylinder, begin: float = 0.05, end: float = 0.95) -> int: ...

class CriticalPolicy(enum.Enum):
    Single = 0
    NearPlane = 1
    EverySection = 2

class CriticalOrientations:
    def __init__(self, indices: Sequence[int], orientations: ArrayLike, insertion: int = -1) -> None: ...
    @property
    def indices(self) -> npt.NDArray[np.int64]: ...
    @property
    def orientations(self) -> F64: ...
    insertion: int
    def __len__(self) -> int: ...

def critical_orientations(
    gc: GeneralizedCylinder,
    policy: CriticalPolicy = CriticalPolicy.Single,
    k: int = 0,
    plane_point: ArrayLike = ...,
    plane_normal: ArrayLike = ...,
    component_half_diagonal: float = 0.0,
    window_begin: float = 0.05,
    window_end: float = 0.95,
    trajectory: Optional[Union[ArrayLike, Reproduction]] = None,
) -> CriticalOrientations: ...
def orientation_profile(
    n: int, start: ArrayLike, critical: CriticalOrientations, final: ArrayLike
) -> F64: ...

# ---- end cylinder / orientation ----------------------------------------------------------------

# ---- planner (bind_planner.cpp) ---------------------------------------------------------------
class Method(enum.Enum):
    GC = 0
    GCO = 1
    GCT = 2
    GCOT = 3

class StartCase(enum.Enum):
    InsideCylinder = 0
    Coplanar = 1
    Outside = 2

class PlanStatus(enum.Enum):
    Ok = 0
    IkFailed = 1
    Collision = 2

class PlannerOptions:
    method: Method
    policy: CriticalPolicy
    k: int
    plane_point: FloatArray
    plane_normal: FloatArray
    component_half_diagonal: float
    insertion_window: tuple[float, float]
    insertion_before_plane: bool
    minimum_radius: float
    coplanar_tolerance: float
    connection_spacing: float
    guide: int
    shift_ratio: float
    follow_guide: bool
    anchor_goal: bool
    anchor_length: float
    anchor_hold: float
    seat_symmetry: int
    validate: bool
    continuous: bool
    seed: int
    ik_position_tolerance: float
    ik_orientation_tolerance: float
    ik_max_iterations: int
    ik_restarts: int
    max_joint_step: float
    def __init__(self, **kwargs: Any) -> None: ...

class StageTimes:
    encode_ms: float
    reproduce_ms: float
    orientation_ms: float
    ik_ms: float
    validation_ms: float
    @property
    def plan_ms(self) -> float: ...
    def as_dict(self) -> dict[str, float]: ...

class Plan:
    status: PlanStatus
    method: Method
    start_case: StartCase
    poses: FloatArray
    joints: FloatArray
    ik_status: list[IkStatus]
    first_ik_failure: int
    insertion: int
    critical_indices: npt.NDArray[np.int64]
    similarity_ratio: float
    first_section: int
    connection: int
    collision: SweepReport
    times: StageTimes
    cylinder: Optional[GeneralizedCylinder]

class Planner:
    def __init__(self, robot: Robot, scene: Scene) -> None: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def scene(self) -> Scene: ...
    def plan(self, demonstrations: AlignedSet, start: ArrayLike, target: ArrayLike,
             options: PlannerOptions = ..., seed_q: Optional[ArrayLike] = None) -> Plan: ...
    def plan_from_joints(self, demonstrations: AlignedSet, start_q: ArrayLike, target: ArrayLike,
                         options: PlannerOptions = ...) -> Plan: ...

def translate_to_target(demonstrations: AlignedSet, target: ArrayLike) -> AlignedSet: ...
def connect_start(demonstrations: AlignedSet, start: ArrayLike, spacing: float) -> AlignedSet: ...
# ---- end planner ------------------------------------------------------------------------------
