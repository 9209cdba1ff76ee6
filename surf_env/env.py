"""SurfEnv: one surfboard on the SPH wave as a gymnasium.Env."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from . import _core
from ._common import (
    OBS_NAMES,
    SceneFacts,
    Settings,
    action_space,
    action_to_ratio,
    draw_reset,
    obs_from_bytes,
    observation_space,
)
from .render import render_frame


class SurfEnv(gym.Env):
    """A surfer keeping a board at a target position Z~ on a wave (Septiawan 2018), in Rust SPH.

    Action: a float32 array of shape (1,) in [-1, 1], mapped linearly to the foot-force ratio T
    of (2.13), ``T = T_lo + (a + 1) / 2 (T_hi - T_lo)`` with ``t_range = (T_lo, T_hi)``
    (default (-1, 2): a = 0 gives T = 0.5, equal feet, and a = -1, +1 give T = -1, 2; the
    paper's controller, run in this env, stays well within it). One action holds for
    ``control_interval`` SPH steps. T is the share of the surfer's weight on the nose foot
    (the -z, upstream end): T > 0.5 pushes the nose down.

    Observation: float32 array of 5 entries, each divided by a scale read from the scene
    (``env.obs_scale``, ``env.obs_names``):
      0 ``z_error``    (Z - Z~) / (half the domain length along the flow)
      1 ``velocity``   dZ/dt / (the inflow speed)
      2 ``theta_hat``  theta^ / (pi/2): the observed angle, negative when the nose is up
      3 ``pitch_rate`` dtheta/dt / pi (rad/s)
      4 ``height``     (Y - Y_release) / (board thickness): centre-of-mass height above its
                       height at the release
    Z, Y are the board's centre of mass along the flow (z) and up (y).

    Reward: minus the mean of |Z - Z~| (metres) over the SPH steps of the interval, so the sum
    of rewards over an episode is -(number of intervals) x the paper's positional error (4.1)
    (exactly so when every interval is full).

    Episode: reset restores the relaxed flow at the release time (cached), draws Z~ uniformly
    from ``target_z_range`` (default the scene's Z~ +- 0.1 m) unless ``target_z`` is fixed, and
    runs a seed-drawn warm-up of 0..``start_jitter_steps`` SPH steps at T = 0.5 (the start
    position / state perturbation). ``reset(options={"target_z": z, "warmup_steps": k})`` fixes
    either. Terminated when the board's centre leaves the domain, capsizes (|theta^| > pi/2) or
    the flow blows up (``info["reason"]`` = "left_domain", "capsized", "blow_up" and
    ``info["message"]`` the Rust message); truncated after ``episode_time`` seconds
    (reason "time_limit"). With ``blowup="raise"`` a blow-up raises ``surf_env.BlowUpError``.

    ``controller="ode"`` runs the paper's ODE controller (2.7)+(2.13) at every SPH step
    (actions are then ignored): the reference policy at the paper's own control rate.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        self._core: Any = None
        self._closed = False
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.settings = Settings.make(**kwargs)
        self._core = _core.Env(*self.settings.core_args())
        self.facts = SceneFacts(self._core.info(), self.settings)
        self.action_space = action_space()
        self.observation_space = observation_space()
        self.obs_scale = self.facts.obs_scale.copy()
        self.obs_names = OBS_NAMES
        self.metadata = dict(self.metadata)
        self.metadata["render_fps"] = max(1, round(1.0 / (self.settings.control_interval * self.facts.dt)))
        self._needs_reset = True
        self._last_info: dict[str, Any] = {}

    # -- gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._check_open()
        target, warmup = draw_reset(self.np_random, self.settings, self.facts, options)
        obs = obs_from_bytes(self._core.reset(target, warmup))
        self._needs_reset = False
        info = {
            "t": float(self._core.time),
            "Z": float(obs[0] * self.obs_scale[0] + target),
            "target_z": target,
            "warmup_steps": warmup,
        }
        self._last_info = info
        return obs, info

    def step(self, action: Any):
        self._check_open()
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before step(): the episode has ended or not started")
        ratio = float(action_to_ratio(action, self.settings.t_range)[0])
        buf, reward, terminated, truncated, info, trace = self._core.step(ratio)
        obs = obs_from_bytes(buf)
        info["target_z"] = float(self._core.target_z)
        if trace is not None:
            info["Z_trace"] = np.asarray(trace, dtype=np.float64)
        if not info["reason"]:
            del info["reason"]
        if not info["message"]:
            del info["message"]
        self._needs_reset = bool(terminated or truncated)
        self._last_info = info
        if info.get("reason") == "blow_up" and self.settings.blowup == "raise":
            raise _core.BlowUpError(info["message"])
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; make the env with render_mode='rgb_array'"
            )
            return None
        self._check_open()
        pts = self._core.points()
        return render_frame(pts, self.facts, self._core.time, self.settings)

    def close(self):
        self._closed = True
        self._core = None

    # -- extras ----------------------------------------------------------------------------
    @property
    def record_trace(self) -> bool:
        return self.settings.record_trace

    def set_record_trace(self, on: bool) -> None:
        """Per-substep Z in ``info["Z_trace"]`` from the next step on."""
        self._check_open()
        self._core.record_trace = bool(on)
        object.__setattr__(self.settings, "record_trace", bool(on))

    def prepare(self) -> None:
        """Relaxes the scene (or loads the cached relaxation) now rather than at the first reset."""
        self._check_open()
        self._core.prepare()

    @property
    def target_z(self) -> float:
        return float(self._core.target_z)

    def _check_open(self) -> None:
        if self._closed or self._core is None:
            raise gym.error.ClosedEnvironmentError("the environment is closed")
