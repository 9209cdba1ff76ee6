"""SurfSB3VecEnv: the native batch behind stable-baselines3's ``VecEnv`` interface.

SB3 does not accept gymnasium vector envs; this implements its own interface: a done env is
reset within the same ``step_wait`` (SB3's convention), its final observation is in
``infos[i]["terminal_observation"]`` and ``infos[i]["TimeLimit.truncated"]`` is True when the
episode was cut by the time limit rather than terminated. Needs ``pip install .[train]``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from ._common import (
    BOARD_KEYS,
    ResetDraw,
    Settings,
    action_space,
    check_action,
    kick_info,
    observation_space,
)
from .render import render_frame
from .vector import _Batch


def board_dict(row: np.ndarray) -> dict[str, float]:
    """One env's ``info["board"]`` (float64 state after the step) from its row of the batch."""
    return {k: float(v) for k, v in zip(BOARD_KEYS, row, strict=True)}


def reset_info(info: dict[str, Any], i: int, draw: ResetDraw) -> dict[str, Any]:
    """Env i's ``reset_infos`` entry from the batch's info after its reset with ``draw``
    (Z~, warm-up steps, then the kicks of ``KICK_NAMES``)."""
    return {
        "t": float(info["t"][i]),
        "Z": float(info["Z"][i]),
        "warmup_steps": draw[1],
        **kick_info(draw),
        "board": board_dict(info["board"][i]),
    }


class _SubEnv:
    """What ``get_attr`` / ``set_attr`` / ``env_method`` see for env i (there is no Python env
    object per board: the state lives in Rust)."""

    def __init__(self, owner: SurfSB3VecEnv, index: int):
        self._owner = owner
        self.index = index
        self.render_mode = owner._render_mode
        self.settings = owner._batch.settings
        self.obs_scale = owner._batch.facts.obs_scale.copy()
        self.observation_space = observation_space()
        self.action_space = action_space()

    @property
    def target_z(self) -> float:
        return float(self._owner._batch.core.target_z(self.index))

    @property
    def time(self) -> float | None:
        return self._owner._batch.core.time(self.index)

    @property
    def np_random(self) -> np.random.Generator:
        return self._owner._batch.rngs[self.index]

    def render(self) -> np.ndarray:
        b = self._owner._batch
        return render_frame(b.core.points(self.index), b.facts, self.time, b.settings)


class SurfSB3VecEnv(VecEnv):
    """N boards stepped in one Rust call, for stable-baselines3 (``PPO("MlpPolicy", env)``).

    Same keyword arguments as ``surf_env.SurfEnv``. ``seed(s)`` seeds env i with ``s + i`` at the
    next ``reset()``, as SB3's own vec envs do.
    """

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self._render_mode = render_mode
        self._batch: _Batch | None = _Batch(num_envs, Settings.make(**kwargs))
        self._subs = [_SubEnv(self, i) for i in range(self._batch.n)]
        self._actions: np.ndarray | None = None
        self._closed = False
        super().__init__(self._batch.n, observation_space(), action_space())
        self._batch.seed(None)

    # -- VecEnv API ------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        b = self._require()
        for i, s in enumerate(self._seeds):
            if s is not None:
                b.rngs[i] = seeding.np_random(s)[0]
        draws = [b.draw(i, self._options[i] or None) for i in range(self.num_envs)]
        obs, _, _, _, info = b.call(np.zeros(self.num_envs), list(draws))
        self.reset_infos = [reset_info(info, i, draws[i]) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        b = self._require()
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        actions = check_action(self._actions, batch=self.num_envs)
        self._actions = None
        obs, rew, term, trunc, info = b.call(actions, [None] * self.num_envs)
        dones = term | trunc
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            d: dict[str, Any] = {
                "t": float(info["t"][i]),
                "Z": float(info["Z"][i]),
                "T": float(info["T"][i]),
                "early_end_penalty": float(info["early_end_penalty"][i]),
                "board": board_dict(info["board"][i]),
            }
            if info["reason"][i]:
                d["reason"] = info["reason"][i]
            if info["message"][i]:
                d["message"] = info["message"][i]
            if info["traces"] is not None:
                d["Z_trace"] = info["traces"][i]
            if dones[i]:
                d["terminal_observation"] = obs[i].copy()
                d["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            infos.append(d)
        if dones.any():
            resets = [b.draw(i, None) if dones[i] else None for i in range(self.num_envs)]
            # Only the finished envs are reset; the others are not stepped again.
            new_obs, _, _, _, rinfo = b.call(np.zeros(self.num_envs), resets, active=dones)
            for i in np.flatnonzero(dones):
                obs[i] = new_obs[i]
                self.reset_infos[i] = reset_info(rinfo, i, resets[i])
        return obs, rew.astype(np.float32), dones, infos

    def relaxed_snapshot(self) -> bytes:
        """The relaxed flow the envs reset to, as bytes (see ``SurfEnv.relaxed_snapshot``)."""
        return self._require().core.relaxed_snapshot()

    def use_relaxed_snapshot(self, snapshot: bytes) -> None:
        """Resets every env from ``snapshot`` instead of relaxing."""
        self._require().core.use_relaxed_snapshot(snapshot)

    def close(self) -> None:
        self._closed = True
        self._batch = None

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self._subs[i], attr_name) for i in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for i in self._indices(indices):
            setattr(self._subs[i], attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ):
        return [
            getattr(self._subs[i], method_name)(*method_args, **method_kwargs) for i in self._indices(indices)
        ]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self._render_mode != "rgb_array":
            return [None for _ in range(self.num_envs)]
        return [s.render() for s in self._subs]

    # -- helpers ---------------------------------------------------------------------------
    def _indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]

    def _require(self) -> _Batch:
        if self._closed or self._batch is None:
            raise RuntimeError("the vector environment is closed")
        return self._batch
