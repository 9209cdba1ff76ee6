"""T -> action for the env's map T = T_lo + (a + 1) / 2 (T_hi - T_lo) (surf_env.action_to_ratio),
as close to exact as the map allows: the inverse of Rust's ``ActionMap``
(``src/control/action_map.rs``), which owns the map.

Not every float64 T is an image: ``a + 1`` rounds a to the ulp of 1 and the product with
(T_hi - T_lo) / 2 rounds again, so the reachable T - T_lo are a subset of the float64 grid near
T - T_lo. The neighbours of the rounded inverse ``ratio_to_action(T)`` are searched for the
action whose image is nearest T (exactly T when T is reachable, e.g. T = 0.5). Residual
|T_applied - T| <= one ulp of T - T_lo (2.2e-16 for T in [-0.5, 1), the default range);
measured over T = 0.5 + 1.4 sin(k), k < 20,000: max 2.2e-16, max 1.1e-16 for |T| < 0.3 (the
paper's controller's range), mean 5.6e-17 (``tests/test_baselines.py`` checks the bound).
"""

from __future__ import annotations

import numpy as np

from surf_env._core import ActionMap


def exact_action(t: float, t_range: tuple[float, float]) -> float:
    """The float64 action a in [-1, 1] whose image action_to_ratio(a) is nearest t."""
    return float(ActionMap(*t_range).exact_actions(np.array([float(t)]))[0])


def exact_actions(ts: np.ndarray, t_range: tuple[float, float]) -> np.ndarray:
    """exact_action for each T; shape (N, 1), float64 (the env accepts float64 actions)."""
    ts = np.ascontiguousarray(np.ravel(ts), dtype=np.float64)
    return ActionMap(*t_range).exact_actions(ts).reshape(-1, 1)
