"""gco: generalized cylinders with orientation for overhead construction robots.

The compiled core (``gco._core``) computes; this package orchestrates demonstrations,
the PyBullet worksite, human-in-the-loop steps and the experiments.
"""

from ._core import Demonstration, __version__
from ._core import IkResult, IkStatus, PathIkResult, Robot, time_parameterize

__all__ = ["Demonstration", "__version__"]
__all__ += ["IkResult", "IkStatus", "PathIkResult", "Robot", "time_parameterize"]
