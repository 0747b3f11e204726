# Type stubs for gco._core. Each area keeps its own self-contained section.
from __future__ import annotations

import enum
from typing import Sequence

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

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
