"""Evaluates a policy by the paper's positional error: (4.1) per target Z~, (4.2) over them.

    python -m baselines.evaluate --policy ode     # the paper's controller (mu 5, theta~ -0.07)
    python -m baselines.evaluate --policy none    # no control (T = 0.5)
    python -m baselines.evaluate --policy out/baselines/train/ppo/model.zip

One episode per target and seed (fixed seeds: seed + 1000 k for episode k), Z from the
per-SPH-step trace. The env and the built-in controllers are deterministic, so repeated episodes
differ only if their starts do: ``--warmup 0 20 40`` runs one episode per target per warm-up
length (SPH steps at the mode's neutral action before control starts: T = 0.5, or the ODE
controller itself for ``ode-env`` and residual models), and the summary gives (4.2) of each
such replica and their spread. Writes to --out/<label>/: ``episodes.csv`` (one row per episode),
``summary.json`` (read by ``baselines.report``), ``results.md`` and ``z_of_t.png`` (Z(t) per
target, like the paper's Figure 7).
"""

from __future__ import annotations

import argparse
import csv
import json
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import surf_env
from surf_env._common import build_tag

from .backends import make_backend
from .episodes import Episode, run_episode
from .metrics import PAPER_TARGETS, WORST_CHARGED, held_from_run, mean_over_targets, worst_error
from .nudge_policy import NudgePolicy
from .ode_policy import OdeLaw
from .plots import plot_z_of_t
from .policies import PolicySpec, policy_spec
from .profiles import add_profile_argument
from .start_kick import add_kick_args, kick_kwargs, start_kick
from .sweep import HELD_RULE

DEFAULT_SCENE = "surf_board_2d"


def evaluate(
    spec: PolicySpec,
    scene: str = DEFAULT_SCENE,
    targets: Sequence[float] = PAPER_TARGETS,
    seed: int = 0,
    episodes: int = 1,
    warmup_steps: int | Sequence[int] = 0,
    episode_time: float | None = None,
    control_interval: int | None = None,
    cache_dir: str | None = None,
    threads: int | None = None,
    progress: bool = True,
    start_velocity: float = 0.0,
    start_pitch_rate: float = 0.0,
    start_offset: float = 0.0,
    start_pitch: float = 0.0,
    backend: Any = None,
    profile: str | None = None,
) -> tuple[list[Episode], dict[str, Any]]:
    """Runs the episodes and returns them with the summary (per-target (4.1), (4.2)). A
    sequence of ``warmup_steps`` gives one episode per target per entry (``episodes`` is then
    its length). ``start_velocity`` / ``start_pitch_rate`` kick the board at each start, and
    ``start_offset`` / ``start_pitch`` move and tilt it, by amounts drawn from the episode's
    seed (``SurfEnv``'s start perturbation). With a
    ``backend`` other than local (``baselines.backends``), each episode is a task of its own,
    started from the relaxed flow this process sends once; the episodes are the same bit for
    bit."""
    if isinstance(warmup_steps, (int, np.integer)):
        warmups = [int(warmup_steps)] * episodes
    else:
        warmups = [int(w) for w in warmup_steps]
        episodes = len(warmups)
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if min(warmups) < 0:
        raise ValueError(f"warmup_steps must be >= 0, got {warmups}")
    if not targets:
        raise ValueError("targets must name at least one Z~")
    interval = control_interval or spec.control_interval
    env_kw = dict(
        scene=scene,
        controller=spec.controller,
        control_interval=interval,
        t_range=spec.t_range,
        episode_time=episode_time,
        start_jitter_steps=0,
        record_trace=True,
        overrides=spec.overrides,
        profile=profile,
        cache_dir=cache_dir,
        start_velocity=start_velocity,
        start_pitch_rate=start_pitch_rate,
        start_offset=start_offset,
        start_pitch=start_pitch,
    )
    env = surf_env.SurfEnv(**env_kw, num_threads=threads)
    policy = spec.build(env)
    law = getattr(policy, "law", None)
    if law is None and spec.controller in ("ode", "ode_residual"):
        law = OdeLaw.from_scene_toml(env.facts.info["scene_toml"])  # the built-in controller's
    law_used = {} if law is None else {"mu": law.mu, "theta_tilde": law.theta_tilde}
    if isinstance(policy, NudgePolicy):
        law_used["k_nudge"] = policy.k_nudge
    if "offset" in spec.meta:
        law_used["offset"] = spec.meta["offset"]
    total = len(targets) * episodes * env.facts.max_steps if episode_time is None else None
    if total is None:
        total = len(targets) * episodes * int(round(episode_time / env.facts.dt))
    runs: list[Episode] = []
    started = time.perf_counter()
    starts = [
        (k, i, tz, seed + 1000 * k + i, warmups[k]) for k in range(episodes) for i, tz in enumerate(targets)
    ]
    with tqdm(total=total, unit="SPH step", desc=spec.label, disable=not progress, mininterval=1.0) as bar:
        if backend is None or backend.name == "local":
            for _, _, tz, episode_seed, warmup in starts:
                before = bar.n
                e = run_episode(env, policy, tz, episode_seed, warmup, bar.update)
                runs.append(e)
                # an episode ending early skips the rest of its budget
                bar.update(env.facts.max_steps - (bar.n - before) if episode_time is None else 0)
                bar.set_postfix(last=f"Z~={tz:g}: {e.error:.3g} ({e.reason})")
        else:
            items = [(spec, env_kw, start) for start in starts]
            done: dict[tuple[int, int], Episode] = {}
            for key, e in backend.map_unordered(episode_task, items, env.relaxed_snapshot()):
                done[key] = e
                bar.update(env.facts.max_steps)
                bar.set_postfix(last=f"Z~={e.target_z:g}: {e.error:.3g} ({e.reason})")
            runs = [done[(k, i)] for k, i, *_ in starts]
    wall = time.perf_counter() - started
    env.close()
    per_target = {f"{tz:g}": float(np.mean([e.error for e in runs if e.target_z == tz])) for tz in targets}
    held = held_summary([(e.target_z, e.error_held) for e in runs], targets, episodes)
    summary = {
        "label": spec.label,
        "scene": scene,
        "profile": env.facts.info["profile"],
        "controller": spec.controller,
        "control_interval": interval,
        "policy_meta": spec.meta,
        "law": law_used,
        "seed": seed,
        "episodes_per_target": episodes,
        "warmup_steps": warmups,
        "start_kick": start_kick(start_velocity, start_pitch_rate, start_offset, start_pitch),
        "per_target": per_target,
        "eps_bar": mean_over_targets(per_target.values()),
        **held,
        "mean_duration_s": float(np.mean([e.duration for e in runs])),
        "reasons": sorted({e.reason for e in runs}),
        "reason_counts": {r: sum(e.reason == r for e in runs) for r in sorted({e.reason for e in runs})},
        "wall_seconds": round(wall, 1),
        "build": build_tag(),  # the simulator build: numbers move with the physics
    }
    return runs, summary


def episode_task(
    item: tuple[Any, ...], snapshot: bytes | None, threads: int
) -> tuple[tuple[int, int], Episode]:
    """A backend's task: one episode (replica k, target i) of a policy in a fresh env started
    from ``snapshot``; the policy is built afresh (policies carry no state across episodes)."""
    spec, env_kw, (k, i, tz, episode_seed, warmup) = item
    env = surf_env.SurfEnv(**env_kw, num_threads=threads)
    if snapshot is not None:
        env.use_relaxed_snapshot(snapshot)
    e = run_episode(env, spec.build(env), tz, episode_seed, warmup)
    env.close()
    return (k, i), e


def held_summary(
    errors: list[tuple[float, float]], targets: Sequence[float], episodes: int
) -> dict[str, Any]:
    """The held columns of a summary from each run's (Z~, held (4.1)), runs in the order
    episode k over the targets: per target, (4.2), and the spread over the replicas."""
    held = {f"{tz:g}": float(np.mean([e for t, e in errors if t == tz])) for tz in targets}
    n_t = len(targets)
    replicas = [mean_over_targets([e for _, e in errors[k * n_t : (k + 1) * n_t]]) for k in range(episodes)]
    return {
        # (4.1) over the full episode length after an early end: the exit error held after
        # leaving the domain, the worst error after a capsize or blow-up (metrics.charged_error)
        "held_rule": HELD_RULE,
        "per_target_held": held,
        "eps_bar_held": mean_over_targets(held.values()),
        "eps_bar_held_replicas": replicas,
        "eps_bar_held_std": float(np.std(replicas, ddof=1)) if episodes > 1 else None,
    }


def recharge(folder: Path) -> bool:
    """Re-charges a stored evaluation (``episodes.csv``, ``summary.json``) of an older held rule
    by :data:`HELD_RULE`, from each episode's (4.1) and length; returns whether it changed."""
    summary = json.loads((folder / "summary.json").read_text())
    if summary.get("held_rule") == HELD_RULE:
        return False
    with open(folder / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    facts = surf_env.SurfEnv(scene=summary["scene"], controller="ode").facts
    errors = []
    for r in rows:
        tz = float(r["target_z"])
        if r["reason"] in WORST_CHARGED:
            worst = worst_error(facts.z_min, facts.z_max, tz)
            held = held_from_run(float(r["error_4_1"]), int(r["sph_steps"]) + 1, facts.max_steps + 1, worst)
            r["error_held"] = f"{held:.6e}"
        errors.append((tz, float(r["error_held"])))
    if any(r["reason"] in WORST_CHARGED for r in rows):
        # the unchanged episodes enter at their stored precision (7 significant digits)
        targets = [float(t) for t in summary["per_target"]]
        summary.update(held_summary(errors, targets, summary["episodes_per_target"]))
    else:
        summary["held_rule"] = HELD_RULE
    with open(folder / "episodes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return True


def write_outputs(runs: list[Episode], summary: dict[str, Any], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "episodes.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            [
                "target_z",
                "seed",
                "error_4_1",
                "error_held",
                "duration_s",
                "sph_steps",
                "actions",
                "reason",
                "wall_s",
            ]
        )
        for e in runs:
            w.writerow(
                [
                    e.target_z,
                    e.seed,
                    f"{e.error:.6e}",
                    f"{e.error_held:.6e}",
                    f"{e.duration:.4f}",
                    len(e.z) - 1,
                    e.actions,
                    e.reason,
                    f"{e.wall_seconds:.2f}",
                ]
            )
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    cols = list(summary["per_target"])
    lines = [
        f"# {summary['label']} on {summary['scene']}",
        "",
        "| Z~ | " + " | ".join(cols) + " | mean (4.2) |",
        "|---|" + "---|" * (len(cols) + 1),
        "| (4.1) | "
        + " | ".join(f"{summary['per_target'][c]:.3e}" for c in cols)
        + f" | {summary['eps_bar']:.3e} |",
        "| (4.1), exit error held to the time limit | "
        + " | ".join(f"{summary['per_target_held'][c]:.3e}" for c in cols)
        + f" | {summary['eps_bar_held']:.3e} |",
        "",
        f"Control interval {summary['control_interval']} SPH steps, seed {summary['seed']}, "
        f"{summary['episodes_per_target']} episode(s) per target (warm-ups {summary['warmup_steps']}), "
        f"mean run {summary['mean_duration_s']:.2f} s "
        f"(ended by {', '.join(summary['reasons'])}), wall {summary['wall_seconds']} s.",
        ""
        if summary["eps_bar_held_std"] is None
        else f"(4.2) held per replica: {', '.join(f'{x:.3e}' for x in summary['eps_bar_held_replicas'])} "
        f"(std {summary['eps_bar_held_std']:.1e}).\n",
    ]
    (out / "results.md").write_text("\n".join(lines))
    plot_z_of_t(
        runs,
        f"{summary['label']} on {summary['scene']}: (4.2) = {summary['eps_bar']:.3e}",
        out / "z_of_t.png",
    )


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", help="ode, ode-env, ode-offset, nudge, none, random, or a model .zip")
    ap.add_argument("--mu", type=float, default=None, help="ODE policies: mu (default: the scene's, 5)")
    ap.add_argument("--theta-tilde", type=float, default=None, help="ODE policies: theta~ (default -0.07)")
    ap.add_argument("--k-nudge", type=float, default=0.3, help="nudge: gain of theta~_dot = k (Z - Z~)")
    ap.add_argument(
        "--offset", type=float, default=0.0, help="ode-offset: the constant dT added to the ODE's T"
    )
    ap.add_argument("--label", default=None, help="output folder name (default: the policy's label)")
    ap.add_argument("--scene", default=DEFAULT_SCENE)
    ap.add_argument("--targets", type=float, nargs="+", default=list(PAPER_TARGETS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=1, help="episodes per target")
    ap.add_argument(
        "--warmup",
        type=int,
        nargs="+",
        default=[0],
        help="SPH steps at the neutral action before control starts; several values: one "
        "episode per target per value (replaces --episodes)",
    )
    ap.add_argument(
        "--episode-time", type=float, default=None, help="seconds of control (default: the scene's)"
    )
    ap.add_argument(
        "--control-interval", type=int, default=None, help="SPH steps per action (default: the policy's)"
    )
    ap.add_argument("--threads", type=int, default=None)
    add_kick_args(ap, "start")
    add_profile_argument(ap)
    ap.add_argument("--cache-dir", default=None)
    ap.add_argument(
        "--ray",
        default=None,
        metavar="ADDRESS",
        help="each episode a Ray task: 'auto', 'local' (a local runtime of --workers CPUs) or an address",
    )
    ap.add_argument("--workers", type=int, default=2, help="CPUs of a --ray local runtime")
    ap.add_argument("--out", type=Path, default=Path("out/baselines/eval"))
    ap.add_argument(
        "--recharge",
        type=Path,
        nargs="+",
        default=None,
        help="re-charge stored evaluation folders by the current held rule (runs nothing)",
    )
    args = ap.parse_args(argv)
    if args.recharge:
        for folder in args.recharge:
            print(f"{folder}: {'re-charged' if recharge(folder) else 'already current'}")
        return {}
    if args.policy is None:
        ap.error("--policy is required (or --recharge FOLDER...)")
    spec = policy_spec(args.policy, args.mu, args.theta_tilde, args.k_nudge, args.seed, args.offset)
    if args.label:
        spec.label = args.label
    backend = None if args.ray is None else make_backend(args.ray, args.workers)
    runs, summary = evaluate(
        spec,
        scene=args.scene,
        targets=args.targets,
        seed=args.seed,
        episodes=args.episodes,
        warmup_steps=args.warmup if len(args.warmup) > 1 else args.warmup[0],
        episode_time=args.episode_time,
        control_interval=args.control_interval,
        cache_dir=args.cache_dir,
        threads=args.threads,
        **kick_kwargs(args),
        backend=backend,
        profile=args.profile,
    )
    if backend is not None:
        backend.shutdown()
    # The command that made it, so that a later build can rerun the row as it was run.
    given = sys.argv[1:] if argv is None else list(argv)
    summary["command"] = shlex.join(["python", "-m", "baselines.evaluate", *given])
    out = args.out / spec.label.replace(":", "_").replace("/", "_").replace(" ", "_")
    write_outputs(runs, summary, out)
    print((out / "results.md").read_text())
    return summary


if __name__ == "__main__":
    main()
