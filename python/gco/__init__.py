"""gco: generalized cylinders with orientation for overhead construction robots.

The compiled core (``gco._core``) computes: preprocessing, generalized cylinders, the
orientation constraint, kinematics, collision and planning. This package orchestrates
demonstrations, the PyBullet worksite, human-in-the-loop steps and the experiments.
"""

from . import _core
from ._core import *  # noqa: F401,F403  (the C++ API is the package's API)

from .paths import data_path  # noqa: E402

__version__ = _core.__version__
__all__ = [name for name in dir(_core) if not name.startswith("_")] + ["data_path"]
