"""Env steps per second: SurfEnv, the native SurfVectorEnv (N = 1, 2, 8, 32) and gymnasium's
AsyncVectorEnv over the same N SurfEnvs (N = 2, 8, 32), on 1 and 2 cores, in one run.

All configurations are built first and then timed round-robin for `--rounds` rounds; the table
shows each configuration's best round, so that load from other processes on the machine (which
hits all configurations alike) does not decide the comparison. `--json` keeps every round.

    python3 benchmarks/bench_env.py                 # all figures, Markdown table on stdout
    python3 benchmarks/bench_env.py --seconds 1     # quicker
    python3 benchmarks/bench_env.py --json out/bench_env.json

"Cores" is the CPU affinity of the process (inherited by rayon's threads and by the
AsyncVectorEnv workers); SurfEnv and the native envs get a rayon pool of that many threads
(`num_threads`). The AsyncVectorEnv workers (forked, one SurfEnv each) run in two variants:
`RAYON_NUM_THREADS=1` in every worker ("1 thread/worker", the fair setting when the workers
already fill the cores) and rayon's default ("default threads": as many threads per worker as
the worker's affinity allows, i.e. the number of cores). An env step is one action of
`control_interval` SPH steps; the episode is short (`--episode-time`) so that it ends by the
time limit before the 2D flow's blow-up, and autoreset steps (restore the relaxed snapshot)
are counted as env steps, as gymnasium does. The parent process never uses rayon's global
pool (every env it builds has its own pool), so forked workers start with a fresh one.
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

_TICK = os.sysconf("SC_CLK_TCK")
ASYNC_1 = "AsyncVectorEnv (1 thread/worker)"
ASYNC_DEFAULT = "AsyncVectorEnv (default threads)"
ENV_ORDER = ["SurfEnv", "SurfVectorEnv", ASYNC_1, ASYNC_DEFAULT]


def cpu_seconds(pids) -> float:
    """CPU time (user + system) of this process and of `pids`, from /proc."""
    total = 0.0
    for pid in [os.getpid(), *pids]:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / _TICK
    return total


def timed(step, n_envs: int, seconds: float, pids=()) -> tuple[float, float]:
    """(env steps per wall second, env steps per CPU second) of `step`, which steps `n_envs`
    envs per call, over at least `seconds`."""
    calls, c0, t0 = 0, cpu_seconds(pids), time.perf_counter()
    while True:
        step()
        calls += 1
        el = time.perf_counter() - t0
        if el >= seconds and calls >= 2:
            cpu = cpu_seconds(pids) - c0
            return calls * n_envs / el, calls * n_envs / max(cpu, 1e-9)


class Single:
    pids = ()

    def __init__(self, kw, cores):
        self.n = 1
        self.env = SurfEnv(num_threads=cores, **kw)
        self.env.reset(seed=0)
        self.a = np.zeros(1, np.float32)

    def step(self):
        _, _, term, trunc, _ = self.env.step(self.a)
        if term or trunc:
            self.env.reset()

    def close(self):
        self.env.close()


class Native:
    pids = ()

    def __init__(self, kw, cores, n):
        self.n = n
        self.env = SurfVectorEnv(n, num_threads=cores, **kw)
        self.env.reset(seed=0)
        self.a = np.zeros((n, 1), np.float32)

    def step(self):
        self.env.step(self.a)

    def close(self):
        self.env.close()


def _make_worker_env(env_kwargs, rayon_threads):
    def make():
        # Read by rayon when the worker's global pool starts (the SurfEnv has num_threads=None).
        if rayon_threads is None:
            os.environ.pop("RAYON_NUM_THREADS", None)
        else:
            os.environ["RAYON_NUM_THREADS"] = str(rayon_threads)
        return SurfEnv(**env_kwargs)

    return make


class Async:
    def __init__(self, kw, cores, n, rayon_threads):
        self.n = n
        self.env = gym.vector.AsyncVectorEnv([_make_worker_env(kw, rayon_threads) for _ in range(n)])
        self.pids = [p.pid for p in self.env.processes]
        self.env.reset(seed=0)
        self.a = np.zeros((n, 1), np.float32)

    def step(self):
        self.env.step(self.a)

    def close(self):
        self.env.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=3.0, help="timed seconds per figure, over all rounds")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--scene", default="surf_board_2d", help="the scene of Surf2D-v0 by default")
    ap.add_argument("--sizes", default="1,2,8,32", help="N of the native vector env")
    ap.add_argument("--async-sizes", default="2,8,32", help="N of AsyncVectorEnv")
    ap.add_argument("--cores", default="1,2")
    ap.add_argument("--intervals", default="20,1", help="SPH steps per env step, comma-separated")
    ap.add_argument("--episode-time", type=float, default=0.1)
    ap.add_argument("--no-async", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    async_sizes = [int(s) for s in args.async_sizes.split(",")]
    cores_list = [int(c) for c in args.cores.split(",")]
    available = sorted(os.sched_getaffinity(0))
    intervals = [int(k) for k in args.intervals.split(",")]
    all_rows = []
    for interval in intervals:
        env_kwargs = dict(
            scene=args.scene,
            control_interval=interval,
            episode_time=args.episode_time,
            start_jitter_steps=0,
            target_z=-0.2,
        )
        # Relax once (cached on disk for the AsyncVectorEnv workers too); an own pool, so that
        # rayon's global pool is never started in this process before the workers fork.
        probe = SurfEnv(num_threads=1, **env_kwargs)
        probe.reset(seed=0)
        points = len(probe._core.points()[1])
        probe.close()
        # Every configuration is built first (under its core affinity, which its threads and
        # worker processes inherit), then all are timed round-robin, `rounds` times: load from
        # other processes then hits every configuration alike; the best round is reported.
        configs = {}
        for cores in cores_list:
            if cores > len(available):
                print(f"skipping {cores} cores: only {len(available)} available", file=sys.stderr)
                continue
            os.sched_setaffinity(0, set(available[:cores]))
            configs[("SurfEnv", 1, cores)] = Single(env_kwargs, cores)
            for n in sizes:
                configs[("SurfVectorEnv", n, cores)] = Native(env_kwargs, cores, n)
            if not args.no_async:
                for n in async_sizes:
                    configs[(ASYNC_1, n, cores)] = Async(env_kwargs, cores, n, 1)
                    # With one core rayon's default is one thread: the same as ASYNC_1.
                    if cores > 1:
                        configs[(ASYNC_DEFAULT, n, cores)] = Async(env_kwargs, cores, n, None)
        for c in configs.values():  # warm-up
            c.step()
        samples = {key: [] for key in configs}
        for r in range(args.rounds):
            for key, c in configs.items():
                os.sched_setaffinity(0, set(available[: key[2]]))
                samples[key].append(timed(c.step, c.n, args.seconds / args.rounds, c.pids))
            print(f"interval {interval}: round {r + 1}/{args.rounds} done", file=sys.stderr)
        for c in configs.values():
            c.close()
        os.sched_setaffinity(0, set(available))
        for (k, n, c), v in samples.items():
            all_rows.append(
                dict(
                    env=k,
                    num_envs=n,
                    cores=c,
                    control_interval=interval,
                    env_steps_per_s=max(w for w, _ in v),
                    rounds=[w for w, _ in v],
                    # Per CPU-second: the median over rounds (CPU time is not inflated by other load).
                    env_steps_per_cpu_s=float(np.median([e for _, e in v])),
                )
            )
    print(
        f"\nsurf_env {surf_env.__version__}, scene {args.scene} ({points} points), {platform.machine()}, "
        f"{len(available)} cores available, load average {os.getloadavg()[0]:.2f} at the end; "
        f"env steps/s, best of {args.rounds} interleaved rounds of {args.seconds / args.rounds:.2f} s\n"
    )
    print(table(all_rows, intervals, cores_list, "env_steps_per_s"))
    print("\nEnv steps per CPU-second (this process and its workers; median of the rounds):\n")
    print(table(all_rows, intervals, cores_list, "env_steps_per_cpu_s"))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(all_rows, indent=1))


def table(rows, intervals, cores_list, metric) -> str:
    """Markdown of `metric`: one row per env and N, a column per (interval, cores), then the
    native / async ratios and the native env's gain from 1 core."""
    by = {(r["env"], r["num_envs"], r["cores"], r["control_interval"]): r[metric] for r in rows}
    keys = sorted({(r["env"], r["num_envs"]) for r in rows}, key=lambda k: (ENV_ORDER.index(k[0]), k[1]))
    cols = [(i, c) for i in intervals for c in cores_list]

    def name(i, c):
        return f"{i} SPH step{'s' if i > 1 else ''}/action, {c} core{'s' if c > 1 else ''}"

    out = ["| env | N | " + " | ".join(name(i, c) for i, c in cols) + " |"]
    out.append("|---|---|" + "---|" * len(cols))
    for k, n in keys:
        cells = [by.get((k, n, c, i)) for i, c in cols]
        out.append(f"| {k} | {n} | " + " | ".join("-" if v is None else f"{v:.0f}" for v in cells) + " |")
    for a in (ASYNC_1, ASYNC_DEFAULT):
        for n in sorted({n for k, n in keys if k == a}):
            cells = []
            for i, c in cols:
                nat, asy = by.get(("SurfVectorEnv", n, c, i)), by.get((a, n, c, i))
                cells.append("-" if nat is None or asy is None else f"{nat / asy:.2f}x")
            out.append(f"| SurfVectorEnv / {a} | {n} | " + " | ".join(cells) + " |")
    for n in sorted({n for k, n in keys if k == "SurfVectorEnv"}):
        cells = []
        for i, c in cols:
            one, this = by.get(("SurfVectorEnv", n, cores_list[0], i)), by.get(("SurfVectorEnv", n, c, i))
            cells.append("-" if one is None or this is None else f"{this / one:.2f}x")
        out.append(f"| SurfVectorEnv, {cores_list[0]} core -> this | {n} | " + " | ".join(cells) + " |")
    return "\n".join(out)


if __name__ == "__main__":
    main()
