"""Z(t) per target for one policy, like the paper's Figure 7 (matplotlib, Agg: no display)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .episodes import Episode


def plot_z_of_t(episodes: Sequence[Episode], title: str, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    targets = sorted({e.target_z for e in episodes})
    for k, tz in enumerate(targets):
        colour = colours[k % len(colours)]
        for j, e in enumerate(x for x in episodes if x.target_z == tz):
            t = [m * e.dt for m in range(len(e.z))]
            label = f"Z~ = {tz:g} ({e.reason}, {e.duration:.2f} s)" if j == 0 else None
            ax.plot(t, e.z, color=colour, lw=1.2, label=label)
        ax.axhline(tz, color=colour, ls="--", lw=0.8)
    ax.set_xlabel("t since the start of control (s)")
    ax.set_ylabel("Z (m)")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_learning_curve(run_dir: Path, title: str) -> Path | None:
    """``learning_curve.png`` of a training run, two panels against environment steps: the
    mean evaluation return (EvalCallback's ``evaluations.npz``, +- its standard deviation) and
    the training episodes' mean return (``progress.csv``); below, the episodes' mean length in
    actions, the time the boards are held (a return alone misleads: an episode that ends early
    sums fewer interval errors). None if neither file was written yet."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    run_dir = Path(run_dir)
    fig, (ax, lax) = plt.subplots(2, 1, figsize=(6.4, 5.4), sharex=True, height_ratios=(3, 2))
    drawn = False
    progress = run_dir / "progress.csv"
    if progress.exists():
        with open(progress, newline="") as f:
            rows = [r for r in csv.DictReader(f) if r.get("rollout/ep_rew_mean")]
        if rows:
            x = [float(r["time/total_timesteps"]) for r in rows]
            y = [float(r["rollout/ep_rew_mean"]) for r in rows]
            ax.plot(x, y, lw=1, alpha=0.7, label="training episodes (mean return)")
            if all(r.get("rollout/ep_len_mean") for r in rows):
                lax.plot(
                    x, [float(r["rollout/ep_len_mean"]) for r in rows], lw=1, alpha=0.7, label="training"
                )
            drawn = True
    evaluations = run_dir / "evaluations.npz"
    if evaluations.exists():
        d = np.load(evaluations)
        mean, std = d["results"].mean(axis=1), d["results"].std(axis=1)
        ax.errorbar(
            d["timesteps"], mean, yerr=std, fmt="o-", ms=3, capsize=2, label="evaluation (deterministic)"
        )
        lax.plot(d["timesteps"], d["ep_lengths"].mean(axis=1), "o-", ms=3, label="evaluation")
        drawn = True
    if not drawn:
        plt.close(fig)
        return None
    lax.set_xlabel("environment steps")
    ax.set_ylabel("return (-sum of interval errors, m)")
    lax.set_ylabel("episode length (actions)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    lax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    lax.grid(alpha=0.3)
    path = run_dir / "learning_curve.png"
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_seed_curves(
    run_dirs: Sequence[Path], title: str, path: Path, reference: dict[str, float] | None = None
):
    """The evaluation curves of several training runs (seeds) in one plot: the mean evaluation
    return per interval (EvalCallback's ``evaluations.npz``) divided by the intervals of an
    episode, i.e. the mean |Z - Z~| of the evaluation episodes, against environment steps;
    ``reference`` adds horizontal lines (label -> held (4.2) of a fixed law)."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for k, run_dir in enumerate(run_dirs):
        run_dir = Path(run_dir)
        d = np.load(run_dir / "evaluations.npz")
        intervals = d["ep_lengths"].mean(axis=1)
        meta = run_dir / "run.json"
        label = f"seed {json.loads(meta.read_text())['seed']}" if meta.exists() else run_dir.name
        error = -d["results"].mean(axis=1) / np.maximum(intervals, 1)
        ax.plot(d["timesteps"], error, "o-", ms=3, color=f"C{k}", label=label)
    for k, (label, value) in enumerate((reference or {}).items()):
        ax.axhline(value, color="0.3", ls=["--", ":", "-."][k % 3], lw=1, label=label)
    ax.set_yscale("log")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("evaluation: mean |Z - Z~| per interval (m)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description="Evaluation curves of several training runs in one PNG.")
    ap.add_argument("runs", nargs="+", type=Path, help="training folders (baselines.train --out)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--title", default="")
    ap.add_argument(
        "--reference",
        action="append",
        default=[],
        metavar="LABEL=VALUE",
        help="a horizontal line, e.g. 'ODE (5, -0.07)=0.197'",
    )
    args = ap.parse_args()
    refs = {}
    for item in args.reference:
        label, _, value = item.rpartition("=")
        if not label:
            ap.error(f"--reference must be LABEL=VALUE, got {item!r}")
        refs[label] = float(value)
    print(plot_seed_curves(args.runs, args.title, args.out, refs))
