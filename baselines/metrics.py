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
