"""Records one episode as a frame strip (PNG) and, if moviepy is installed, a video through
gymnasium's RecordVideo.

    python3 -m surf_env.record --out out/episode             # the paper's ODE controller, 2D
    python3 -m surf_env.record --controller external --action 0.2 --frames 6
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .env import SurfEnv
from .render import frame_strip, write_png


def record(
    out: Path,
    controller: str,
    action: float,
    frames: int,
    episode_time: float,
    target_z: float,
    video: bool,
    scene: str,
) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    env = SurfEnv(
        scene=scene,
        controller=controller,
        render_mode="rgb_array",
        episode_time=episode_time,
        control_interval=10,
        start_jitter_steps=0,
        target_z=target_z,
    )
    if video:
        try:
            import moviepy  # noqa: F401
            from gymnasium.wrappers import RecordVideo
        except ImportError:
            video = False
    wrapped = env
    if video:
        wrapped = RecordVideo(
            env, str(out), episode_trigger=lambda e: True, name_prefix="surf", disable_logger=True
        )
    wrapped.reset(seed=0)
    shots = [env.render()]
    total = env.facts.max_steps // env.settings.control_interval
    every = max(1, total // max(frames - 1, 1))
    k, info, done = 0, {}, False
    while not done:
        _, _, term, trunc, info = wrapped.step(np.array([action], np.float32))
        k += 1
        done = term or trunc
        if k % every == 0 or done:
            shots.append(env.render())
    wrapped.close()
    shots = shots[: frames - 1] + [shots[-1]] if len(shots) > frames else shots
    path = out / "episode_strip.png"
    write_png(path, frame_strip(shots, columns=2))
    return {"strip": str(path), "steps": k, "end": info.get("reason"), "t": info.get("t"), "video": video}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/episode"))
    ap.add_argument("--scene", default="surf_board_2d")
    ap.add_argument("--controller", default="ode", choices=["ode", "external", "none"])
    ap.add_argument("--action", type=float, default=0.0, help="the constant action (external controller)")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--episode-time", type=float, default=0.12)
    ap.add_argument("--target-z", type=float, default=-0.2)
    ap.add_argument("--no-video", action="store_true")
    a = ap.parse_args()
    print(
        record(a.out, a.controller, a.action, a.frames, a.episode_time, a.target_z, not a.no_video, a.scene)
    )


if __name__ == "__main__":
    main()
