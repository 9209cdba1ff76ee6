"""Env steps per second: SurfEnv, the native SurfVectorEnv (N = 1, 2, 8, 32) and gymnasium's
AsyncVectorEnv over the same N SurfEnvs, on 1 and 2 cores, in one run.

All configurations are built first and then timed round-robin for `--rounds` rounds; the table
shows each configuration's best round, so that load from other processes on the machine (which
hits all configurations alike) does not decide the comparison. `--json` keeps every round.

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

_TICK = os.sysconf("SC_CLK_TCK")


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


def _make_worker_env(env_kwargs):
    return lambda: SurfEnv(num_threads=1, **env_kwargs)


class Async:
    def __init__(self, kw, cores, n):
        self.n = n
        self.env = gym.vector.AsyncVectorEnv([_make_worker_env(kw) for _ in range(n)])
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
                for n in sizes:
                    configs[("AsyncVectorEnv", n, cores)] = Async(env_kwargs, cores, n)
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
        rows = [(k, n, cores, max(w for w, _ in v)) for (k, n, cores), v in samples.items()]
        # CPU efficiency: the median over rounds (CPU time is not inflated by other load).
        eff = {key: float(np.median([c for _, c in v])) for key, v in samples.items()}
        os.sched_setaffinity(0, set(available))
        all_rows += [
            dict(env=k, num_envs=n, cores=c, control_interval=interval, env_steps_per_s=r)
            for k, n, c, r in rows
        ]
        by = {(k, n, c): r for k, n, c, r in rows}
        print(
            f"\n{interval} SPH step(s) per env step; surf_env {surf_env.__version__}, scene surf_board_2d "
            f"({points} points), {platform.machine()}, {len(available)} cores available, "
            f"load average {os.getloadavg()[0]:.2f}; best of {args.rounds} interleaved rounds\n"
        )
        head = "| env | N | " + " | ".join(f"{c} core{'s' if c > 1 else ''}" for c in cores_list)
        print(head + " | 2 vs 1 core | native / async | per CPU-s (" + f"{cores_list[-1]} cores) |")
        print("|---|---|" + "---|" * len(cores_list) + "---|---|---|")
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
            e = eff.get((k, n, cores_list[-1]))
            print(f"| {k} | {n} | {cells} | {su} | {ratio} | {'-' if e is None else f'{e:.1f}'} |")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(all_rows, indent=1))


if __name__ == "__main__":
    main()
