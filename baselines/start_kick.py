"""The start perturbation as the commands see it: the pose flags (``--start-offset``,
``--start-pitch``) shared by train, evaluate and search, and the record a run keeps of it."""

from __future__ import annotations

import argparse


def add_pose_kick_args(ap: argparse.ArgumentParser, when: str) -> None:
    """``--start-offset`` / ``--start-pitch``: the largest pose offsets drawn at each ``when``
    (``SurfEnv``'s ``start_offset`` / ``start_pitch``; 0, the default, draws nothing)."""
    ap.add_argument(
        "--start-offset", type=float, default=0.0, help=f"largest Z offset of the board at each {when} (m)"
    )
    ap.add_argument(
        "--start-pitch",
        type=float,
        default=0.0,
        help=f"largest theta_hat offset of the board at each {when} (rad)",
    )


def start_kick(
    velocity: float, pitch_rate: float, offset: float = 0.0, pitch: float = 0.0
) -> dict[str, float]:
    """The largest kicks of a run, as its summary records them (the pose only when set, so that
    the records of runs without it read as before)."""
    kick = {"velocity": velocity, "pitch_rate": pitch_rate}
    if offset or pitch:
        kick |= {"offset": offset, "pitch": pitch}
    return kick
