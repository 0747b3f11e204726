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

class Preprocessed:
    @property
    def aligned(self) -> AlignedSet: ...
    @property
    def report(self) -> PreprocessReport: ...
    @property
    def positions(self) -> FloatArray: ...
    @property
    def orientations(self) -> FloatArray: ...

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
    def from_urdf_file(path: str, base_link: str = "base_link", tip_link: str = "tool0") -> Robot: ...
    @staticmethod
    def from_urdf_string(xml: str, base_link: str = "base_link", tip_link: str = "tool0") -> Robot: ...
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

# ---------------------------------------------------------------- end robot
