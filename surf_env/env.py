"""SurfEnv: one surfboard on the SPH wave as a gymnasium.Env."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from . import _core
from ._common import (
    BOARD_KEYS,
    OBS_NAMES,
    SceneFacts,
    Settings,
    action_space,
    action_to_ratio,
    draw_reset,
    obs_from_bytes,
    observation_space,
)
from .render import HumanWindow, render_frame

__all__ = ["BOARD_KEYS", "SurfEnv"]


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
    (exactly so when every interval is full). An episode terminated early (left the domain,
    capsized, blew up) is charged, in its last reward, |Z - Z~| at the end for every interval it
    did not run (``info["early_end_penalty"]``): the return is then that of the full-length run
    with the board held at its exit error, and leaving early never pays.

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
    ``controller="ode_residual"`` runs it too and adds the action's value to its T at every
    step: the action maps to a residual dT in ``t_range`` (default (-0.5, 0.5), so a = 0 is the
    paper's controller unchanged), for learned corrections of the paper's law (not the paper's).

    ``info["board"]`` (reset and step): the board's unscaled float64 state at the end of the
    step, for policies that need more than the float32 observation (the ODE policy of
    ``baselines``): ``t`` (simulation time, s), ``Z``, ``Y`` (centre of mass along the flow and
    up, m), ``V`` (dZ/dt, m/s), ``theta_hat`` (rad), ``omega`` (pitch rate, rad/s), and
    ``exact``. With ``exact`` True every entry is the Rust value (the native module provides
    ``Env.board_state()``). Otherwise (today's native module) t is the Rust value, Z too after a
    step (exactly with ``record_trace=True``, else to one rounding), theta_hat, Y and Z at reset
    are computed from the board's float64 outline (round-off, ~1e-16), and V, omega are the
    float32 observation unscaled (relative error ~6e-8).

    ``render_mode="human"`` shows the ``rgb_array`` frame in a matplotlib window, updated at
    every reset, step and render call (headless backends such as ``MPLBACKEND=Agg`` draw it
    off-screen).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 25}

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
        self._window: HumanWindow | None = None

    # -- gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._check_open()
        target, warmup = draw_reset(self.np_random, self.settings, self.facts, options)
        obs = obs_from_bytes(self._core.reset(target, warmup))
        self._needs_reset = False
        # Z from the float32 observation would lose digits: the board's float64 state has it.
        board = self._board_state(obs, None, float(self._core.time), None)
        info = {
            "t": board["t"],
            "Z": board["Z"],
            "target_z": target,
            "warmup_steps": warmup,
            "board": board,
        }
        self._last_info = info
        if self.render_mode == "human":
            self.render()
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
        if info.get("reason") != "blow_up":  # a blown-up step leaves no state to read
            trace_z = info["Z_trace"][-1] if trace else None
            info["board"] = self._board_state(obs, info["Z"], info["t"], trace_z)
        self._needs_reset = bool(terminated or truncated)
        self._last_info = info
        if info.get("reason") == "blow_up" and self.settings.blowup == "raise":
            raise _core.BlowUpError(info["message"])
        if self.render_mode == "human" and "board" in info:
            self.render()
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; make the env with render_mode='rgb_array'"
            )
            return None
        self._check_open()
        pts = self._core.points()
        frame = render_frame(pts, self.facts, self._core.time, self.settings)
        if self.render_mode == "human":
            if self._window is None:
                self._window = HumanWindow(f"surf_env: {self.facts.name}", self.metadata["render_fps"])
            self._window.show(frame)
            return None
        return frame

    def close(self):
        if self._window is not None:
            self._window.close()
            self._window = None
        self._closed = True
        self._core = None

    def _board_state(
        self, obs: np.ndarray, z: float | None, t: float, trace_z: float | None
    ) -> dict[str, Any]:
        """``info["board"]``: the Rust float64 state if the native module exposes it, else
        the closest float64 reconstruction from what it returns (see the class docstring)."""
        exact = getattr(self._core, "board_state", None)
        if exact is not None:
            state = dict(zip(BOARD_KEYS, (float(x) for x in exact()), strict=True))
            state["exact"] = True
            return state
        outline = np.asarray(self._core.points()[2], dtype=np.float64).reshape(4, 2)  # (y, z) corners
        # Corners 0 -> 1 and 3 -> 2 run along the long axis, oriented to +z (render_frame's order).
        axis = (outline[1] - outline[0]) + (outline[2] - outline[3])
        if trace_z is not None:
            z = float(trace_z)
        elif z is None:
            z = float(outline[:, 1].mean())
        return {
            "t": float(t),
            "Z": float(z),
            "V": float(obs[1]) * float(self.obs_scale[1]),
            "theta_hat": float(np.arctan2(axis[0], axis[1])),
            "omega": float(obs[3]) * float(self.obs_scale[3]),
            "Y": float(outline[:, 0].mean()),
            "exact": False,
        }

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
