"""gco: generalized cylinders with orientation for overhead construction robots.

The compiled core (``gco._core``) computes; this package orchestrates demonstrations,
the PyBullet worksite, human-in-the-loop steps and the experiments.
"""

from ._core import Demonstration, __version__

# Step 1, preprocessing: RDP, idle removal, resampling, DTW alignment.
from ._core import (
    AlignedSet,
    AlignmentReference,
    Preprocessed,
    PreprocessOptions,
    PreprocessReport,
    align,
    dtw,
    preprocess,
    rdp_keypoints,
    remove_idle,
    resample,
)

__all__ = [
    "Demonstration",
    "__version__",
    # preprocessing
    "AlignedSet",
    "AlignmentReference",
    "Preprocessed",
    "PreprocessOptions",
    "PreprocessReport",
    "align",
    "dtw",
    "preprocess",
    "rdp_keypoints",
    "remove_idle",
    "resample",
]
