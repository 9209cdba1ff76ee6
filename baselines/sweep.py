"""The paper's Table 1: (4.2) for every mu x theta~, each over the targets Z~, with the
cumulative errors, beside the paper's numbers.

    python -m baselines.sweep --out out/baselines/sweep_2d                              # 2D, 180 runs
    python -m baselines.sweep --scene surf_board_3d_coarse --out out/baselines/sweep_3d_coarse
    python -m baselines.sweep --scene surf_board_3d --out out/baselines/sweep_3d        # the paper's 3D: slow

Each run is the env's built-in ODE controller (``controller="ode"``, the Rust (2.7)+(2.13) at
every SPH step) with ``control.mu`` and ``control.theta_tilde`` set as scene overrides, started
at the release (no warm-up). Runs go on --workers threads, one ``SurfEnv`` each (the GIL is
released while Rust steps): ``SurfVectorEnv`` takes one set of scene overrides for all its
envs, so it cannot hold different (mu, theta~) cells, and a batch of one cell's targets would
idle once its shortest run ended. Resumable: each finished run is one JSON line of
``runs.jsonl``; a restarted sweep skips the runs found there. The tables are written to
``table.md``, ``table.csv`` and ``table.png`` (``baselines.table1``, which also redraws them
from a store, partial or complete, without running anything).
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

import surf_env
from surf_env._common import build_tag

from .backends import LocalBackend, make_backend
from .metrics import (
    PAPER_TARGETS,
    WORST_CHARGED,
    charged_error,
    held_from_run,
    positional_error,
    positional_error_held,
    worst_error,
)
from .policies import control_overrides
from .profiles import add_profile_argument, profile_in_force
from .table1 import PAPER_MUS, PAPER_THETAS, load_runs, render_tables, run_key, write_report

__all__ = ["load_runs", "render_tables", "run_key", "sweep", "run_one"]

DEFAULT_SCENE = "surf_board_2d"
#: SPH steps per env call: the Rust controller runs at every step regardless; this only sets
#: how often Python looks (and a run ends within its interval).
CALL_INTERVAL = 500
#: How ``error_held`` charges an early end (``metrics.charged_error``); runs stored under an
#: older rule (the exit error held after every end) are re-charged when a sweep loads them.
HELD_RULE = "exit error after left_domain, worst error after capsized/blow_up"


def recharge(
    runs: dict[str, dict[str, Any]], scene: str, episode_time: float | None, profile: str | None = None
) -> bool:
    """Re-charges ``error_held`` of stored runs of an older rule by :data:`HELD_RULE`, from their
    (4.1) and length (the trace is not stored); returns whether any changed."""
    # runs of builds before error_held existed lack it (and their exit error): left as they are
    old = [r for r in runs.values() if "error_held" in r and r.get("held_rule") != HELD_RULE]
    if not old:
        return False
    facts = surf_env.SurfEnv(scene=scene, controller="ode", episode_time=episode_time, profile=profile).facts
    samples = facts.max_steps + 1
    for r in old:
        worst = worst_error(facts.z_min, facts.z_max, r["target_z"])
        if r["reason"] in WORST_CHARGED:
            run_samples = int(round(r["duration_s"] / facts.dt)) + 1
            r["error_held"] = held_from_run(r["error_4_1"], run_samples, samples, worst)
        r["held_rule"], r["worst_error"] = HELD_RULE, worst
    return True


def run_one(
    scene: str,
    mu: float,
    theta: float,
    target: float,
    episode_time: float | None,
    cache_dir: str | None,
    profile: str | None = None,
    snapshot: bytes | None = None,
    threads: int = 1,
) -> dict[str, Any]:
    """One controlled run of the built-in ODE controller (from ``snapshot``, the relaxed flow's
    bytes, if given, on ``threads`` rayon threads: the result does not depend on either);
    returns its JSON row."""
    started = time.perf_counter()
    env = surf_env.SurfEnv(
        scene=scene,
        controller="ode",
        control_interval=CALL_INTERVAL,
        episode_time=episode_time,
        start_jitter_steps=0,
        record_trace=True,
        overrides=control_overrides(mu=mu, theta_tilde=theta),
        profile=profile,
        cache_dir=cache_dir,
        num_threads=threads,
    )
    if snapshot is not None:
        env.use_relaxed_snapshot(snapshot)
    _, info = env.reset(seed=0, options={"target_z": target, "warmup_steps": 0})
    z = [info["Z"]]
    while True:
        _, _, terminated, truncated, info = env.step(env.action_space.sample() * 0)
        z.extend(info["Z_trace"].tolist())
        if terminated or truncated:
            break
    env.close()
    reason = info.get("reason", "time_limit")
    worst = worst_error(env.facts.z_min, env.facts.z_max, target)
    charge = charged_error(reason, z[-1] - target, worst)
    return {
        "mu": mu,
        "theta_tilde": theta,
        "target_z": target,
        "error_4_1": positional_error(z, target),
        # (4.1) to the time limit, the exit error held after leaving the domain, the worst error
        # after a capsize or blow-up (ranks runs that end early fairly)
        "error_held": positional_error_held(z, target, env.facts.max_steps + 1, charge),
        "held_rule": HELD_RULE,
        "worst_error": worst,
        "duration_s": (len(z) - 1) * env.facts.dt,
        "reason": reason,
        "wall_s": round(time.perf_counter() - started, 2),
        "build": build_tag(),
    }


def sweep_task(item: tuple[Any, ...], snapshot: bytes | None, threads: int) -> dict[str, Any]:
    """A backend's task: ``run_one`` of an item (scene, mu, theta~, Z~, episode time, cache,
    profile)."""
    return run_one(*item, snapshot=snapshot, threads=threads)


def sweep(
    out: Path,
    scene: str = DEFAULT_SCENE,
    mus: Sequence[float] = PAPER_MUS,
    thetas: Sequence[float] = PAPER_THETAS,
    targets: Sequence[float] = PAPER_TARGETS,
    episode_time: float | None = None,
    workers: int = 2,
    cache_dir: str | None = None,
    progress: bool = True,
    backend: Any = None,
    profile: str | None = None,
) -> dict[str, dict[str, Any]]:
    """Runs the missing runs of the grid on ``backend`` (default: ``workers`` threads here; see
    ``baselines.backends``), appending each to out/runs.jsonl as it finishes; returns all runs."""
    backend = backend or LocalBackend(workers)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "runs.jsonl"
    meta = {"scene": scene, "episode_time": episode_time, "profile": profile_in_force(scene, profile)}
    meta_path = out / "sweep.json"
    if meta_path.exists():
        old = json.loads(meta_path.read_text())
        # A store from before the switch to the robust default ran every board scene under the
        # paper's scheme.
        old.setdefault("profile", "paper")
        if old != meta:
            raise ValueError(f"{out} holds a sweep of {old}; this one is {meta}: use another --out")
    meta_path.write_text(json.dumps(meta) + "\n")
    runs = load_runs(path)
    if recharge(runs, scene, episode_time, profile):
        tmp = path.with_suffix(".tmp")
        tmp.write_text("".join(json.dumps(r) + "\n" for r in runs.values()))
        tmp.replace(path)
    todo = [(mu, th, tz) for mu in mus for th in thetas for tz in targets if run_key(mu, th, tz) not in runs]
    # A cluster's workers get the relaxed flow once through its object store; here each run
    # reads the cache file.
    snapshot = None
    if todo and backend.name != "local":
        probe = surf_env.SurfEnv(
            scene=scene, controller="ode", episode_time=episode_time, cache_dir=cache_dir, profile=profile
        )
        snapshot = probe.relaxed_snapshot()
        probe.close()
    items = [(scene, mu, th, tz, episode_time, cache_dir, profile) for mu, th, tz in todo]
    with (
        open(path, "a") as f,
        tqdm(
            total=len(todo), unit="run", desc=f"sweep {scene} ({backend.name})", disable=not progress
        ) as bar,
    ):
        for r in backend.map_unordered(sweep_task, items, snapshot):
            key = run_key(r["mu"], r["theta_tilde"], r["target_z"])
            if key in runs:  # a retried task whose first attempt did report: keep one
                continue
            f.write(json.dumps(r) + "\n")
            f.flush()
            runs[key] = r
            bar.update(1)
            bar.set_postfix(
                last=f"mu={r['mu']:g} th={r['theta_tilde']:g} Z~={r['target_z']:g}: {r['error_4_1']:.3g}"
            )
    return runs


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=DEFAULT_SCENE)
    ap.add_argument("--mu", type=float, nargs="+", default=list(PAPER_MUS))
    ap.add_argument("--theta-tilde", type=float, nargs="+", default=list(PAPER_THETAS))
    ap.add_argument("--targets", type=float, nargs="+", default=list(PAPER_TARGETS))
    ap.add_argument(
        "--episode-time", type=float, default=None, help="seconds of control (default: the scene's)"
    )
    ap.add_argument("--workers", type=int, default=2, help="parallel runs (threads here; local Ray's CPUs)")
    ap.add_argument(
        "--ray",
        default=None,
        metavar="ADDRESS",
        help="run on Ray: 'auto' (the running cluster), 'local' (a local runtime of --workers CPUs) "
        "or a cluster address (needs pip install '.[ray]')",
    )
    ap.add_argument("--ray-cpus-per-task", type=int, default=1, help="CPUs (rayon threads) per Ray task")
    ap.add_argument("--cache-dir", default=None)
    add_profile_argument(ap)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error(f"--workers must be >= 1, got {args.workers}")
    backend = make_backend(args.ray, args.workers, args.ray_cpus_per_task)
    try:
        runs = sweep(
            args.out,
            args.scene,
            args.mu,
            args.theta_tilde,
            args.targets,
            args.episode_time,
            args.workers,
            args.cache_dir,
            backend=backend,
            profile=args.profile,
        )
    finally:
        if hasattr(backend, "shutdown"):
            backend.shutdown()
    text = write_report(args.out, runs, args.scene, args.mu, args.theta_tilde, args.targets)
    print(text)
    return text


if __name__ == "__main__":
    main()
