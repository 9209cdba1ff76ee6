"""Soak: many env steps with resets in one process, watching what a long training run would leak.

    python benchmarks/soak.py --out results/soak                       # 10^6 2D + 10^4 coarse 3D
    python benchmarks/soak.py --steps 20000 --steps-3d 0 --out out/soak  # a quick look

Phase 1 steps the native vector env (``SurfVectorEnv``, 2D, ``--num-envs`` boards, autoreset,
episodes cut at ``--max-episode-steps`` actions so resets come often) with seeded random
actions; phase 2 the single coarse 3D env (``SurfEnv``) with resets. Along the way it samples
the resident memory (``VmRSS``), the open file descriptors and the threads of this process.
Checked at the end of each phase:

- resident memory flat after warm-up: growth from the sample at ``--warmup`` of the phase's
  steps to the last sample under ``--max-growth`` (1 %);
- nothing left behind: once the env is closed, as many file descriptors as before it was made,
  and no more threads than while it ran (rayon's pool is process-wide: made once, with the
  first env, and kept), the thread count constant over the soak;
- results equal a fresh process's: after the soak, one episode from a fixed seed and fixed
  actions in this process and the same in a new ``python`` process give bitwise the same
  observations and rewards (a digest of their bytes).

Writes ``soak.json``, ``soak.md`` and ``soak.png`` (memory against steps) to --out; exits 1 if a
check fails.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

FRESH_STEPS = 60  # actions of the episode compared with a fresh process


def rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def threads() -> int:
    return len(os.listdir("/proc/self/task"))


def fixed_episode_digest(scene: str, cache_dir: str, seed: int, steps: int) -> str:
    """Digest of one episode's observations and rewards from `seed` under fixed actions."""
    from surf_env import SurfEnv

    env = SurfEnv(scene=scene, cache_dir=cache_dir, num_threads=1)
    h = hashlib.sha256()
    obs, _ = env.reset(seed=seed)
    h.update(obs.tobytes())
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        a = rng.uniform(-1, 1, 1).astype(np.float32)
        obs, r, term, trunc, _ = env.step(a)
        h.update(obs.tobytes())
        h.update(np.float64(r).tobytes())
        if term or trunc:
            obs, _ = env.reset()
            h.update(obs.tobytes())
    env.close()
    return h.hexdigest()


def fresh_digest(scene: str, cache_dir: str, seed: int, steps: int) -> str:
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import soak; "
        "print(soak.fixed_episode_digest(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])))"
    )
    here = str(Path(__file__).resolve().parent)
    out = subprocess.run(
        [sys.executable, "-c", code, here, scene, cache_dir, str(seed), str(steps)],
        check=True,
        capture_output=True,
        text=True,
    )
    return out.stdout.strip().splitlines()[-1]


class Samples:
    def __init__(self):
        self.steps: list[int] = []
        self.rss: list[float] = []
        self.threads: list[int] = []

    def take(self, step: int) -> None:
        self.steps.append(step)
        self.rss.append(rss_mib())
        self.threads.append(threads())

    def growth(self, warmup_step: int) -> tuple[float, float, float]:
        """(RSS at warm-up, RSS at the end, growth in %)."""
        k = next(i for i, s in enumerate(self.steps) if s >= warmup_step)
        start, end = self.rss[k], self.rss[-1]
        return start, end, 100.0 * (end - start) / start


def soak_vector(args, bar) -> dict:
    from surf_env import SurfVectorEnv

    fds0, thr0 = open_fds(), threads()
    venv = SurfVectorEnv(
        args.num_envs,
        scene=args.scene,
        cache_dir=args.cache_dir,
        max_episode_steps=args.max_episode_steps,
        control_interval=args.control_interval,
    )
    rng = np.random.default_rng(args.seed)
    venv.reset(seed=args.seed)
    samples, done, episodes = Samples(), 0, 0
    samples.take(0)
    every = max(1, args.steps // args.num_envs // 400)  # batch steps between samples
    while done < args.steps:
        a = rng.uniform(-1, 1, (args.num_envs, 1)).astype(np.float32)
        _, _, term, trunc, _ = venv.step(a)
        episodes += int(np.count_nonzero(term | trunc))
        done += args.num_envs
        bar.update(args.num_envs)
        if (done // args.num_envs) % every == 0:
            samples.take(done)
    samples.take(done)
    venv.close()
    return closed_phase(
        f"SurfVectorEnv({args.num_envs}, scene={args.scene!r})", done, episodes, fds0, thr0, samples
    )


def soak_single(args, bar) -> dict:
    from surf_env import SurfEnv

    fds0, thr0 = open_fds(), threads()
    env = SurfEnv(scene=args.scene_3d, cache_dir=args.cache_dir, control_interval=args.control_interval)
    rng = np.random.default_rng(args.seed + 1)
    env.reset(seed=args.seed)
    samples, episodes = Samples(), 0
    samples.take(0)
    every = max(1, args.steps_3d // 200)
    for t in range(1, args.steps_3d + 1):
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        bar.update(1)
        if term or trunc or t % args.max_episode_steps == 0:
            episodes += 1
            env.reset()
        if t % every == 0:
            samples.take(t)
    samples.take(args.steps_3d)
    env.close()
    return closed_phase(f"SurfEnv(scene={args.scene_3d!r})", args.steps_3d, episodes, fds0, thr0, samples)


def closed_phase(env: str, steps: int, episodes: int, fds0: int, thr0: int, samples: Samples) -> dict:
    """A phase's record, read once its env is closed: descriptors and threads then against before."""
    return dict(
        env=env,
        steps=steps,
        episodes_ended=episodes,
        fds_before=fds0,
        fds_after_close=open_fds(),
        threads_before=thr0,
        threads_after_close=threads(),
        samples=samples,
    )


def verdict(phase: dict, args) -> dict:
    s: Samples = phase.pop("samples")
    start, end, growth = s.growth(int(args.warmup * phase["steps"]))
    phase.update(
        rss_start_mib=s.rss[0],
        rss_warm_mib=start,
        rss_end_mib=end,
        rss_growth_pct=growth,
        rss_steps=s.steps,
        rss_mib=s.rss,
    )
    phase["threads_running"] = [min(s.threads), max(s.threads)]
    phase["checks"] = {
        f"RSS growth after warm-up under {args.max_growth} %": growth < args.max_growth,
        "file descriptors back after close": phase["fds_after_close"] <= phase["fds_before"],
        "threads constant while running": min(s.threads) == max(s.threads),
        "no threads left but the pool after close": phase["threads_after_close"] <= min(s.threads),
    }
    return phase


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="surf_board_2d", help="the vector env's scene")
    ap.add_argument("--num-envs", type=int, default=32)
    ap.add_argument("--steps", type=int, default=1_000_000, help="env steps of the vector env (all boards)")
    ap.add_argument("--scene-3d", default="surf_board_3d_coarse", help="the single env's scene")
    ap.add_argument("--steps-3d", type=int, default=10_000, help="env steps of the single env (0: skip)")
    ap.add_argument("--control-interval", type=int, default=20)
    ap.add_argument("--max-episode-steps", type=int, default=100, help="actions before a reset")
    ap.add_argument("--warmup", type=float, default=0.1, help="fraction of a phase before RSS is compared")
    ap.add_argument("--max-growth", type=float, default=1.0, help="allowed RSS growth after warm-up, %%")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cache-dir", default="out/cache")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    if args.steps < args.num_envs:
        ap.error(f"--steps must be at least --num-envs ({args.num_envs}), got {args.steps}")
    if args.steps_3d < 0:
        ap.error(f"--steps-3d must be >= 0, got {args.steps_3d}")
    if not 0.0 <= args.warmup < 1.0:
        ap.error(f"--warmup must be in [0, 1), got {args.warmup}")
    from tqdm import tqdm

    t0 = time.perf_counter()
    phases = []
    with tqdm(total=args.steps, desc="soak 2D vector env", unit="step", mininterval=2) as bar:
        phases.append(verdict(soak_vector(args, bar), args))
    if args.steps_3d:
        with tqdm(total=args.steps_3d, desc="soak 3D env", unit="step", mininterval=2) as bar:
            phases.append(verdict(soak_single(args, bar), args))
    fresh = {}
    for scene in [args.scene] + ([args.scene_3d] if args.steps_3d else []):
        here = fixed_episode_digest(scene, args.cache_dir, 12345, FRESH_STEPS)
        there = fresh_digest(scene, args.cache_dir, 12345, FRESH_STEPS)
        fresh[scene] = {"this_process": here, "fresh_process": there, "equal": here == there}
    result = {
        "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
        "phases": phases,
        "fresh_process": fresh,
        "wall_s": time.perf_counter() - t0,
    }
    ok = all(all(p["checks"].values()) for p in phases) and all(f["equal"] for f in fresh.values())
    result["pass"] = ok
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "soak.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [
        f"# Soak ({'PASS' if ok else 'FAIL'}), {result['wall_s'] / 60:.1f} min",
        "",
        "| env | steps | episodes ended | RSS start / warm / end MiB | growth | fds before / after close "
        "| threads before / running / after close |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in phases:
        lines.append(
            f"| {p['env']} | {p['steps']:,} | {p['episodes_ended']:,} | {p['rss_start_mib']:.0f} / "
            f"{p['rss_warm_mib']:.1f} / {p['rss_end_mib']:.1f} | {p['rss_growth_pct']:+.2f} % | "
            f"{p['fds_before']} / {p['fds_after_close']} | {p['threads_before']} / "
            f"{p['threads_running'][1]} / {p['threads_after_close']} |"
        )
    lines.append("")
    for p in phases:
        for name, passed in p["checks"].items():
            lines.append(f"- {p['env']}: {name}: {'ok' if passed else 'FAIL'}")
    for scene, f in fresh.items():
        lines.append(
            f"- {scene}: {FRESH_STEPS} actions from seed 12345 after the soak equal a fresh process's: "
            f"{'ok' if f['equal'] else 'FAIL'} ({f['this_process'][:12]})"
        )
    (args.out / "soak.md").write_text("\n".join(lines) + "\n")
    _plot(phases, args.out / "soak.png")
    print("\n".join(lines))
    return 0 if ok else 1


def _plot(phases: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(phases), figsize=(5.5 * len(phases), 3.6), squeeze=False)
    for ax, p in zip(axes[0], phases, strict=True):
        ax.plot(p["rss_steps"], p["rss_mib"], lw=1.5)
        ax.set_title(p["env"], fontsize=9)
        ax.set_xlabel("env steps")
        ax.set_ylabel("resident memory [MiB]")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
