"""What SurfEnv and the vector envs share: settings, the action map, the reset draws, the cache."""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from . import _core

#: Names of the observation entries, in order (defined in Rust: ``src/rl/observation.rs``).
OBS_NAMES: tuple[str, ...] = tuple(_core.OBS_NAMES)

#: The controller modes and what the action does in each (defined in Rust: ``src/rl/spec.rs``).
CONTROLLERS: dict[str, str] = dict(_core.CONTROLLERS)
#: Keys of ``info["board"]``, the board's raw float64 state after the step (see ``SurfEnv``).
BOARD_KEYS: tuple[str, ...] = tuple(_core.BOARD_KEYS)
#: Upper bounds of the integer arguments (Rust's, so that no call can overflow or hang).
LIMITS: dict[str, int] = dict(_core.LIMITS)
#: The numerics profiles an env's ``profile=`` takes (docs/accuracy.md): "robust", the board
#: scenes' default, the accuracy front's choice; "paper", the paper's equations (with the
#: artificial viscosity the scene's ``[numerics.paper]`` table adds).
PROFILES: tuple[str, ...] = ("paper", "robust")
#: The default range of what the action sets: T itself ("external"), or the residual added to
#: the ODE controller's T ("ode_residual"; a = 0 is the paper's controller unchanged). Defined
#: in Rust with the action map (``src/control/action_map.rs``).
DEFAULT_T_RANGE: dict[str, tuple[float, float]] = {k: tuple(v) for k, v in _core.DEFAULT_T_RANGE.items()}

#: The start perturbation's parts, in the order they are drawn: the velocity kicks first (the
#: stream of earlier builds), then the pose (Z offset, theta_hat offset).
KICK_NAMES = ("start_velocity", "start_pitch_rate", "start_offset", "start_pitch")
KICK_UNITS = {"start_velocity": "m/s", "start_pitch_rate": "rad/s", "start_offset": "m", "start_pitch": "rad"}
RESET_OPTIONS = ("target_z", "warmup_steps", *KICK_NAMES)
#: What a reset is given: (Z~, warm-up steps, then one value per KICK_NAMES).
ResetDraw = tuple[float, int, float, float, float, float]


def kick_info(draw: ResetDraw) -> dict[str, float]:
    """The kicks of a reset's ``draw`` by name, as the reset's info shows them."""
    return dict(zip(KICK_NAMES, draw[2:], strict=True))


def build_tag() -> str:
    """Identifies this build of the native module, so that a rebuilt simulator never reuses a
    snapshot relaxed by another build (the scene alone does not say the code is the same)."""
    st = os.stat(_core.__file__)
    digest = hashlib.sha1(f"{_core.__version__}:{st.st_size}:{st.st_mtime_ns}".encode()).hexdigest()[:12]
    return f"v{_core.__version__}-{digest}"


def default_cache_dir() -> Path:
    """Where relaxed snapshots are cached: $SURF_ENV_CACHE_DIR if set (used as is), else
    $XDG_CACHE_HOME/surf_env/<build tag>, else ~/.cache/surf_env/<build tag>."""
    env = os.environ.get("SURF_ENV_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "surf_env" / build_tag()


def check_int(name: str, value: Any, low: int, high: int) -> int:
    """An int (or numpy integer, not a bool) in [low, high], else a ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an int between {low} and {high}, got {value!r}")
    if not low <= int(value) <= high:
        raise ValueError(f"{name} must be between {low} and {high}, got {value!r}")
    return int(value)


def _real(name: str, value: Any) -> float:
    """A real number (not complex, not a bool) as a float, else a ValueError naming it; its
    range is the Rust side's to check."""
    if isinstance(value, (bool, complex, np.complexfloating)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    return float(value)


def check_float(name: str, value: Any) -> float:
    """A finite real number (not complex, not a bool), else a ValueError naming it."""
    x = _real(name, value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def _numbers(name: str, value: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high) of numbers, got {value!r}") from None
    return lo, hi


def _pair(name: str, value: Any) -> tuple[float, float]:
    lo, hi = _numbers(name, value)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ValueError(f"{name} must be finite with low <= high, got {value!r}")
    return lo, hi


def with_profile(profile: str | None, overrides: Sequence[str] = ()) -> tuple[str, ...]:
    """``overrides`` with the setting of ``profile`` (one of :data:`PROFILES`, or None: the
    scene's own) in front, so that an override of one of its keys still applies over it."""
    overrides = tuple(str(o) for o in overrides)
    if profile is None:
        return overrides
    if profile not in PROFILES:
        raise ValueError(f"profile must be one of {PROFILES} or None (the scene's own), got {profile!r}")
    return (f'numerics.profile="{profile}"', *overrides)


@dataclass(frozen=True)
class Settings:
    """The validated constructor arguments of an env (single or vector)."""

    scene: str
    controller: str
    control_interval: int
    episode_time: float | None
    t_range: tuple[float, float]
    target_z: float | None
    target_z_range: tuple[float, float] | None
    start_jitter_steps: int
    #: The scene overrides, a ``profile`` argument's setting first among them.
    overrides: tuple[str, ...]
    cache_dir: Path
    num_threads: int | None
    record_trace: bool
    blowup: str
    discount: float
    start_velocity: float
    start_pitch_rate: float
    start_offset: float
    start_pitch: float

    @staticmethod
    def make(
        scene: str = "surf_board_2d",
        controller: str = "external",
        control_interval: int = 20,
        episode_time: float | None = None,
        t_range: Sequence[float] | None = None,
        target_z: float | None = None,
        target_z_range: Sequence[float] | None = None,
        start_jitter_steps: int = 40,
        overrides: Sequence[str] = (),
        profile: str | None = None,
        cache_dir: str | os.PathLike[str] | None = None,
        num_threads: int | None = None,
        record_trace: bool = False,
        blowup: str = "terminate",
        discount: float = 0.99,
        start_velocity: float = 0.0,
        start_pitch_rate: float = 0.0,
        start_offset: float = 0.0,
        start_pitch: float = 0.0,
    ) -> Settings:
        if not isinstance(scene, str) or not scene:
            raise ValueError(f"scene must be a scene name or a .toml path, got {scene!r}")
        if isinstance(overrides, str):
            overrides = (overrides,)
        overrides = with_profile(profile, overrides)
        cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
        # What reaches Rust is checked there, each value refused with its name and limit: the
        # controller, the interval, the episode time, the threads, the discount and t_range
        # (``_core.Spec``). Python checks only that the reals are real numbers (pyo3 would
        # take a bool for one) and reads the checked values back.
        spec = _core.Spec(
            scene,
            str(cache),
            overrides=list(overrides),
            controller=controller,
            control_interval=control_interval,
            episode_time=None if episode_time is None else _real("episode_time", episode_time),
            record_trace=bool(record_trace),
            num_threads=num_threads,
            discount=_real("discount", discount),
            t_range=None if t_range is None else _numbers("t_range", t_range),
        )
        if target_z is not None:
            target_z = check_float("target_z", target_z)
        tzr = None if target_z_range is None else _pair("target_z_range", target_z_range)
        start_jitter_steps = check_int("start_jitter_steps", start_jitter_steps, 0, LIMITS["warmup_steps"])
        if blowup not in ("terminate", "raise"):
            raise ValueError(f"blowup must be 'terminate' or 'raise', got {blowup!r}")
        kicks = {}
        given = (start_velocity, start_pitch_rate, start_offset, start_pitch)
        for name, value in zip(KICK_NAMES, given, strict=True):
            x = check_float(name, value)
            if not 0.0 <= x <= LIMITS[name]:
                limit = f"[0, {LIMITS[name]}] {KICK_UNITS[name]}"
                raise ValueError(f"{name} must be in {limit} (the largest kick), got {value!r}")
            kicks[name] = x
        return Settings(
            scene=scene,
            controller=spec.controller,
            control_interval=spec.control_interval,
            episode_time=spec.episode_time,
            t_range=spec.t_range,
            target_z=target_z,
            target_z_range=tzr,
            start_jitter_steps=start_jitter_steps,
            overrides=overrides,
            cache_dir=cache,
            num_threads=spec.num_threads,
            record_trace=bool(record_trace),
            blowup=blowup,
            discount=spec.discount,
            **kicks,
        )

    def make_kwargs(self) -> dict[str, Any]:
        """The keyword arguments that make an env of these settings again (a ``profile``
        argument is among the overrides)."""
        kwargs = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        kwargs["cache_dir"] = str(self.cache_dir)
        return kwargs

    def core_spec(self) -> Any:
        """The native ``Spec`` these settings build (the Rust side checks it again)."""
        return _core.Spec(
            self.scene,
            str(self.cache_dir),
            overrides=list(self.overrides),
            controller=self.controller,
            control_interval=self.control_interval,
            episode_time=self.episode_time,
            record_trace=self.record_trace,
            num_threads=self.num_threads,
            discount=self.discount,
            t_range=self.t_range,
        )


class SceneFacts:
    """Scene parameters read from the Rust side (never hard-coded)."""

    def __init__(self, info: Mapping[str, Any], settings: Settings):
        self.info = dict(info)
        self.name: str = info["name"]
        self.dimension: int = int(info["dimension"])
        self.dt: float = float(info["dt"])
        self.obs_scale = np.asarray(info["obs_scale"], dtype=np.float64)
        n = self.dimension
        self.z_min = float(info["domain_min"][n - 1])
        self.z_max = float(info["domain_max"][n - 1])
        self.y_min = float(info["domain_min"][n - 2])
        self.y_max = float(info["domain_max"][n - 2])
        self.scene_target_z = float(info["target_z"])
        self.max_steps = int(info["max_steps"])
        self.episode_time = self.max_steps * self.dt
        if settings.target_z_range is not None:
            lo, hi = settings.target_z_range
        else:
            # Default: the scene's Z~ +- 0.1 m, kept inside the domain.
            lo, hi = self.scene_target_z - 0.1, self.scene_target_z + 0.1
        if not (self.z_min <= lo <= hi <= self.z_max):
            raise ValueError(
                f"target_z_range ({lo}, {hi}) must lie inside the domain's flow axis "
                f"[{self.z_min}, {self.z_max}]"
            )
        self.target_z_range = (lo, hi)
        if settings.target_z is not None and not (self.z_min <= settings.target_z <= self.z_max):
            raise ValueError(
                f"target_z = {settings.target_z} lies outside the domain's flow axis "
                f"[{self.z_min}, {self.z_max}]"
            )


def action_space() -> spaces.Box:
    return spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float32)


def observation_space() -> spaces.Box:
    return spaces.Box(low=-np.inf, high=np.inf, shape=(_core.OBS_DIM,), dtype=np.float32)


def check_action(action: Any, batch: int | None = None) -> np.ndarray:
    """An action (shape (1,) or (N, 1); (N,) for a batch) as a flat float64 array, checked for
    what numpy must see before the call: a numeric dtype (not bool: True would silently be
    a = 1, full nose load) and the shape. Its values (finite) are checked once, in Rust, where
    it is mapped onto T (``ActionMap``)."""
    expect = (1,) if batch is None else (batch, 1)
    raw = np.asarray(action) if action is not None else None
    if raw is None or raw.dtype.kind not in "iuf":
        raise ValueError(
            f"action must be numeric, not bool or text (a real number or an array of shape {expect}), "
            f"got {action!r}"
        )
    a = raw.astype(np.float64)
    if batch is not None and a.shape == (batch,):
        a = a.reshape(batch, 1)
    if batch is None and a.shape == ():
        a = a.reshape(1)
    if a.shape != expect:
        raise ValueError(f"action must have shape {expect}, got shape {a.shape}")
    return np.ascontiguousarray(a.reshape(-1))


def action_to_ratio(action: Any, t_range: tuple[float, float], batch: int | None = None) -> np.ndarray:
    """The T an env applies for ``action`` (see ``check_action``): a in [-1, 1] maps linearly
    to T = T_lo + (a + 1) / 2 (T_hi - T_lo), values outside [-1, 1] clipped first (Rust's
    ``ActionMap``, the one the envs use)."""
    return _core.ActionMap(*t_range).ratios(check_action(action, batch))


def ratio_to_action(t: float | np.ndarray, t_range: tuple[float, float]) -> np.ndarray:
    """The inverse map T -> a (not clipped), Rust's ``ActionMap.actions``."""
    t = np.asarray(t, dtype=np.float64)
    return _core.ActionMap(*t_range).actions(np.ascontiguousarray(t.reshape(-1))).reshape(t.shape)


def draw_reset(
    rng: np.random.Generator, settings: Settings, facts: SceneFacts, options: Mapping[str, Any] | None
) -> ResetDraw:
    """The seed-driven start of an episode: Z~ ~ U(target_z_range) unless fixed, a warm-up of
    U{0..start_jitter_steps} SPH steps at T = 0.5 after the release, then a kick of the board
    (the start perturbation): dZ/dt += U(-start_velocity, start_velocity), its pitch rate +=
    U(-start_pitch_rate, start_pitch_rate), and its pose, Z += U(-start_offset, start_offset)
    and theta_hat += U(-start_pitch, start_pitch) about its centre of mass. Each is drawn, in
    that order, whenever its range is set, so options do not shift the random stream (and with
    no kick range the stream is the one of envs without kicks; a pose range leaves the
    velocity draws as they were)."""
    lo, hi = facts.target_z_range
    drawn_target = float(rng.uniform(lo, hi))
    drawn_warmup = int(rng.integers(0, settings.start_jitter_steps + 1))
    kick = {}
    for name in KICK_NAMES:
        bound = getattr(settings, name)
        kick[name] = float(rng.uniform(-bound, bound)) if bound > 0 else 0.0
    target = settings.target_z if settings.target_z is not None else drawn_target
    warmup = drawn_warmup
    if options:
        if not isinstance(options, Mapping):
            raise ValueError(f"options must be a dict, got {type(options).__name__}")
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; known options are {list(RESET_OPTIONS)}")
        if "target_z" in options:
            try:
                target = float(options["target_z"])
            except (TypeError, ValueError):
                raise ValueError(f"option target_z must be a number, got {options['target_z']!r}") from None
            if not (math.isfinite(target) and facts.z_min <= target <= facts.z_max):
                raise ValueError(
                    f"option target_z = {options['target_z']!r} must be finite and inside the domain's "
                    f"flow axis [{facts.z_min}, {facts.z_max}]"
                )
        if "warmup_steps" in options:
            warmup = check_int("option warmup_steps", options["warmup_steps"], 0, LIMITS["warmup_steps"])
        for name in kick:
            if name in options:
                x = check_float(f"option {name}", options[name])
                if abs(x) > LIMITS[name]:
                    raise ValueError(f"option {name} must have |value| <= {LIMITS[name]}, got {x!r}")
                kick[name] = x
    k = kick
    return target, warmup, k["start_velocity"], k["start_pitch_rate"], k["start_offset"], k["start_pitch"]
