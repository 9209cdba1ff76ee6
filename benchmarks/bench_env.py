"""Env steps per second: SurfEnv, the native SurfVectorEnv (N = 1, 2, 8, 32) and gymnasium's
AsyncVectorEnv over the same N SurfEnvs, on 1 and 2 cores, in one run.

    python3 benchmarks/bench_env.py                 # all figures, Markdown table on stdout
    python3 benchmarks/bench_env.py --seconds 1     # quicker
    python3 benchmarks/bench_env.py --json out/bench_env.json

"Cores" is the CPU affinity of the process (inherited by rayon's threads and by the
AsyncVectorEnv workers); the native envs get a rayon pool of that many threads, each SurfEnv
(alone or inside an AsyncVectorEnv worker) one thread. An env step is one action of
`control_interval` SPH steps on the 2D scene; the episode is short (`--episode-time`) so that
it ends by the time limit before the 2D flow's current blow-up, and autoreset steps (restore
the relaxed snapshot) are counted as env steps, as gymnasium does.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import surf_env
from surf_env import SurfEnv, SurfVectorEnv


def measure(step, n_envs: int, seconds: float) -> float:
    for _ in range(2):
        step()
    calls, t0 = 0, time.perf_counter()
    while True:
        step()
        calls += 1
        el = time.perf_counter() - t0
        if el >= seconds and calls >= 3:
            return calls * n_envs / el


def bench_single(kw, seconds):
    env = SurfEnv(num_threads=kw["_threads"], **kw["env"])
    env.reset(seed=0)
    a = np.zeros(1, np.float32)

    def step():
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()

    r = measure(step, 1, seconds)
    env.close()
    return r


def bench_native(kw, n, seconds):
    venv = SurfVectorEnv(n, num_threads=kw["_threads"], **kw["env"])
    venv.reset(seed=0)
    a = np.zeros((n, 1), np.float32)
    r = measure(lambda: venv.step(a), n, seconds)
    venv.close()
    return r


def _make_worker_env(env_kwargs):
    return lambda: SurfEnv(num_threads=1, **env_kwargs)


def bench_async(kw, n, seconds):
    venv = gym.vector.AsyncVectorEnv([_make_worker_env(kw["env"]) for _ in range(n)])
    venv.reset(seed=0)
    a = np.zeros((n, 1), np.float32)
    r = measure(lambda: venv.step(a), n, seconds)
    venv.close()
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=3.0, help="timed seconds per figure")
    ap.add_argument("--sizes", default="1,2,8,32")
    ap.add_argument("--cores", default="1,2")
    ap.add_argument("--intervals", default="20,1", help="SPH steps per env step, one table each")
    ap.add_argument("--episode-time", type=float, default=0.1)
    ap.add_argument("--no-async", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    cores_list = [int(c) for c in args.cores.split(",")]
    available = sorted(os.sched_getaffinity(0))
    intervals = [int(k) for k in args.intervals.split(",")]
    all_rows = []
    for interval in intervals:
        env_kwargs = dict(
            control_interval=interval, episode_time=args.episode_time, start_jitter_steps=0, target_z=-0.2
        )
        # Relax once (cached on disk for the AsyncVectorEnv workers too).
        probe = SurfEnv(**env_kwargs)
        probe.reset(seed=0)
        points = len(probe._core.points()[1])
        probe.close()
        rows = []
        for cores in cores_list:
            if cores > len(available):
                print(f"skipping {cores} cores: only {len(available)} available", file=sys.stderr)
                continue
            os.sched_setaffinity(0, set(available[:cores]))
            kw = {"env": env_kwargs, "_threads": cores}
            rows.append(("SurfEnv", 1, cores, bench_single(kw, args.seconds)))
            print(f"interval {interval}, {cores} core(s): SurfEnv {rows[-1][3]:.1f}", file=sys.stderr)
            for n in sizes:
                rows.append(("SurfVectorEnv", n, cores, bench_native(kw, n, args.seconds)))
                print(
                    f"interval {interval}, {cores} core(s): SurfVectorEnv({n}) {rows[-1][3]:.1f}",
                    file=sys.stderr,
                )
            if not args.no_async:
                for n in sizes:
                    rows.append(("AsyncVectorEnv", n, cores, bench_async(kw, n, args.seconds)))
                    print(
                        f"interval {interval}, {cores} core(s): AsyncVectorEnv({n}) {rows[-1][3]:.1f}",
                        file=sys.stderr,
                    )
        os.sched_setaffinity(0, set(available))
        all_rows += [
            dict(env=k, num_envs=n, cores=c, control_interval=interval, env_steps_per_s=r)
            for k, n, c, r in rows
        ]
        by = {(k, n, c): r for k, n, c, r in rows}
        print(
            f"\n{interval} SPH step(s) per env step; surf_env {surf_env.__version__}, scene surf_board_2d "
            f"({points} points), {platform.machine()}, {len(available)} cores available, "
            f"load average before the table {os.getloadavg()[0]:.2f}\n"
        )
        head = "| env | N | " + " | ".join(f"{c} core{'s' if c > 1 else ''}" for c in cores_list)
        print(head + " | 2 vs 1 core | native / async |")
        print("|---|---|" + "---|" * len(cores_list) + "---|---|")
        keys = [("SurfEnv", 1)] + [("SurfVectorEnv", n) for n in sizes]
        if not args.no_async:
            keys += [("AsyncVectorEnv", n) for n in sizes]
        for k, n in keys:
            vals = [by.get((k, n, c)) for c in cores_list]
            cells = " | ".join("-" if v is None else f"{v:.1f}" for v in vals)
            su = "-" if None in vals or len(vals) < 2 else f"{vals[-1] / vals[0]:.2f}x"
            ratio = "-"
            if k == "SurfVectorEnv" and ("AsyncVectorEnv", n, cores_list[-1]) in by:
                ratio = f"{by[(k, n, cores_list[-1])] / by[('AsyncVectorEnv', n, cores_list[-1])]:.2f}x"
            print(f"| {k} | {n} | {cells} | {su} | {ratio} |")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(all_rows, indent=1))


if __name__ == "__main__":
    main()
