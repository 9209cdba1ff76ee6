"""The paper's controller as a policy: the ODE control (2.7) for the angle theta and the foot
law (2.13) for T, stepped by the Rust controller (``surf_env._core.OdeLaw`` over
``src/control``: the same ``TSource::Ode`` step the board takes), so that the law has one
implementation.

Per SPH step: T(t) = 0.5 - sigma (theta_hat(t) - min(theta(t), theta_m)) is formed first, then
theta moves by one forward-Euler step of (2.7), with the gains of (2.9)-(2.10) from the poles.
theta(0) is theta_hat at the start of the episode (the Rust controller is armed with theta_hat
at the release). Fed the env's float64 board state (``info["board"]``, whose ``exact`` is
always True) it forms the built-in controller's T bitwise.

Run through an env at ``control_interval=1`` with a warm-up of 0 steps, one thing still
separates it from the built-in ``controller="ode"``: the action map (T is applied to within
one ulp of T - T_lo, see ``action_map``). The SPH flow amplifies that residual, so long runs of
the two part (baselines/README.md has the figures). With a longer interval the policy holds T
for the interval and takes one Euler step of interval length (the paper's controller at a
lower rate).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from surf_env._core import OdeLaw

from .action_map import exact_actions

#: The paper's closed-loop poles of (2.9), the Rust law's default.
PAPER_POLES: tuple[float, float, float] = OdeLaw().poles

__all__ = ["PAPER_POLES", "BoardInputs", "OdeLaw", "OdePolicy", "board_inputs"]


def _column(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


@dataclass
class BoardInputs:
    """What (2.7) and (2.13) read, per env: Z - Z~, Z~, V, theta_hat."""

    z: np.ndarray
    target_z: np.ndarray
    v: np.ndarray
    theta_hat: np.ndarray


def board_inputs(
    obs: np.ndarray, infos: Sequence[Mapping[str, Any]] | Mapping[str, Any] | None, obs_scale: np.ndarray
) -> BoardInputs:
    """The controller's inputs from the env's float64 ``info["board"]`` if given, else from
    the float32 observation unscaled (then Z~ is taken as 0 and Z as Z - Z~: (2.7) only needs
    the difference)."""
    obs = np.asarray(obs, dtype=np.float64).reshape(-1, len(obs_scale))
    n = obs.shape[0]
    if isinstance(infos, Mapping):
        infos = [infos]
    if infos is not None and len(infos) == n and all("board" in i for i in infos):
        return BoardInputs(
            z=np.array([i["board"]["Z"] for i in infos], np.float64),
            target_z=np.array([i["target_z"] for i in infos], np.float64),
            v=np.array([i["board"]["V"] for i in infos], np.float64),
            theta_hat=np.array([i["board"]["theta_hat"] for i in infos], np.float64),
        )
    return BoardInputs(
        z=_column(obs[:, 0] * obs_scale[0]),
        target_z=np.zeros(n),
        v=_column(obs[:, 1] * obs_scale[1]),
        theta_hat=_column(obs[:, 2] * obs_scale[2]),
    )


class OdePolicy:
    """The paper's ODE controller with the stable-baselines3 ``predict`` signature.

    ``predict(obs, state, episode_start, deterministic, infos=None)`` returns
    ``(actions, state)``: actions (N, 1) float64 in [-1, 1] (the exact preimage of T, see
    ``action_map``), state the per-env theta (N,), to be passed back at the next call (SB3's
    recurrent convention). theta restarts from theta_hat where ``episode_start`` is True or
    when ``state`` is None. Pass the env's ``infos`` (a dict, or one per env) to use the
    float64 board state; without them the float32 observation is used (relative error ~6e-8 in
    every input).
    """

    def __init__(
        self,
        law: OdeLaw,
        dt: float,
        t_range: tuple[float, float] = (-1.0, 2.0),
        obs_scale: Sequence[float] | None = None,
    ):
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt (the control interval in seconds) must be finite and > 0, got {dt!r}")
        self.law = law
        self.dt = float(dt)
        self.t_range = (float(t_range[0]), float(t_range[1]))
        self.obs_scale = None if obs_scale is None else np.asarray(obs_scale, np.float64)

    @classmethod
    def for_env(cls, env: Any, **law_overrides: Any) -> OdePolicy:
        """The law of the env's scene (e.g. ``mu=10`` changes it) at the env's control interval."""
        u = getattr(env, "unwrapped", env)
        law = OdeLaw.from_scene_toml(u.facts.info["scene_toml"]).replace(**law_overrides)
        return cls(law, u.settings.control_interval * u.facts.dt, u.settings.t_range, u.obs_scale)

    def _inputs(self, obs: np.ndarray, infos: Any) -> BoardInputs:
        if self.obs_scale is None:
            raise ValueError("OdePolicy needs obs_scale (use OdePolicy.for_env) to read observations")
        return board_inputs(obs, infos, self.obs_scale)

    def _step(self, x: BoardInputs, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """T(t) with theta(t), then theta(t + dt); state is theta (N,)."""
        return self.law.step(_column(state), x.z, x.target_z, x.v, x.theta_hat, self.dt)

    def _initial_state(self, x: BoardInputs) -> np.ndarray:
        return x.theta_hat.copy()

    def predict(
        self,
        observation: np.ndarray,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
        infos: Any = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        obs = np.asarray(observation)
        single = obs.ndim == 1
        x = self._inputs(obs, infos)
        fresh = self._initial_state(x)
        if state is None:
            state = fresh
        else:
            state = np.array(state, dtype=np.float64, copy=True)
            if state.shape != fresh.shape:
                raise ValueError(f"state must have shape {fresh.shape} (one per env), got {state.shape}")
            if episode_start is not None:
                start = np.asarray(episode_start, dtype=bool).reshape(-1)
                state[start] = fresh[start]
        ratios, state = self._step(x, state)
        actions = exact_actions(ratios, self.t_range)
        return (actions[0] if single else actions), state
