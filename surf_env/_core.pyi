"""Type stubs of the native module surf_env._core (src/python/, over the pure-Rust src/rl/)."""

from os import PathLike
from typing import Any

import numpy as np
import numpy.typing as npt

OBS_DIM: int
OBS_NAMES: list[str]
OBS_MEANINGS: list[str]
BOARD_KEYS: list[str]
#: Controller name -> what the action does in it.
CONTROLLERS: dict[str, str]
#: Controller name -> the default range (T_lo, T_hi) the action a in [-1, 1] maps onto.
DEFAULT_T_RANGE: dict[str, tuple[float, float]]
#: Upper bounds of the integer arguments: control_interval, warmup_steps, num_envs, num_threads.
LIMITS: dict[str, int]
KINDS: dict[str, int]
__version__: str

class SurfEnvError(Exception): ...
class BlowUpError(SurfEnvError): ...

#: (points (N, 3) float32: y, z, speed; kinds (N,) uint8; board outline (4, 2) float64; Z~)
_SideView = tuple[npt.NDArray[np.float32], npt.NDArray[np.uint8], npt.NDArray[np.float64], float]

class Spec:
    """What an env is built from; checked on construction (ValueError naming the argument)."""

    def __init__(
        self,
        scene: str,
        cache_dir: str | PathLike[str],
        overrides: list[str] = ...,
        controller: str = "external",
        control_interval: int | None = None,
        episode_time: float | None = None,
        record_trace: bool = False,
        num_threads: int | None = None,
        discount: float = 0.99,
        t_range: tuple[float, float] | None = None,
    ) -> None: ...
    @property
    def scene(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def control_interval(self) -> int: ...
    @property
    def num_threads(self) -> int | None: ...
    @property
    def discount(self) -> float: ...
    @property
    def t_range(self) -> tuple[float, float]:
        """What the action a in [-1, 1] maps onto (the controller's default if not given)."""
        ...

class Env:
    def __init__(self, spec: Spec) -> None: ...
    def info(self) -> dict[str, Any]: ...
    def prepare(self) -> None: ...
    record_trace: bool
    def reset(
        self,
        target_z: float,
        warmup_steps: int,
        start_velocity: float = 0.0,
        start_pitch_rate: float = 0.0,
        start_offset: float = 0.0,
        start_pitch: float = 0.0,
    ) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: float
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any], npt.NDArray[np.float64] | None]:
        """One action a, mapped onto T (or dT) by the spec's t_range; ValueError if not finite."""
        ...
    def points(self) -> _SideView | None: ...
    @property
    def time(self) -> float | None: ...
    @property
    def target_z(self) -> float: ...
    def board_state(self) -> npt.NDArray[np.float64] | None:
        """(t, Z, V, theta_hat, omega, Y) of the board in float64, None without a state."""
        ...
    def state(self) -> bytes: ...
    def restore(self, state: bytes) -> None: ...

class BatchStep:
    obs: npt.NDArray[np.float32]
    reward: npt.NDArray[np.float64]
    terminated: npt.NDArray[np.bool_]
    truncated: npt.NDArray[np.bool_]
    #: t, Z, T, target_z, substeps, early_end_penalty (arrays), reason, message (lists of str)
    info: dict[str, Any]
    trace: list[npt.NDArray[np.float64]] | None

class VecEnv:
    def __init__(self, spec: Spec, num_envs: int) -> None: ...
    def info(self) -> dict[str, Any]: ...
    @property
    def num_envs(self) -> int: ...
    record_trace: bool
    def prepare(self) -> None: ...
    def step(
        self,
        actions: npt.NDArray[np.float64],
        resets: list[tuple[float, int, float, float, float, float] | None],
        active: list[bool] | None = None,
    ) -> BatchStep:
        """actions[i] is env i's action a (mapped onto T by the spec's t_range; all are checked
        for finiteness before any env steps)."""
        ...
    def points(self, index: int) -> _SideView | None: ...
    def time(self, index: int) -> float | None: ...
    def target_z(self, index: int) -> float: ...
    def board_states(self) -> npt.NDArray[np.float64]:
        """(N, 6): (t, Z, V, theta_hat, omega, Y) of every env's board, NaN before its first reset."""
        ...

class ActionMap:
    """T = T_lo + (a + 1) / 2 (T_hi - T_lo), a clipped to [-1, 1] (``src/control/action_map.rs``)."""

    def __init__(self, lo: float, hi: float) -> None: ...
    @property
    def t_range(self) -> tuple[float, float]: ...
    def ratios(self, actions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """T per action; a ValueError naming the first action that is not finite."""
        ...
    def actions(self, ratios: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The inverse map T -> a, not clipped."""
        ...
    def exact_actions(self, ratios: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Per T the action in [-1, 1] whose image is nearest it (within one ulp of T - T_lo)."""
        ...

class OdeLaw:
    """(2.7) and (2.13) with the gains of (2.9)-(2.10) from the poles, stepped by
    ``src/control`` (the board's own ``TSource::Ode``)."""

    def __init__(
        self,
        mu: float = 5.0,
        theta_tilde: float = -0.07,
        poles: tuple[float, float, float] | list[float] = (-3.0, -4.0, -5.0),
        sigma: float = 10.0,
        theta_max: float = -0.05,
        target_v: float = 0.0,
    ) -> None: ...
    @staticmethod
    def from_scene_toml(text: str) -> OdeLaw:
        """The law of a scene's ``[control]`` section (ValueError without one)."""
        ...
    def replace(self, **changes: Any) -> OdeLaw: ...
    @property
    def mu(self) -> float: ...
    @property
    def theta_tilde(self) -> float: ...
    @property
    def poles(self) -> tuple[float, float, float]: ...
    @property
    def sigma(self) -> float: ...
    @property
    def theta_max(self) -> float: ...
    @property
    def target_v(self) -> float: ...
    @property
    def gains(self) -> tuple[float, float, float]:
        """(a, b, c) of (2.7)."""
        ...
    def ratio(self, theta_hat: float, theta: float) -> float:
        """(2.13), not clipped."""
        ...
    def theta_dot(self, z: float, v: float, theta: float, target_z: float, theta_tilde: float) -> float:
        """(2.7)."""
        ...
    def step(
        self,
        theta: npt.NDArray[np.float64],
        z: npt.NDArray[np.float64],
        target_z: npt.NDArray[np.float64],
        v: npt.NDArray[np.float64],
        theta_hat: npt.NDArray[np.float64],
        dt: float,
        theta_tilde: npt.NDArray[np.float64] | None = None,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Per env: T(t) by (2.13) with theta(t), then theta(t + dt) by one Euler step of (2.7)."""
        ...

def builtin_scenes() -> list[str]: ...
def snapshot_path(scene: str, overrides: list[str], cache_dir: str | PathLike[str]) -> str: ...
def scene_toml(scene: str, overrides: list[str]) -> str: ...
def _restore_env(spec: Spec, state: bytes) -> Env: ...
def _panic_for_test() -> None: ...
def _sleep_for_test(seconds: float) -> float: ...
