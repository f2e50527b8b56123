"""Tolerance tests that mean what they print.

A value the file writes exactly at a documented tolerance (say weights 0.333 + 0.333 + 0.333 summing
to 0.999 against "1 ± 0.001") passes, whatever float rounding did to the sum: a comparison fails
only when the value lies beyond the limit by more than rounding could explain (``SLACK``, relative
to the magnitudes compared). Files write at most about 10 decimals, so every genuine excess (at
least 1e-10) still counts.
"""
from __future__ import annotations

import numpy as np

SLACK = 1e-12


def beyond(value, limit, scale=1.0):
    """``value > limit`` beyond float rounding (arrays broadcast; NaN compares False).
    ``scale``: the magnitude of the numbers the value was computed from (default 1)."""
    with np.errstate(invalid="ignore"):
        return value > limit + SLACK * np.maximum(1.0, np.maximum(np.abs(limit), np.abs(scale)))
