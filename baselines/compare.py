"""Policies ranked the way the field ranks a few seeds: rliable (Agarwal et al. 2021, "Deep
Reinforcement Learning at the Edge of the Statistical Precipice", NeurIPS).

    python -m baselines.compare --reference "paper's law"=results/eval_surf2d_default/ode_paper_cell \\
        --policy "SAC tuned"=results/eval_surf2d_default/sac_tuned_s0,...sac_tuned_s2 \\
        --policy "no control"=results/eval_surf2d_default/none --out results/compare_surf2d_default

Each folder is an evaluation (``baselines.evaluate``'s ``episodes.csv``). The score of a run is
its held error: (4.1) with the exit error held to the time limit (``error_held``; lower is
better), whose mean over the targets is the held (4.2).
A task is a target Z~; a run is one episode: one start of one training seed, so a policy of
three seeds evaluated on 5 starts per target has 15 runs per task, and its intervals take in
both the seeds and the starts. Reported per policy (and per seed folder):

- the interquartile mean (IQM) of the held error over all runs and tasks, with a stratified
  bootstrap 95 % interval (runs resampled within each task), and the mean the same way;
- the IQM as a fraction of the reference's IQM;
- the probability that a run of the policy holds the board closer than a run of the reference
  on the same task (rliable's probability of improvement: the Mann-Whitney statistic averaged
  over tasks), with its interval; the reference's runs are paired with each seed's (the same
  evaluation seed gives the same starts);
- a performance profile: the fraction of runs whose held error is at most tau, with intervals
  (``profile.png``).

Writes ``compare.md``, ``compare.json`` and ``profile.png`` to ``--out``. Needs the ``train``
extra (rliable, matplotlib).
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

#: Bootstrap resamples of every interval (rliable's examples use 2,000 for the probability of
#: improvement; its bootstrap runs in Python, about 10 ms a resample for a policy here).
REPS = 2_000
#: The score read from each episode.
SCORE = "error_held"


def read_runs(folder: Path) -> dict[float, list[float]]:
    """Target Z~ -> the held errors of the folder's episodes at that target, in file order."""
    path = Path(folder) / "episodes.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not an evaluation folder (baselines.evaluate writes episodes.csv)")
    runs: dict[float, list[float]] = {}
    with path.open() as f:
        for row in csv.DictReader(f):
            runs.setdefault(float(row["target_z"]), []).append(float(row[SCORE]))
    if not runs:
        raise ValueError(f"{path}: no episodes")
    return runs


def held_to_the_end(folders: Sequence[Path]) -> tuple[int, int]:
    """(runs that reached the time limit, runs) over the folders' episodes: beside a held error,
    whether the board was held at all (a run that leaves early at a small error scores well)."""
    held = total = 0
    for folder in folders:
        with (Path(folder) / "episodes.csv").open() as f:
            for row in csv.DictReader(f):
                total += 1
                held += row.get("reason") == "time_limit"
    return held, total


def score_matrix(folders: Sequence[Path]) -> np.ndarray:
    """(runs, tasks) held errors of one policy: each folder's episodes stacked, tasks the
    targets in ascending order. Every folder must have the same targets and episodes per target."""
    per_folder = [read_runs(f) for f in folders]
    targets = sorted(per_folder[0])
    blocks = []
    for folder, runs in zip(folders, per_folder, strict=True):
        if sorted(runs) != targets:
            raise ValueError(f"{folder}: targets {sorted(runs)} differ from {folders[0]}'s {targets}")
        counts = {len(runs[t]) for t in targets}
        if len(counts) != 1:
            raise ValueError(f"{folder}: the targets have different numbers of episodes ({sorted(counts)})")
        blocks.append(np.array([runs[t] for t in targets]).T)
    if len({b.shape for b in blocks}) != 1:
        raise ValueError(f"{[str(f) for f in folders]}: different numbers of episodes per target")
    return np.vstack(blocks)


def _rliable():
    try:
        from rliable import library as rly
        from rliable import metrics
    except ImportError as e:  # pragma: no cover - only without the train extra
        raise SystemExit(f"baselines.compare needs rliable: pip install '.[train]' ({e})") from e
    return rly, metrics


def interval_estimates(
    errors: dict[str, np.ndarray], seed: int = 0, reps: int = REPS
) -> dict[str, dict[str, Any]]:
    """IQM and mean of each policy's held errors with stratified bootstrap 95 % intervals."""
    rly, metrics = _rliable()

    def aggregate(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(x), metrics.aggregate_mean(x)])

    np.random.seed(seed)  # rliable draws from numpy's global generator
    points, cis = rly.get_interval_estimates(errors, aggregate, reps=reps)
    return {
        name: {
            "iqm": float(points[name][0]),
            "iqm_ci": [float(cis[name][0, 0]), float(cis[name][1, 0])],
            "mean": float(points[name][1]),
            "mean_ci": [float(cis[name][0, 1]), float(cis[name][1, 1])],
            "runs_per_task": int(errors[name].shape[0]),
            "tasks": int(errors[name].shape[1]),
        }
        for name in errors
    }


def pairs_with(errors: np.ndarray, reference: np.ndarray) -> bool:
    """Whether the reference's runs pair with a policy's: the same tasks, and the policy's runs
    whole blocks of the reference's (one per seed evaluated from the same starts)."""
    return errors.shape[1] == reference.shape[1] and errors.shape[0] % reference.shape[0] == 0


def improvement(errors: np.ndarray, reference: np.ndarray, seed: int = 0, reps: int = REPS) -> dict[str, Any]:
    """P(a run of the policy holds closer than a run of the reference on the same task), with its
    interval. The reference's runs are tiled to pair with each block of the policy's."""
    rly, metrics = _rliable()
    if not pairs_with(errors, reference):
        raise ValueError(f"runs x tasks {errors.shape} do not pair with the reference's {reference.shape}")
    tiled = np.tile(reference, (errors.shape[0] // reference.shape[0], 1))
    np.random.seed(seed)
    # rliable's scores are higher-is-better: the negated errors.
    point, ci = rly.get_interval_estimates(
        {"pair": (-errors, -tiled)}, metrics.probability_of_improvement, reps=reps
    )
    lo, hi = np.asarray(ci["pair"], dtype=float).ravel()
    return {"p": float(np.asarray(point["pair"]).item()), "ci": [float(lo), float(hi)]}


def profiles(errors: dict[str, np.ndarray], taus: np.ndarray, seed: int = 0):
    """Fraction of runs with held error <= tau, and its 95 % band, per policy."""
    rly, _ = _rliable()
    np.random.seed(seed)
    # fraction of -error > -tau is the fraction of error < tau
    negated = {k: -v for k, v in errors.items()}
    prof, cis = rly.create_performance_profile(negated, -taus, reps=500)
    return prof, cis


def plot_profiles(errors: dict[str, np.ndarray], reference: str, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    every = np.concatenate([v.ravel() for v in errors.values()])
    lo = max(float(every[every > 0].min()) if (every > 0).any() else 1e-3, 1e-4)
    taus = np.geomspace(lo * 0.8, float(every.max()) * 1.25, 60)
    prof, cis = profiles(errors, taus)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for name in errors:
        style = dict(color="black", lw=2.2) if name == reference else dict(lw=1.8)
        (line,) = ax.plot(taus, prof[name], label=name, **style)
        ax.fill_between(taus, cis[name][0], cis[name][1], color=line.get_color(), alpha=0.18, lw=0)
    ax.set_xscale("log")
    ax.set_xlabel("held error of a run, (4.1) with the exit error held, tau [m]")
    ax.set_ylabel("fraction of runs with error <= tau")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Performance profiles (rliable), 95 % stratified bootstrap bands")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def compare(groups: dict[str, list[Path]], reference: str, seed: int = 0, reps: int = REPS) -> dict[str, Any]:
    """The comparison of every group (and every seed folder of a group of several) against the
    reference group."""
    if reference not in groups:
        raise ValueError(f"reference {reference!r} is not among the policies {list(groups)}")
    errors = {name: score_matrix(folders) for name, folders in groups.items()}
    rows = dict(errors)
    row_folders = {name: [str(f) for f in folders] for name, folders in groups.items()}
    for name, folders in groups.items():
        if len(folders) > 1:
            # score_matrix stacked the folders' equal blocks in order: each seed is its block
            # a folder is named by its last part, or by its path where two share that part
            # (the same seed's evaluations from several start sets)
            names = [Path(f).name for f in folders]
            for f, block in zip(folders, np.split(errors[name], len(folders)), strict=True):
                label = Path(f).name if names.count(Path(f).name) == 1 else str(f)
                rows[f"{name}: {label}"] = block
                row_folders[f"{name}: {label}"] = [str(f)]
    shapes = {name: m.shape[1] for name, m in rows.items()}
    if len(set(shapes.values())) != 1:
        raise ValueError(f"the policies were evaluated on different numbers of targets: {shapes}")
    from tqdm import tqdm

    stats: dict[str, dict[str, Any]] = {}
    ref = errors[reference]
    for name, m in tqdm(rows.items(), desc="bootstrap", unit="policy", leave=False):
        s = stats[name] = interval_estimates({name: m}, seed, reps)[name]
        s["folders"] = row_folders[name]
        s["held_to_end"] = list(held_to_the_end([Path(f) for f in row_folders[name]]))
        # the reference's runs pair with a policy's only in whole blocks: a group that does not
        # pair is refused (improvement raises); one folder of a group may have fewer runs per
        # target than a reference of several, and then gets no P(better)
        if name != reference and (name in groups or pairs_with(m, ref)):
            s["improvement"] = improvement(m, ref, seed, reps)
    for s in stats.values():
        s["iqm_ratio"] = s["iqm"] / stats[reference]["iqm"]
    return {"reference": reference, "score": SCORE, "reps": reps, "policies": stats}


def markdown(result: dict[str, Any]) -> str:
    ref = result["reference"]
    lines = [
        "Held error per run ((4.1), exit error held; their mean over targets is the held (4.2)), "
        f"IQM and mean with stratified bootstrap 95 % intervals ({result['reps']:,} resamples; rliable);"
        f" ratio = IQM / IQM of {ref}; P(better) = probability that a run of the "
        f"policy holds closer than a run of {ref} on the same target; held to the end = runs that "
        "reached the time limit (an early exit at a small error scores well by the held error).",
        "",
        "| policy | runs x targets | IQM [95 % CI] | ratio | mean [95 % CI] | P(better than "
        + ref
        + ") [95 % CI] | held to the end |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, s in result["policies"].items():
        imp = s.get("improvement")
        p = "" if imp is None else f"{imp['p']:.2f} [{imp['ci'][0]:.2f}, {imp['ci'][1]:.2f}]"
        lines.append(
            f"| {name} | {s['runs_per_task']} x {s['tasks']} | {s['iqm']:.4f} [{s['iqm_ci'][0]:.4f}, "
            f"{s['iqm_ci'][1]:.4f}] | {s['iqm_ratio']:.2f} | {s['mean']:.4f} [{s['mean_ci'][0]:.4f}, "
            f"{s['mean_ci'][1]:.4f}] | {p} | {s['held_to_end'][0]}/{s['held_to_end'][1]} |"
        )
    return "\n".join(lines) + "\n"


def _group(text: str) -> tuple[str, list[Path]]:
    name, sep, folders = text.partition("=")
    if not sep or not name or not folders:
        raise argparse.ArgumentTypeError(f"expected NAME=FOLDER[,FOLDER...], got {text!r}")
    return name, [Path(f) for f in folders.split(",") if f]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(
        prog="python -m baselines.compare",
        description="Rank evaluated policies by rliable's IQM, probability of improvement and "
        "performance profiles (held error per run; lower is better).",
    )
    ap.add_argument(
        "--reference",
        type=_group,
        required=True,
        help="NAME=FOLDER[,...]: the policy compared against (the paper's law)",
    )
    ap.add_argument(
        "--policy",
        type=_group,
        action="append",
        default=[],
        help="NAME=FOLDER[,...] (repeatable); several folders are seeds of one policy",
    )
    ap.add_argument("--seed", type=int, default=0, help="the bootstrap's seed")
    ap.add_argument("--reps", type=int, default=REPS, help=f"bootstrap resamples (default {REPS})")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    groups = dict([args.reference, *args.policy])
    if args.reps < 100:
        ap.error(f"--reps must be at least 100, got {args.reps}")
    result = compare(groups, args.reference[0], args.seed, args.reps)
    args.out.mkdir(parents=True, exist_ok=True)
    text = markdown(result)
    (args.out / "compare.md").write_text(text)
    (args.out / "compare.json").write_text(json.dumps(result, indent=2) + "\n")
    plot_profiles(
        {k: score_matrix(v) for k, v in groups.items()}, args.reference[0], args.out / "profile.png"
    )
    print(text, end="")
    print(f"wrote {args.out}/compare.md, compare.json, profile.png")
    return result


if __name__ == "__main__":
    main()
