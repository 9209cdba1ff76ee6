"""A small hyperparameter search (Optuna) for the policies that set T: each trial trains with
``baselines.train`` and is scored by ``baselines.evaluate`` on the paper's metric.

    python -m baselines.search --algo sac --env surf_env/SheetWave2D-v0 --trials 12 \\
        --trial-minutes 15 --out out/search/sac_sheet

The objective is held (4.2) of the trial's final model (lower is better): the five targets
Z~ from ``--eval-starts`` kicked starts, an early end charged as in every table
(``baselines.metrics.charged_error``). The sampler is Optuna's TPE, seeded (``--seed``), over
the space of :func:`suggest` (documented there, per algorithm); a trial's suggested values
overwrite the env's entry of ``hyperparams/<algo>.yml``, which supplies everything else.

Resumable: the study is ``--out/study.db`` (SQLite); a rerun runs the trials still missing
up to ``--trials`` complete ones (tested). A trial killed mid-run is left running in the
study; once its heartbeat is 3 min old, the next run marks it failed and tries its values
once more (Optuna's ``RetryHeartbeatStaleTrialCallback``; not exercised by the tests).

Writes, besides each trial's folder ``trial_<n>/`` (the training's outputs and ``eval/``):
``trials.csv`` and ``trials.md`` (every trial, best first),
``best.yml`` (the best trial's entry in the rl-zoo3 format: ``baselines.train --hyperparams
out/.../best.yml``) and ``search.png`` (the objective per trial and the best so far).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Any

from .metrics import PAPER_TARGETS
from .start_kick import add_kick_args, kick_argv

#: Discrete choices of the network, by name (YAML-friendly in best.yml).
NET_ARCHS = {"small": [64, 64], "medium": [256, 256]}


def suggest(trial: Any, algo: str) -> dict[str, Any]:
    """The search space: SB3 keywords plus the pipeline's keys (frame_stack, control_interval).

    - every algorithm: learning_rate log-uniform in [1e-4, 1e-3]; gamma in {0.98, 0.99, 0.995}
      (per action); frame_stack in {1, 4, 8}; control_interval in {10, 20, 40} SPH steps;
      the network small (64, 64) or medium (256, 256);
    - SAC and TQC: batch_size in {128, 256, 512}, tau in {0.005, 0.01, 0.02};
    - PPO: n_steps in {256, 512, 1024} per env, batch_size in {64, 128, 256}, gae_lambda in
      {0.9, 0.95, 0.98}, clip_range in {0.1, 0.2, 0.3}, ent_coef log-uniform in [1e-6, 1e-2].
    """
    params: dict[str, Any] = {
        "learning_rate": trial.suggest_float("learning_rate", 1e-4, 1e-3, log=True),
        "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "frame_stack": trial.suggest_categorical("frame_stack", [1, 4, 8]),
        "control_interval": trial.suggest_categorical("control_interval", [10, 20, 40]),
    }
    net = trial.suggest_categorical("net_arch", sorted(NET_ARCHS))
    if algo in ("sac", "tqc"):
        params["batch_size"] = trial.suggest_categorical("batch_size", [128, 256, 512])
        params["tau"] = trial.suggest_categorical("tau", [0.005, 0.01, 0.02])
        params["policy_kwargs"] = {"net_arch": NET_ARCHS[net]}
    elif algo == "ppo":
        params["n_steps"] = trial.suggest_categorical("n_steps", [256, 512, 1024])
        params["batch_size"] = trial.suggest_categorical("batch_size", [64, 128, 256])
        params["gae_lambda"] = trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98])
        params["clip_range"] = trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3])
        params["ent_coef"] = trial.suggest_float("ent_coef", 1e-6, 1e-2, log=True)
        params["policy_kwargs"] = {"net_arch": {"pi": NET_ARCHS[net], "vf": NET_ARCHS[net]}}
    else:
        raise ValueError(f"algo must be sac, tqc or ppo, got {algo!r}")
    return params


def entry(algo: str, env_id: str, params: dict[str, Any], base_file: Path | None = None) -> dict[str, Any]:
    """The env's entry of the algorithm's hyperparameter file with ``params`` over it."""
    from .agents import load_hyperparams

    merged = dict(load_hyperparams(algo, env_id, base_file))
    merged.update(params)
    return merged


def write_entry(path: Path, env_id: str, hyper: dict[str, Any], note: str) -> Path:
    import yaml

    path.write_text(f"# {note}\n" + yaml.safe_dump({env_id: hyper}, sort_keys=True))
    return path


def _objective(args: argparse.Namespace, env_id: str) -> Any:
    from . import evaluate, train

    def objective(trial: Any) -> float:
        params = suggest(trial, args.algo)
        folder = args.out / f"trial_{trial.number}"
        folder.mkdir(parents=True, exist_ok=True)
        hyper_file = write_entry(
            folder / "hyperparams.yml",
            env_id,
            entry(args.algo, env_id, params, args.hyperparams),
            f"trial {trial.number} of {args.out}",
        )
        common = ["--threads", str(args.threads)] if args.threads else []
        if args.episode_time is not None:
            common += ["--episode-time", str(args.episode_time)]
        kick = kick_argv(args)
        run = train.main(
            ["--algo", args.algo, "--env", env_id, "--hyperparams", str(hyper_file)]
            + ["--minutes", str(args.trial_minutes), "--steps", str(args.trial_steps)]
            + ["--seed", str(args.seed), "--eval-every", str(args.eval_every), "--eval-episodes", "2"]
            + ["--out", str(folder)]
            + common
            + kick
            + (["--controller", args.controller] if args.controller else [])
        )
        summary = evaluate.main(
            ["--policy", str(folder / "model.zip"), "--scene", run["scene"], "--label", "eval"]
            + ["--episodes", str(args.eval_starts), "--seed", str(args.seed + 50_000)]
            + ["--targets", *map(str, args.targets), "--out", str(folder)]
            + common
            + kick
        )
        trial.set_user_attr("steps_trained", run["steps_trained"])
        trial.set_user_attr("train_wall_s", run["wall_seconds"])
        trial.set_user_attr("eps_bar", summary["eps_bar"])
        trial.set_user_attr("reason_counts", summary["reason_counts"])
        value = float(summary["eps_bar_held"])
        if not math.isfinite(value):
            raise ValueError(f"trial {trial.number}: held (4.2) is {value}")
        return value

    return objective


def write_report(study: Any, out: Path, algo: str, env_id: str, base_file: Path | None) -> str:
    """trials.csv, trials.md, best.yml and search.png of the study so far; returns the Markdown."""
    import optuna

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    done.sort(key=lambda t: t.value)
    keys = sorted({k for t in study.trials for k in t.params})
    with open(out / "trials.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "state", "held_4_2", "eps_bar", "steps", "train_wall_s", *keys])
        for t in sorted(study.trials, key=lambda t: t.number):
            a = t.user_attrs
            w.writerow(
                [
                    t.number,
                    t.state.name,
                    t.value,
                    a.get("eps_bar"),
                    a.get("steps_trained"),
                    a.get("train_wall_s"),
                ]
                + [t.params.get(k) for k in keys]
            )
    lines = [
        f"## Hyperparameter search: {algo} on {env_id} ({len(done)} trials complete, "
        f"{len(study.trials) - len(done)} other)",
        "",
        "Objective: held (4.2) of the trial's final model (lower is better).",
        "",
        "| trial | held (4.2) | (4.2) | steps | training wall (s) | ends | " + " | ".join(keys) + " |",
        "|---" * (6 + len(keys)) + "|",
    ]
    for t in done:
        a = t.user_attrs
        ends = ", ".join(f"{k} {v}" for k, v in sorted(a.get("reason_counts", {}).items()))
        lines.append(
            f"| {t.number} | {t.value:.4f} | {a.get('eps_bar', float('nan')):.4f} "
            f"| {a.get('steps_trained')} | {a.get('train_wall_s')} | {ends} | "
            + " | ".join(str(t.params.get(k, "")) for k in keys)
            + " |"
        )
    text = "\n".join(lines) + "\n"
    (out / "trials.md").write_text(text)
    if done:
        best = done[0]
        params = suggest(optuna.trial.FixedTrial(best.params), algo)
        write_entry(
            out / "best.yml",
            env_id,
            entry(algo, env_id, params, base_file),
            f"best of {len(done)} trials of {out} (trial {best.number}, held (4.2) {best.value:.4f})",
        )
        _plot(done, out / "search.png", f"{algo} on {env_id}")
    return text


def _plot(done: list[Any], path: Path, title: str) -> None:
    try:
        import matplotlib
    except ImportError:  # in the [train] extra
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trials = sorted(done, key=lambda t: t.number)
    x = [t.number for t in trials]
    y = [t.value for t in trials]
    best = [min(y[: k + 1]) for k in range(len(y))]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(x, y, "o", label="trial")
    ax.step(x, best, where="post", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("held (4.2) (m)")
    ax.set_title(f"hyperparameter search: {title}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--algo", choices=("ppo", "sac", "tqc"), required=True)
    ap.add_argument("--env", default="surf_env/SheetWave2D-v0", help="a registered env id")
    ap.add_argument(
        "--hyperparams", type=Path, default=None, help="base YAML (default hyperparams/<algo>.yml)"
    )
    ap.add_argument("--controller", choices=("external", "ode_residual"), default=None)
    ap.add_argument("--trials", type=int, default=12, help="complete trials to reach (resumes a study)")
    ap.add_argument("--trial-minutes", type=float, default=15.0, help="training wall time per trial")
    ap.add_argument(
        "--trial-steps", type=int, default=1_000_000, help="training steps per trial (upper bound)"
    )
    ap.add_argument("--eval-every", type=int, default=20_000, help="steps between the training's evaluations")
    ap.add_argument("--eval-starts", type=int, default=2, help="kicked starts per target in the objective")
    ap.add_argument("--targets", type=float, nargs="+", default=list(PAPER_TARGETS))
    ap.add_argument(
        "--episode-time", type=float, default=None, help="seconds of control (default: the scene's)"
    )
    add_kick_args(ap, "start", velocity=0.3, pitch_rate=0.5)
    ap.add_argument("--seed", type=int, default=0, help="the sampler's, the trainings' and the starts' seed")
    ap.add_argument("--threads", type=int, default=None, help="Rust threads per trial (default: all cores)")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    for name in ("trials", "trial_steps", "eval_every", "eval_starts"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if not args.trial_minutes > 0:
        ap.error(f"--trial-minutes must be > 0, got {args.trial_minutes}")
    try:
        import optuna
    except ImportError:
        ap.error("the search needs Optuna: pip install '.[train]'")
    import warnings

    # the heartbeat (a killed trial is retried) is marked experimental
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    import surf_env

    if args.env not in dict(surf_env.ENV_SCENES):
        ap.error(f"--env must be one of {sorted(dict(surf_env.ENV_SCENES))}, got {args.env!r}")
    args.out.mkdir(parents=True, exist_ok=True)
    meta = {k: v for k, v in vars(args).items() if k not in ("trials", "out", "threads")}
    # The pose kick came later: unset, it is left out, so earlier searches resume.
    meta = {k: v for k, v in meta.items() if not (k in ("start_offset", "start_pitch") and v == 0.0)}
    meta = json.loads(json.dumps(meta, default=str))
    meta_path = args.out / "search.json"
    if meta_path.exists() and json.loads(meta_path.read_text()) != meta:
        ap.error(
            f"{args.out} holds a search of {meta_path.read_text().strip()}; "
            "this one differs: use another --out"
        )
    meta_path.write_text(json.dumps(meta) + "\n")
    storage = optuna.storages.RDBStorage(
        f"sqlite:///{(args.out / 'study.db').resolve()}",
        heartbeat_interval=60,
        grace_period=180,
        heartbeat_stale_trial_callback=optuna.storages.RetryHeartbeatStaleTrialCallback(max_retry=1),
    )
    study = optuna.create_study(
        study_name=f"{args.algo}_{args.env}",
        storage=storage,
        load_if_exists=True,
        direction="minimize",
    )
    # A resumed search must not draw again what the first run drew: the sampler's stream is
    # keyed by the trials already in the study (a fresh study keeps the plain --seed).
    study.sampler = optuna.samplers.TPESampler(seed=args.seed + len(study.trials))
    complete = sum(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)
    if complete < args.trials:
        study.optimize(_objective(args, args.env), n_trials=args.trials - complete, catch=(ValueError,))
    text = write_report(study, args.out, args.algo, args.env, args.hyperparams)
    print(text)
    return text


if __name__ == "__main__":
    main()
