"""The paper's proposal (Sections 4-5) as a second classical baseline: an extra ODE control on
theta~ that nudges the board to Z~.

With a fixed theta~ the stationary point of the linear model (2.8) is Z* = Z~ + (c / a)
(theta~ - theta*), theta* = -mu_0 / mu_actual: off target unless theta~ happens to equal
theta* (Figure 8). Integrating the position error into theta~ removes that offset:

    theta~_dot(t) = k_nudge (Z(t) - Z~),   theta~ kept in [theta~_lo, theta~_hi],

forward Euler at the control rate, after (2.7) has used theta~(t). k_nudge > 0 because c / a <
0: a board downstream of Z~ (Z > Z~) needs theta~ raised. Default k_nudge = 0.3 rad/(m s):
on (2.8) with mu_actual = 20 and the paper's gains for mu = 5 the added pole is -0.46 s^-1,
three times slower than the slowest of (2.8) without it (-1.38), so the nudge does not fight
(2.7); the others move to -5.3 +- 12.0i and -0.90 (``tests/test_baselines.py`` checks these
against the eigenvalues). The clip [-0.10, -0.05] is the paper's theta~ range of Table 1
(values above theta_m = -0.05 are cut by (2.13) anyway) and stops wind-up.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .ode_policy import BoardInputs, OdeLaw, OdePolicy

DEFAULT_NUDGE_GAIN = 0.3
DEFAULT_THETA_TILDE_RANGE = (-0.10, -0.05)


def augmented_matrix(law: OdeLaw, mu_actual: float, k_nudge: float) -> np.ndarray:
    """The linear model (2.8) with mu_v = mu_z = 0 plus theta~ as a fourth state:
    xi = (Z, V, theta, theta~)."""
    a, b, c = law.gains
    return np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, -mu_actual, 0.0],
            [a, b, c, -c],
            [k_nudge, 0.0, 0.0, 0.0],
        ]
    )


class NudgePolicy(OdePolicy):
    """(2.7) + (2.13) with theta~ integrated from the position error (module docstring).
    State: (N, 2) float64, columns theta and theta~; otherwise as ``OdePolicy``."""

    def __init__(
        self,
        law: OdeLaw,
        dt: float,
        t_range: tuple[float, float] = (-1.0, 2.0),
        obs_scale: Sequence[float] | None = None,
        k_nudge: float = DEFAULT_NUDGE_GAIN,
        theta_tilde_range: tuple[float, float] = DEFAULT_THETA_TILDE_RANGE,
    ):
        super().__init__(law, dt, t_range, obs_scale)
        if not (math.isfinite(k_nudge) and k_nudge >= 0.0):
            raise ValueError(f"k_nudge must be finite and >= 0 (rad per m s), got {k_nudge!r}")
        lo, hi = (float(x) for x in theta_tilde_range)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= law.theta_tilde <= hi):
            raise ValueError(
                f"theta_tilde_range must be finite and contain the starting theta~ = {law.theta_tilde}, "
                f"got {theta_tilde_range!r}"
            )
        self.k_nudge = float(k_nudge)
        self.theta_tilde_range = (lo, hi)

    @classmethod
    def for_env(cls, env: Any, k_nudge: float = DEFAULT_NUDGE_GAIN, **law_overrides: Any) -> NudgePolicy:
        base = OdePolicy.for_env(env, **law_overrides)
        return cls(base.law, base.dt, base.t_range, base.obs_scale, k_nudge=k_nudge)

    def _initial_state(self, x: BoardInputs) -> np.ndarray:
        return np.column_stack([x.theta_hat, np.full(len(x.theta_hat), self.law.theta_tilde)])

    def _step(self, x: BoardInputs, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.theta_tilde_range
        theta, tilde = np.ascontiguousarray(state[:, 0]), np.ascontiguousarray(state[:, 1])
        # (2.7) with theta~(t), by the Rust law; then theta~ moves by the nudge.
        ratios, theta = self.law.step(theta, x.z, x.target_z, x.v, x.theta_hat, self.dt, theta_tilde=tilde)
        tilde = np.clip(tilde + self.dt * self.k_nudge * (x.z - x.target_z), lo, hi)
        return ratios, np.column_stack([theta, tilde])
