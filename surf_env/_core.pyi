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
    ) -> None: ...
    @property
    def scene(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def control_interval(self) -> int: ...
    @property
    def num_threads(self) -> int | None: ...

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
    ) -> tuple[
        npt.NDArray[np.float32], float, bool, bool, dict[str, Any], npt.NDArray[np.float64] | None
    ]: ...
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
    ) -> BatchStep: ...
    def points(self, index: int) -> _SideView | None: ...
    def time(self, index: int) -> float | None: ...
    def target_z(self, index: int) -> float: ...
    def board_states(self) -> npt.NDArray[np.float64]:
        """(N, 6): (t, Z, V, theta_hat, omega, Y) of every env's board, NaN before its first reset."""
        ...

def builtin_scenes() -> list[str]: ...
def snapshot_path(scene: str, overrides: list[str], cache_dir: str | PathLike[str]) -> str: ...
def _restore_env(spec: Spec, state: bytes) -> Env: ...
def _panic_for_test() -> None: ...
def _sleep_for_test(seconds: float) -> float: ...
