"""The paper's positional error: (4.1) per run and its mean over the targets (4.2).

Same definitions as the Rust ``src/metrics.rs`` (the ``surf-sim baseline`` table).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

#: The target set Z~ of (4.2).
PAPER_TARGETS = (-0.6, -0.5, -0.4, -0.3, -0.2)


def positional_error(z: Sequence[float] | np.ndarray, target_z: float) -> float:
    """(4.1): the mean of |Z(m tau) - Z~| over the samples m = 0..Upsilon of one run (the Z at
    the start and after every SPH step)."""
    z = np.asarray(z, dtype=np.float64)
    if z.ndim != 1 or z.size == 0:
        raise ValueError(f"z must be a non-empty 1-D trace of positions, got shape {z.shape}")
    if not (np.all(np.isfinite(z)) and math.isfinite(target_z)):
        raise ValueError("z and target_z must be finite")
    return float(np.mean(np.abs(z - target_z)))


def mean_over_targets(errors: Iterable[float]) -> float:
    """(4.2): the mean of the per-target errors (4.1)."""
    e = [float(x) for x in errors]
    if not e:
        raise ValueError("mean_over_targets needs at least one per-target error")
    return sum(e) / len(e)


def positional_error_held(z: Sequence[float] | np.ndarray, target_z: float, samples: int) -> float:
    """(4.1) over a run of ``samples`` samples (``samples - 1`` SPH steps) when the trace ``z``
    stops early: the missing samples take the last |Z - Z~| (the board held where it left).
    Unlike (4.1) over the partial run, this does not reward a run for ending early."""
    z = np.asarray(z, dtype=np.float64)
    positional_error(z, target_z)  # validates the trace
    if samples < z.size:
        raise ValueError(f"samples ({samples}) must be at least the trace length ({z.size})")
    err = np.abs(z - target_z)
    return float((err.sum() + (samples - z.size) * err[-1]) / samples)
