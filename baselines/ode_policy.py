"""The paper's controller as a policy: the ODE control (2.7) for the angle theta and the foot
law (2.13) for T, integrated exactly as the Rust ``src/control`` does it.

Per SPH step (``src/control/t_source.rs``): T(t) = 0.5 - sigma (theta_hat(t) - min(theta(t),
theta_m)) is formed first, then theta moves by one forward-Euler step of (2.7),
theta(t + dt) = theta(t) + dt (a (Z(t) - Z~) + b (V(t) - V~) + c (theta(t) - theta~)), with the
gains of (2.9)-(2.10) from the poles. theta(0) is theta_hat at the start of the episode (the
Rust controller is armed with theta_hat at the release). The arithmetic is written in the same
order as the Rust, so fed the Rust's float64 Z, V, theta_hat it forms the Rust's T bitwise.

Run through an env at ``control_interval=1`` with a warm-up of 0 steps, two things still
separate it from the built-in ``controller="ode"``: the action map (T is applied to within one
ulp of T - T_lo, see ``action_map``) and, with today's native module, V from the float32
observation (``info["board"]["exact"]`` is False). The SPH flow amplifies any difference:
measured on the inviscid 2D scene, T agrees to 3e-14 over the first 500 steps, 1e-11 at 1000
and the runs part after ~2000 steps (0.36 s); baselines/README.md has the figures with an
exact board state. With a longer interval the policy holds T for the interval and takes one
Euler step of interval length (the paper's controller at a lower rate).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .action_map import exact_actions

#: The paper's closed-loop poles of (2.9).
PAPER_POLES = (-3.0, -4.0, -5.0)


def _finite(name: str, x: float) -> float:
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x!r}")
    return x


@dataclass(frozen=True)
class OdeLaw:
    """(2.7) and (2.13) with their parameters; gains a, b, c from the poles as in
    ``OdeGains::from_poles`` (Vieta: c = s1, b = s2 / mu, a = -s3 / mu)."""

    mu: float = 5.0
    theta_tilde: float = -0.07
    poles: tuple[float, float, float] = PAPER_POLES
    sigma: float = 10.0
    theta_max: float = -0.05
    target_v: float = 0.0

    def __post_init__(self):
        mu = _finite("mu", self.mu)
        if mu == 0.0:
            raise ValueError("mu must be != 0, got 0")
        if len(self.poles) != 3:
            raise ValueError(f"poles must be three numbers, got {self.poles!r}")
        for p in self.poles:
            if not (math.isfinite(p) and p < 0.0):
                raise ValueError(f"each pole must be finite and < 0 (a stable closed loop), got {p!r}")
        _finite("theta_tilde", self.theta_tilde)
        if not (math.isfinite(self.sigma) and self.sigma >= 0.0):
            raise ValueError(f"sigma must be finite and >= 0, got {self.sigma!r}")
        _finite("theta_max", self.theta_max)
        _finite("target_v", self.target_v)

    @property
    def gains(self) -> tuple[float, float, float]:
        p1, p2, p3 = (float(p) for p in self.poles)
        s1 = p1 + p2 + p3
        s2 = p1 * p2 + p1 * p3 + p2 * p3
        s3 = p1 * p2 * p3
        return -s3 / self.mu, s2 / self.mu, s1

    def ratio(self, theta_hat: float, theta: float) -> float:
        """(2.13), not clipped."""
        return 0.5 - self.sigma * (theta_hat - min(theta, self.theta_max))

    def theta_dot(self, z: float, v: float, theta: float, target_z: float, theta_tilde: float) -> float:
        """(2.7); theta~ is an argument so that the nudging policy can move it."""
        a, b, c = self.gains
        return a * (z - target_z) + b * (v - self.target_v) + c * (theta - theta_tilde)

    @staticmethod
    def from_scene_toml(text: str) -> OdeLaw:
        """The law of a scene's ``[control]`` section."""
        c = tomllib.loads(text).get("control")
        if c is None:
            raise ValueError("the scene has no [control] section")
        return OdeLaw(
            mu=float(c["mu"]),
            theta_tilde=float(c["theta_tilde"]),
            poles=tuple(float(p) for p in c.get("poles", PAPER_POLES)),
            sigma=float(c["sigma"]),
            theta_max=float(c["theta_max"]),
            target_v=float(c.get("target_v", 0.0)),
        )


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
        z=obs[:, 0] * obs_scale[0],
        target_z=np.zeros(n),
        v=obs[:, 1] * obs_scale[1],
        theta_hat=obs[:, 2] * obs_scale[2],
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
        law = OdeLaw.from_scene_toml(u.facts.info["scene_toml"])
        law = replace(law, **law_overrides)
        return cls(law, u.settings.control_interval * u.facts.dt, u.settings.t_range, u.obs_scale)

    def _inputs(self, obs: np.ndarray, infos: Any) -> BoardInputs:
        if self.obs_scale is None:
            raise ValueError("OdePolicy needs obs_scale (use OdePolicy.for_env) to read observations")
        return board_inputs(obs, infos, self.obs_scale)

    def _step(self, x: BoardInputs, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """T(t) with theta(t), then theta(t + dt); state is theta (N,)."""
        law, dt = self.law, self.dt
        theta = state
        ratios = np.empty(len(theta))
        new = np.empty(len(theta))
        for i in range(len(theta)):
            th = float(theta[i])
            ratios[i] = law.ratio(float(x.theta_hat[i]), th)
            dot = law.theta_dot(float(x.z[i]), float(x.v[i]), th, float(x.target_z[i]), law.theta_tilde)
            new[i] = th + dt * dot
        return ratios, new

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
