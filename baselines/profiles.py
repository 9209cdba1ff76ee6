"""The numerics profile a baseline runs: the scene's own (board scenes: ``robust``, the accuracy
front's choice) or one named by ``--profile`` (``paper``: the paper's equations, plus the
artificial viscosity a board scene's ``[numerics.paper]`` table adds)."""

from __future__ import annotations

import argparse
import tomllib
from collections.abc import Sequence


def add_profile_argument(ap: argparse.ArgumentParser) -> None:
    import surf_env

    ap.add_argument(
        "--profile",
        choices=surf_env.PROFILES,
        default=None,
        help="numerics profile (default: the scene's; the board scenes': robust, docs/accuracy.md); "
        "paper: the paper's equations",
    )


def profile_in_force(scene: str, profile: str | None, overrides: Sequence[str] = ()) -> str:
    """The profile an env of these arguments runs (read from the resolved scene, not built)."""
    from surf_env import _core
    from surf_env._common import with_profile

    settings = list(with_profile(profile, overrides))
    return tomllib.loads(_core.scene_toml(scene, settings))["numerics"]["profile"]
