"""SurfEnv: one surfboard on the SPH wave as a gymnasium.Env."""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym

from . import _core
from ._common import (
    BOARD_KEYS,
    OBS_NAMES,
    SceneFacts,
    Settings,
    action_space,
    check_action,
    draw_reset,
    kick_info,
    observation_space,
)
from .render import HumanWindow, render_frame

__all__ = ["BOARD_KEYS", "SurfEnv"]


class SurfEnv(gym.Env):
    """A surfer keeping a board at a target position Z~ on a wave (Septiawan 2018), in Rust SPH.

    ## Description
    The paper's experiment as an RL task: an SPH flow runs up a slope, a rigid board rides it,
    and the agent sets the foot-force ratio T of (2.13), the share of the surfer's weight W on
    the nose foot (the -z, upstream end; T > 0.5 pushes the nose down). The goal is the paper's:
    keep the board's centre Z at Z~ (positional error (4.1)).

    ## Action Space
    ``Box(-1, 1, (1,), float32)``, mapped linearly to ``t_range = (T_lo, T_hi)``:
    ``T = T_lo + (a + 1) / 2 (T_hi - T_lo)`` (values outside [-1, 1] are clipped first). One
    action holds for ``control_interval`` SPH steps.

    | controller      | the action sets                              | default ``t_range`` |
    |-----------------|----------------------------------------------|---------------------|
    | ``external``    | T itself (a = 0: T = 0.5, equal feet)        | (-1, 2)             |
    | ``ode_residual``| dT added to the paper's controller's T       | (-0.5, 0.5)         |
    | ``ode``         | nothing: the paper's controller (2.7)+(2.13) | -                   |
    | ``none``        | nothing: T = 0.5                             | -                   |

    ## Observation Space
    ``Box(-inf, inf, (5,), float32)``; each entry divided by a scale read from the scene
    (``env.obs_scale``; names in ``env.obs_names``, defined in Rust ``src/rl/observation.rs``):

    | idx | name         | quantity                                | divided by                   |
    |-----|--------------|-----------------------------------------|------------------------------|
    | 0   | ``z_error``  | Z - Z~ (m)                              | half the domain's flow length|
    | 1   | ``velocity`` | dZ/dt (m/s)                             | the inflow speed             |
    | 2   | ``theta_hat``| theta^, negative when the nose is up    | pi/2                         |
    | 3   | ``pitch_rate``| dtheta/dt (rad/s)                      | pi                           |
    | 4   | ``height``   | Y - Y at the episode's start (m)        | the board's thickness        |

    Z, Y: the board's centre of mass along the flow (z) and up (y). ``info["board"]`` has the
    exact float64 state (keys ``BOARD_KEYS``: t, Z, V, theta_hat, omega, Y).

    ## Rewards
    Minus the mean |Z - Z~| (m) over the SPH steps of the interval: an episode's return is
    -(number of intervals) x (4.1), and a step's reward lies in [-worst, 0] (typically -0.01 to
    -0.2), with worst = max(Z~ - z_min, z_max - Z~) the largest error the domain allows.
    An episode terminated early is charged, in its last reward
    (``info["early_end_penalty"]``), the discounted return of staying at an error e for the K
    intervals it did not run: -e (1 - discount^K) / (1 - discount), at most e / (1 - discount)
    (100 e at the default 0.99) whatever the time left; ``discount=1`` charges e K. After
    ``left_domain`` e is the exit error |Z - Z~|; after ``capsized`` or ``blow_up`` it is the
    worst error, so that breaking the flow or turning the board over never pays. Set
    ``discount`` to the agent's gamma.

    ## Starting State
    ``reset`` restores the relaxed flow at the release time (relaxed once, cached in
    ``cache_dir``), draws Z~ ~ U(``target_z_range``) (default the scene's Z~ +- 0.1 m) unless
    ``target_z`` is fixed, and runs a seed-drawn warm-up of U{0..``start_jitter_steps``} SPH
    steps at T = 0.5 in every mode, then kicks the board (the start perturbation, all 0 by
    default): its pose first, Z += U(-``start_offset``, ``start_offset``) m and theta_hat +=
    U(-``start_pitch``, ``start_pitch``) rad about its centre of mass, then dZ/dt +=
    U(-``start_velocity``, ``start_velocity``) m/s and its pitch rate += U(-``start_pitch_rate``,
    ``start_pitch_rate``) rad/s; the controller starts after it.
    ``reset(options={"target_z": z, "warmup_steps": k, "start_velocity": v,
    "start_pitch_rate": w, "start_offset": dz, "start_pitch": dth})`` fixes any of them. A pose
    offset moves the board's points where the flow has not made room for them: keep it to a few
    centimetres and hundredths of a radian, or the first steps push the water hard.

    ## Episode End
    | ``info["reason"]`` | when                                       | flag        |
    |--------------------|--------------------------------------------|-------------|
    | ``left_domain``    | the board's centre leaves the domain       | terminated  |
    | ``capsized``       | abs(theta^) > pi/2                         | terminated  |
    | ``blow_up``        | the flow diverged (``info["message"]``)    | terminated  |
    | ``time_limit``     | ``episode_time`` seconds of control        | truncated   |

    ``gymnasium.make(id, max_episode_steps=N)`` cuts an episode after N actions with
    gymnasium's ``TimeLimit``, the outermost wrapper, which sets ``truncated`` and adds no
    ``info["reason"]`` (the env cannot see that cut; an extra wrapper over it would stop
    ``gymnasium.make_vec`` from using the native vector env). For a cut that says
    ``time_limit``, as ``SurfVectorEnv(max_episode_steps=N)``'s does, give ``episode_time =
    N * control_interval * dt`` instead.

    With ``blowup="raise"`` a blow-up raises ``surf_env.BlowUpError`` instead. Ctrl-C stops a
    running step (or relaxation) within about 0.1 s with ``KeyboardInterrupt``; the env must
    then be reset.

    ## Arguments
    | argument             | default           | meaning                                                  |
    |----------------------|-------------------|----------------------------------------------------------|
    | ``scene``            | ``surf_board_2d`` | built-in scene or .toml path with [board] and [control]  |
    | ``controller``       | ``external``      | see the action table                                     |
    | ``control_interval`` | 20                | SPH steps per action                                     |
    | ``episode_time``     | scene's           | seconds of control (time.end - board.release_time)       |
    | ``t_range``          | see above         | what a = -1 and a = 1 map to                             |
    | ``target_z``         | None (drawn)      | a fixed Z~                                               |
    | ``target_z_range``   | scene Z~ +- 0.1   | where Z~ is drawn from                                   |
    | ``start_jitter_steps``| 40               | the warm-up's upper bound (SPH steps)                    |
    | ``overrides``        | ()                | ``key=value`` scene overrides (TOML syntax)              |
    | ``cache_dir``        | see README        | where relaxed snapshots are cached                       |
    | ``num_threads``      | None (all cores)  | rayon threads of this env (results do not depend on it)  |
    | ``discount``         | 0.99              | the early-end charge's discount (the agent's gamma)      |
    | ``start_velocity``   | 0                 | the largest dZ/dt kick drawn at reset (m/s, <= 5)        |
    | ``start_pitch_rate`` | 0                 | the largest pitch-rate kick drawn at reset (rad/s, <= 10)|
    | ``start_offset``     | 0                 | the largest Z offset drawn at reset (m, <= 0.4)          |
    | ``start_pitch``      | 0                 | the largest theta_hat offset drawn at reset (rad, <= 0.5)|
    | ``record_trace``     | False             | ``info["Z_trace"]``: Z after every SPH step              |
    | ``blowup``           | ``terminate``     | or ``raise``                                             |
    | ``render_mode``      | None              | ``rgb_array`` or ``human`` (matplotlib window)           |

    Envs pickle and ``copy.copy``/``copy.deepcopy`` by their settings and state: the copy is
    independent and continues bitwise as the original.

    ## Version History
    - v0: the paper's scenes (Surf2D, Surf2DStable, Surf3D, SurfPaper3D).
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
        self._core = _core.Env(self.settings.core_spec())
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
        draw = draw_reset(self.np_random, self.settings, self.facts, options)
        target, warmup = draw[0], draw[1]
        obs = self._core.reset(*draw)
        self._needs_reset = False
        # Z from the float32 observation would lose digits: the board's float64 state has it.
        board = self._board_state()
        info = {
            "t": board["t"],
            "Z": board["Z"],
            "target_z": target,
            "warmup_steps": warmup,
            **kick_info(draw),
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
        a = float(check_action(action)[0])
        try:
            obs, reward, terminated, truncated, info, trace = self._core.step(a)
        except KeyboardInterrupt:
            # The native env ended the episode it was stepping: say so as before a reset.
            self._needs_reset = True
            raise
        if trace is not None:
            info["Z_trace"] = trace
        if not info["reason"]:
            del info["reason"]
        if not info["message"]:
            del info["message"]
        if info.get("reason") != "blow_up":  # a blown-up step leaves no state to read
            info["board"] = self._board_state()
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

    def _board_state(self) -> dict[str, Any]:
        """``info["board"]``: the board's exact float64 state from Rust (``exact`` is always True;
        it stays for callers that check it)."""
        values = (float(x) for x in self._core.board_state())
        state: dict[str, Any] = dict(zip(BOARD_KEYS, values, strict=True))
        state["exact"] = True
        return state

    # -- copies ----------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        # The native env pickles by its spec and state; a window does not travel.
        state = self.__dict__.copy()
        state["_window"] = None
        return state

    def __copy__(self) -> SurfEnv:
        # A shallow copy sharing one simulation would step both envs at once: copy it all.
        return copy.deepcopy(self)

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

    def relaxed_snapshot(self) -> bytes:
        """The relaxed flow every reset starts from (relaxing or reading the cache the first
        time), as bytes for another process's :meth:`use_relaxed_snapshot` (e.g. through a
        cluster's object store, so that workers do not relax the scene again)."""
        self._check_open()
        return self._core.relaxed_snapshot()

    def use_relaxed_snapshot(self, snapshot: bytes) -> None:
        """Starts resets from ``snapshot`` (:meth:`relaxed_snapshot` of an env of the same
        scene) instead of relaxing; a ValueError if it is not one of this scene's physics."""
        self._check_open()
        self._core.use_relaxed_snapshot(snapshot)

    @property
    def target_z(self) -> float:
        return float(self._core.target_z)

    def _check_open(self) -> None:
        if self._closed or self._core is None:
            raise gym.error.ClosedEnvironmentError("the environment is closed")
