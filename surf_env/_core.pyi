"""Type stubs of the native module surf_env._core (src/python.rs)."""

from os import PathLike
from typing import Any

OBS_DIM: int
KINDS: dict[str, int]
__version__: str

class SurfEnvError(Exception): ...
class BlowUpError(SurfEnvError): ...

_PointsView = tuple[bytes, bytes, list[float], float]

class Env:
    def __init__(
        self,
        scene: str,
        overrides: list[str],
        controller: str,
        substeps: int,
        episode_time: float | None,
        cache_dir: str | PathLike[str],
        record_trace: bool = False,
        num_threads: int | None = None,
    ) -> None: ...
    def info(self) -> dict[str, Any]: ...
    def prepare(self) -> None: ...
    record_trace: bool
    def reset(self, target_z: float, warmup_steps: int) -> bytes: ...
    def step(self, ratio: float) -> tuple[bytes, float, bool, bool, dict[str, Any], list[float] | None]: ...
    def points(self) -> _PointsView | None: ...
    @property
    def time(self) -> float | None: ...
    @property
    def target_z(self) -> float: ...
    def board_state(self) -> list[float] | None:
        """(t, Z, V, theta_hat, omega, Y) of the board in float64, None before a reset."""
        ...

class VecEnv:
    def __init__(
        self,
        num_envs: int,
        scene: str,
        overrides: list[str],
        controller: str,
        substeps: int,
        episode_time: float | None,
        cache_dir: str | PathLike[str],
        record_trace: bool = False,
        num_threads: int | None = None,
    ) -> None: ...
    def info(self) -> dict[str, Any]: ...
    @property
    def num_envs(self) -> int: ...
    record_trace: bool
    def prepare(self) -> None: ...
    def step(
        self,
        ratios: list[float],
        resets: list[tuple[float, int] | None],
        active: list[bool] | None = None,
    ) -> tuple[
        bytes,
        list[float],
        list[bool],
        list[bool],
        list[float],
        list[float],
        list[float],
        list[int],
        list[str],
        list[str],
        list[list[float]] | None,
        list[float],
    ]: ...
    def points(self, index: int) -> _PointsView | None: ...
    def time(self, index: int) -> float | None: ...
    def target_z(self, index: int) -> float: ...
    def board_states(self) -> list[list[float]]:
        """(t, Z, V, theta_hat, omega, Y) of every env's board in float64, NaN before its first reset."""
        ...

def builtin_scenes() -> list[str]: ...
def snapshot_path(scene: str, overrides: list[str], cache_dir: str | PathLike[str]) -> str: ...
def _panic_for_test() -> None: ...
