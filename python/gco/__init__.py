"""gco: generalized cylinders with orientation for overhead construction robots.

The compiled core (``gco._core``) computes; this package orchestrates demonstrations,
the PyBullet worksite, human-in-the-loop steps and the experiments.
"""

from ._core import Demonstration, __version__
from ._core import (  # scene: FCL collision checking and the placement metric
    Collision,
    OrientedBox,
    Scene,
    SweepReport,
    intersection_volume,
    volumetric_difference,
    volumetric_threshold,
)

__all__ = [
    "Collision",
    "Demonstration",
    "OrientedBox",
    "Scene",
    "SweepReport",
    "__version__",
    "intersection_volume",
    "volumetric_difference",
    "volumetric_threshold",
]

from ._core import IkResult, IkStatus, PathIkResult, Robot, time_parameterize
__all__ += ["IkResult", "IkStatus", "PathIkResult", "Robot", "time_parameterize"]
