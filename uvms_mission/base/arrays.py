"""The array types of the package: what ``numpy`` arrays of each element type are called in hints.

One alias per element type, used by every module (the numeric core and the layers above):
``FloatArray`` (float64), ``IntArray`` (int64), ``BoolArray`` (bool). Shapes and units are
written where each array is declared (``# (m, n + 6)``, ``# [m/s]``).

The records the compiled step reads (:mod:`uvms_mission.simulation.layout`) say which of their
arrays are matrices, with ``FloatMatrix`` and ``IntMatrix`` (to Python the same types): their
numba types derive from these hints (:func:`uvms_mission.base.jit.record_type`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]
FloatMatrix = NDArray[np.float64]  # two-dimensional
IntMatrix = NDArray[np.int64]  # two-dimensional
