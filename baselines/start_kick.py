"""The start perturbation as the commands see it: the kick flags shared by train, evaluate and
search, and the record a run keeps of it."""

from __future__ import annotations

import argparse

#: Flag, attribute, what it draws, unit: in SurfEnv's draw order.
KICK_FLAGS = (
    ("--start-velocity", "start_velocity", "dZ/dt kick", "m/s"),
    ("--start-pitch-rate", "start_pitch_rate", "pitch-rate kick", "rad/s"),
    ("--start-offset", "start_offset", "Z offset of the board", "m"),
    ("--start-pitch", "start_pitch", "theta_hat offset of the board", "rad"),
)


def add_kick_args(
    ap: argparse.ArgumentParser, when: str, velocity: float = 0.0, pitch_rate: float = 0.0
) -> None:
    """The four kick flags, each the largest value drawn at each ``when`` (``SurfEnv``'s
    ``start_velocity``, ``start_pitch_rate``, ``start_offset``, ``start_pitch``; 0 draws
    nothing). ``velocity`` / ``pitch_rate`` are the defaults of the first two."""
    defaults = (velocity, pitch_rate, 0.0, 0.0)
    for (flag, _, what, unit), default in zip(KICK_FLAGS, defaults, strict=True):
        ap.add_argument(flag, type=float, default=default, help=f"largest {what} at each {when} ({unit})")


def kick_argv(args: argparse.Namespace) -> list[str]:
    """The kick flags of ``args`` as command-line arguments (to pass them on to a command)."""
    return [a for flag, attr, _, _ in KICK_FLAGS for a in (flag, str(getattr(args, attr)))]


def kick_kwargs(args: argparse.Namespace) -> dict[str, float]:
    """The kick flags of ``args`` as keywords (``SurfEnv``'s, ``evaluate``'s)."""
    return {attr: getattr(args, attr) for _, attr, _, _ in KICK_FLAGS}


def start_kick_of(args: argparse.Namespace) -> dict[str, float]:
    """:func:`start_kick` of the kick flags of ``args`` (KICK_FLAGS is in its argument order)."""
    return start_kick(*kick_kwargs(args).values())


def start_kick(
    velocity: float, pitch_rate: float, offset: float = 0.0, pitch: float = 0.0
) -> dict[str, float]:
    """The largest kicks of a run, as its summary records them (the pose only when set, so that
    the records of runs without it read as before)."""
    kick = {"velocity": velocity, "pitch_rate": pitch_rate}
    if offset or pitch:
        kick |= {"offset": offset, "pitch": pitch}
    return kick
