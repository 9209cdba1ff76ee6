"""What a `SurfEnv.reset` costs: the reset itself after an episode, and how much slower the
env step after it is than the others (a fresh simulation's first steps find cold buffers and,
in 3D, have not yet measured whether to split their loops over the threads).

    python3 benchmarks/bench_reset.py                       # 2D and coarse 3D, Markdown table
    python3 benchmarks/bench_reset.py --scenes surf_board_2d --episodes 2000 --json out.json

Each scene runs `--episodes` short episodes (`--episode-time`, `--interval` SPH steps per
action, action 0) after one untimed episode; the table gives the medians over the episodes.
Short episodes are where the reset shows: RL from the relaxed state with resets every few
actions, or `benchmarks/bench_env.py`'s 0.1 s episodes. The relaxation is cached in
`--cache` (a temporary folder by default) and not timed.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time

import numpy as np

from surf_env import SurfEnv


def measure(scene: str, episodes: int, episode_time: float, interval: int, threads: int, cache: str):
    env = SurfEnv(
        scene=scene,
        control_interval=interval,
        episode_time=episode_time,
        start_jitter_steps=0,
        num_threads=threads,
        cache_dir=cache,
    )
    action = np.zeros(env.action_space.shape, np.float32)
    resets, first, rest = [], [], []
    for episode in range(episodes + 1):
        t = time.perf_counter()
        env.reset(seed=0)
        took = time.perf_counter() - t
        steps = []
        while True:
            t = time.perf_counter()
            _, _, term, trunc, _ = env.step(action)
            steps.append(time.perf_counter() - t)
            if term or trunc:
                break
        if episode == 0:  # relaxes (or reads the cache) and builds the first simulation
            continue
        resets.append(took)
        first.append(steps[0])
        rest.extend(steps[1:])
        if episode % max(1, episodes // 10) == 0:
            print(f"  {scene}: {episode}/{episodes} episodes", file=sys.stderr)
    env.close()
    ms = lambda v: 1e3 * float(np.median(v))  # noqa: E731
    return {
        "scene": scene,
        "threads": threads,
        "episodes": episodes,
        "actions_per_episode": 1 + len(rest) // episodes,
        "reset_ms": ms(resets),
        "first_step_ms": ms(first),
        "other_steps_ms": ms(rest),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="surf_board_2d,surf_board_3d_coarse")
    ap.add_argument("--episodes", type=int, default=300, help="timed episodes per scene")
    ap.add_argument("--episode-time", type=float, default=0.01, help="seconds of control per episode")
    ap.add_argument("--interval", type=int, default=5, help="SPH steps per action")
    ap.add_argument("--threads", type=int, default=1, help="rayon threads of each env")
    ap.add_argument("--cache", default=None, help="relaxed-snapshot cache (default: a temporary folder)")
    ap.add_argument("--json", default=None, help="also write the rows here")
    args = ap.parse_args()
    if args.episodes < 1:
        ap.error(f"--episodes must be at least 1, got {args.episodes}")
    with tempfile.TemporaryDirectory() as tmp:
        rows = [
            measure(s, args.episodes, args.episode_time, args.interval, args.threads, args.cache or tmp)
            for s in args.scenes.split(",")
        ]
    print("| scene | threads | actions / episode | reset ms | first step ms | other steps ms |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['scene']} | {r['threads']} | {r['actions_per_episode']} | {r['reset_ms']:.3f} "
            f"| {r['first_step_ms']:.3f} | {r['other_steps_ms']:.3f} |"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
