"""SurfVectorEnv: N boards owned by Rust and stepped in one call (rayon), as a gymnasium VectorEnv."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._common import (
    BOARD_KEYS,
    KICK_NAMES,
    LIMITS,
    OBS_NAMES,
    ResetDraw,
    SceneFacts,
    Settings,
    action_space,
    check_action,
    check_int,
    draw_reset,
    observation_space,
)
from .render import render_frame


class _Batch:
    """The native batch and the per-env random generators, shared by the gymnasium and SB3 fronts."""

    def __init__(self, num_envs: int, settings: Settings):
        self.n = check_int("num_envs", num_envs, 1, LIMITS["num_envs"])
        self.settings = settings
        self.core = _core.VecEnv(settings.core_spec(), self.n)
        self.facts = SceneFacts(self.core.info(), settings)
        self.rngs: list[np.random.Generator] = [seeding.np_random(None)[0] for _ in range(self.n)]
        self.options: list[dict[str, Any] | None] = [None] * self.n

    def seed(self, seed: int | Sequence[int | None] | None) -> None:
        """Env i gets seed + i (an int), seeds[i] (a list), or fresh entropy (None)."""
        if seed is None:
            seeds: list[int | None] = [None] * self.n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(self.n)]
        else:
            seeds = list(seed)
            if len(seeds) != self.n:
                raise ValueError(f"expected {self.n} seeds, got {len(seeds)}")
        for i, s in enumerate(seeds):
            self.rngs[i] = seeding.np_random(s)[0]

    def draw(self, i: int, options: dict[str, Any] | None) -> ResetDraw:
        return draw_reset(self.rngs[i], self.settings, self.facts, options)

    def call(
        self,
        actions: np.ndarray,
        resets: list[ResetDraw | None],
        active: Sequence[bool] | None = None,
    ):
        """Steps env i with the action a = actions[i] (mapped onto T by Rust), or resets it if
        resets[i] is given; with ``active``, envs whose flag is False and that are not reset
        are left untouched."""
        r = self.core.step(
            np.ascontiguousarray(actions, dtype=np.float64),
            resets,
            None if active is None else [bool(a) for a in active],
        )
        info = dict(r.info)
        info["reason"] = np.array(info["reason"], dtype=object)
        info["message"] = np.array(info["message"], dtype=object)
        info["traces"] = r.trace
        info["board"] = self.core.board_states()
        return r.obs, r.reward, r.terminated, r.truncated, info

    def target_z(self) -> np.ndarray:
        return np.array([self.core.target_z(i) for i in range(self.n)], np.float64)


class SurfVectorEnv(VectorEnv):
    """N independent ``SurfEnv`` episodes held in Rust, stepped in one call in parallel.

    Same constructor arguments as ``SurfEnv`` plus ``num_envs``. Env i of
    ``reset(seed=s)`` is seeded with ``s + i``, so it follows exactly the trajectory of a
    ``SurfEnv`` reset with ``seed=s + i`` and given the same actions (bitwise).

    Autoreset: ``AutoresetMode.NEXT_STEP`` (gymnasium 1.x's default). The step at which env i's
    episode ends returns its final observation with terminated/truncated set; on the next
    ``step`` env i is reset instead of stepped (its action is ignored), returning the first
    observation of the new episode with reward 0 and both flags False
    (``infos["reason"][i] == "reset"``).

    ``infos`` holds arrays (with gymnasium's ``_key`` masks): ``t``, ``Z``, ``T`` (mean T of the
    interval, NaN on an autoreset step), ``target_z``, ``substeps``, ``early_end_penalty``,
    ``reason`` and ``message`` (masked True only where an env has one, as ``SurfEnv`` puts them
    in ``info`` only then), and
    ``Z_trace`` (an object array of per-substep Z) with ``record_trace=True``, and ``board``: a
    dict of float64 arrays, one per key of ``BOARD_KEYS`` (the exact Rust state of each board
    after the step, as ``SurfEnv``'s ``info["board"]``).

    ``max_episode_steps`` (as ``gymnasium.make_vec`` passes it) truncates each env after that
    many actions, as gymnasium's ``TimeLimit`` does for ``SurfEnv`` (reason ``time_limit``).
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP, "render_fps": 25}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, **kwargs: Any):
        self._batch: _Batch | None = None
        self.closed = False
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        limit = kwargs.pop("max_episode_steps", None)
        self.max_episode_steps = None if limit is None else check_int("max_episode_steps", limit, 1, 2**62)
        self.settings = Settings.make(**kwargs)
        self._batch = _Batch(num_envs, self.settings)
        self.num_envs = self._batch.n
        self.render_mode = render_mode
        self.facts = self._batch.facts
        self.single_action_space = action_space()
        self.single_observation_space = observation_space()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.obs_scale = self.facts.obs_scale.copy()
        self.obs_names = OBS_NAMES
        self.metadata = dict(self.metadata)
        self._started = False
        self._interrupted = False
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)  # actions since each env's reset

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        self._check_open()
        if seed is not None:
            self._batch.seed(seed)
        elif not self._started:
            self._batch.seed(None)
        draws = [self._batch.draw(i, options) for i in range(self.num_envs)]
        obs, _, _, _, info = self._batch.call(np.zeros(self.num_envs), list(draws))
        self._started = True
        self._interrupted = False
        self._autoreset[:] = False
        self._elapsed[:] = 0
        infos = self._infos(info, reset=True)
        for k, (name, dtype) in enumerate(
            (("warmup_steps", np.int64), *((name, np.float64) for name in KICK_NAMES))
        ):
            infos[name] = np.array([d[k + 1] for d in draws], dtype)
            infos[f"_{name}"] = np.ones(self.num_envs, np.bool_)
        return obs, infos

    def step(self, actions: Any):
        self._check_open()
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        if self._interrupted:
            raise gym.error.ResetNeeded("call reset() before step(): the last step was interrupted")
        actions = check_action(actions, batch=self.num_envs)
        resets: list[ResetDraw | None] = [
            self._batch.draw(i, None) if self._autoreset[i] else None for i in range(self.num_envs)
        ]
        try:
            obs, rew, term, trunc, info = self._batch.call(actions, resets)
        except KeyboardInterrupt:
            # The native batch ended every episode it was stepping: say so as before a reset.
            self._interrupted = True
            raise
        stepped = ~self._autoreset
        self._elapsed = np.where(stepped, self._elapsed + 1, 0)
        if self.max_episode_steps is not None:
            cut = stepped & ~term & ~trunc & (self._elapsed >= self.max_episode_steps)
            trunc = trunc | cut
            info["reason"][cut] = "time_limit"
        self._autoreset = term | trunc
        blown = info["reason"] == "blow_up"
        if self.settings.blowup == "raise" and blown.any():
            i = int(np.flatnonzero(blown)[0])
            raise _core.BlowUpError(f"env {i}: {info['message'][i]}")
        return obs, rew, term, trunc, self._infos(info)

    def _infos(self, info: dict[str, Any], reset: bool = False) -> dict[str, Any]:
        out: dict[str, Any] = {}
        ones = np.ones(self.num_envs, np.bool_)
        keys = ["t", "Z", "target_z"]
        if not reset:
            keys += ["T", "substeps", "early_end_penalty"]
        for k in keys:
            out[k] = info[k]
            out["_" + k] = ones.copy()
        if not reset:
            for k in ("reason", "message"):
                out[k] = info[k]
                out["_" + k] = info[k] != ""
        out["board"] = {k: info["board"][:, j].copy() for j, k in enumerate(BOARD_KEYS)}
        out["_board"] = ones.copy()
        if not reset and info["traces"] is not None:
            tr = np.empty(self.num_envs, dtype=object)
            for i, t in enumerate(info["traces"]):
                tr[i] = np.asarray(t, np.float64)
            out["Z_trace"] = tr
            out["_Z_trace"] = ones.copy()
        return out

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        self._check_open()
        return tuple(self.render_env(i) for i in range(self.num_envs))

    def render_env(self, i: int) -> np.ndarray:
        """The side-view frame of env i."""
        self._check_open()
        i = check_int("render_env index", i, 0, self.num_envs - 1)
        pts = self._batch.core.points(i)
        t = self._batch.core.time(i)
        return render_frame(pts, self.facts, t, self.settings)

    def set_record_trace(self, on: bool) -> None:
        self._check_open()
        self._batch.core.record_trace = bool(on)

    def relaxed_snapshot(self) -> bytes:
        """The relaxed flow the envs reset to, as bytes (see ``SurfEnv.relaxed_snapshot``)."""
        self._check_open()
        return self._batch.core.relaxed_snapshot()

    def use_relaxed_snapshot(self, snapshot: bytes) -> None:
        """Resets every env from ``snapshot`` instead of relaxing (see
        ``SurfEnv.use_relaxed_snapshot``)."""
        self._check_open()
        self._batch.core.use_relaxed_snapshot(snapshot)

    def __reduce__(self):
        # N simulations live in one native batch whose state has no serialised form; say so
        # rather than let pickle fail on the native object.
        raise TypeError(
            "SurfVectorEnv does not pickle: its simulations live in one native batch. Rebuild one "
            "with the same settings (not the same state) in the other process: "
            "SurfVectorEnv(venv.num_envs, max_episode_steps=venv.max_episode_steps, "
            "**venv.settings.make_kwargs()); a single SurfEnv pickles with its state"
        )

    def close_extras(self, **kwargs: Any) -> None:
        self._batch = None

    def close(self, **kwargs: Any) -> None:
        if self.closed:
            return
        self.close_extras(**kwargs)
        self.closed = True

    def _check_open(self) -> None:
        if self.closed or self._batch is None:
            raise gym.error.ClosedEnvironmentError("the vector environment is closed")
