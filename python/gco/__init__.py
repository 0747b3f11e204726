"""gco: generalized cylinders with orientation for overhead construction robots.

The compiled core (``gco._core``) computes; this package orchestrates demonstrations,
the PyBullet worksite, human-in-the-loop steps and the experiments.
"""

from ._core import Demonstration, __version__

# Generalized cylinder and orientation constraint (paper Eq. 1-9).
from ._core import (
    CriticalOrientations,
    CriticalPolicy,
    GeneralizedCylinder,
    Reproduction,
    average_quaternion,
    critical_orientations,
    insertion_point,
    orientation_profile,
    reproduce,
)

__all__ = [
    "Demonstration",
    "__version__",
    # cylinder / orientation
    "CriticalOrientations",
    "CriticalPolicy",
    "GeneralizedCylinder",
    "Reproduction",
    "average_quaternion",
    "critical_orientations",
    "insertion_point",
    "orientation_profile",
    "reproduce",
]
