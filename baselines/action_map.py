"""T -> action for the env's map T = T_lo + (a + 1) / 2 (T_hi - T_lo) (surf_env.action_to_ratio),
as close to exact as the map allows.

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

from surf_env import action_to_ratio, ratio_to_action

#: How many ulps either side of the rounded inverse are tried.
SEARCH_ULPS = 4


def _image(a: float, t_range: tuple[float, float]) -> float:
    return float(action_to_ratio(np.array([a]), t_range)[0])


def exact_action(t: float, t_range: tuple[float, float]) -> float:
    """The float64 action a in [-1, 1] whose image action_to_ratio(a) is nearest t."""
    lo, hi = t_range
    if not lo <= t <= hi:
        # Outside the range the env clips: the ends are exact.
        return -1.0 if t < lo else 1.0
    a0 = float(ratio_to_action(t, t_range))
    best, best_err = a0, abs(_image(a0, t_range) - t)
    for direction in (np.inf, -np.inf):
        a = a0
        for _ in range(SEARCH_ULPS):
            if best_err == 0.0:
                return best
            a = float(np.nextafter(a, direction))
            if not -1.0 <= a <= 1.0:
                break
            err = abs(_image(a, t_range) - t)
            if err < best_err:
                best, best_err = a, err
    return best


def exact_actions(ts: np.ndarray, t_range: tuple[float, float]) -> np.ndarray:
    """exact_action for each T; shape (N, 1), float64 (the env accepts float64 actions)."""
    return np.array([[exact_action(float(t), t_range)] for t in np.ravel(ts)], dtype=np.float64)
