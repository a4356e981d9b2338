"""The array types of the package: what ``numpy`` arrays of each element type are called in hints.

One alias per element type, used by every module (the numeric core and the layers above):
``FloatArray`` (float64), ``IntArray`` (int64), ``BoolArray`` (bool). Shapes and units are
written where each array is declared (``# (m, n + 6)``, ``# [m/s]``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]
