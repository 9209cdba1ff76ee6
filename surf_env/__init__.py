"""surf_env: Gymnasium environments of a surfboard riding an SPH wave (Septiawan 2018), simulated in Rust.

``import surf_env`` registers ``surf_env/Surf2D-v0`` (the paper's 2D y-z slice under the
robust numerics profile the accuracy front chose, the default, fast),
``surf_env/Surf2DStable-v0`` (the 2D slice with
stabilised numerics, not the paper's: dynamic walls, h = 1.3 spacing, c = 60; 2.8x the steps),
``surf_env/Surf3D-v0`` (the coarse 3D scene) and
``surf_env/SurfPaper3D-v0`` (the paper's 3D scene); each has a ``vector_entry_point``, so
``gymnasium.make_vec(id, num_envs=N)`` returns the native ``SurfVectorEnv``. Every board
scene's id but the stable one has a twin ``<name>PaperScheme-v<N>`` under the paper's scheme
(``profile="paper"``, which any id also takes as an argument).
``gymnasium.make("surf_env:surf_env/Surf2D-v0")`` works without the import. See ``surf_env/README.md``.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

try:
    from . import _core
except ImportError as e:  # pragma: no cover - only without a built module
    raise ImportError(
        f"surf_env._core (the Rust module) is not built next to {__file__}: install the package "
        "(`pip install .` and import it from outside the source tree, or `pip install -e .` to use "
        "the source tree itself)"
    ) from e
from ._common import (  # noqa: E402
    BOARD_KEYS,
    CONTROLLERS,
    LIMITS,
    OBS_NAMES,
    PROFILES,
    action_to_ratio,
    default_cache_dir,
    ratio_to_action,
)
from ._core import BlowUpError, SurfEnvError  # noqa: E402
from .env import SurfEnv  # noqa: E402
from .vector import SurfVectorEnv  # noqa: E402

__version__ = _core.__version__

#: Registered id -> built-in scene.
ENV_SCENES = {
    "surf_env/Surf2D-v0": "surf_board_2d",
    "surf_env/Surf2DStable-v0": "surf_board_2d_stable",
    "surf_env/Surf3D-v0": "surf_board_3d_coarse",
    "surf_env/SurfPaper3D-v0": "surf_board_3d",
    # a task where holding is possible: the water passes over the crest (scenes/sheet_wave_2d.toml)
    "surf_env/SheetWave2D-v0": "sheet_wave_2d",
    "surf_env/SheetWave3D-v0": "sheet_wave_3d_coarse",
    # the same on a 15-degree slope at 4.0 m/s: the coarse 3D board can be held there
    "surf_env/SheetWave3DSteep-v0": "sheet_wave_3d_steep",
}

#: Each id's twin under the paper's scheme: ``<name>PaperScheme-v<N>`` runs the same scene with
#: ``profile="paper"`` (the paper's equations plus the scene's ``[numerics.paper]`` viscosity;
#: the ids' dynamics before the switch to the robust default, bit for bit).
PAPER_SCHEME_IDS: dict[str, str] = {}
for _id in ENV_SCENES:
    _name, _version = _id.rsplit("-v", 1)
    if _id != "surf_env/Surf2DStable-v0":  # its own numerics, not a profile's
        PAPER_SCHEME_IDS[f"{_name}PaperScheme-v{_version}"] = _id

_ID_KWARGS = {_id: {"scene": _scene} for _id, _scene in ENV_SCENES.items()}
_ID_KWARGS.update(
    {_id: {"scene": ENV_SCENES[_of], "profile": "paper"} for _id, _of in PAPER_SCHEME_IDS.items()}
)
for _id, _kwargs in _ID_KWARGS.items():
    if _id not in registry:
        register(
            id=_id,
            entry_point="surf_env.env:SurfEnv",
            vector_entry_point="surf_env.vector:SurfVectorEnv",
            kwargs=_kwargs,
        )


def make_sb3_vec_env(num_envs: int = 1, **kwargs):
    """A stable-baselines3 ``VecEnv`` over the native batch (needs the ``train`` extra)."""
    from .sb3 import SurfSB3VecEnv

    return SurfSB3VecEnv(num_envs, **kwargs)


__all__ = [
    "BOARD_KEYS",
    "CONTROLLERS",
    "ENV_SCENES",
    "PAPER_SCHEME_IDS",
    "PROFILES",
    "LIMITS",
    "OBS_NAMES",
    "BlowUpError",
    "SurfEnv",
    "SurfEnvError",
    "SurfVectorEnv",
    "action_to_ratio",
    "default_cache_dir",
    "make_sb3_vec_env",
    "ratio_to_action",
]
