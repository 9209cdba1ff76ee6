"""Our Table 1 beside the paper's: the cells, how the runs ended, where they agree, a figure.

    python -m baselines.table1 --out results/table1_3d      # from the store, runs nothing
    python -m baselines.table1 --out out/sweep_2d --against results/sweep_2d  # how far a new build moved

Reads a sweep's store (``runs.jsonl`` and ``sweep.json``, written by ``baselines.sweep``),
partial or complete, and writes ``table.md``, ``table.csv`` and ``table.png`` next to it.
A cell is filled only when all of its targets have run.

"Agreement" is measured, not judged: per cell the ratio of our (4.2) to the paper's, the
rank correlation of the cells (Spearman, over the cells both tables have), and whether the
row, column and cell with the least cumulative error are the paper's. A cell of ours is
said to agree when it is within :data:`AGREE_FACTOR` of the paper's either way.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .metrics import PAPER_TARGETS, mean_over_targets

PAPER_MUS = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0)
PAPER_THETAS = (-0.05, -0.06, -0.07, -0.08, -0.09, -0.10)
# Shipped inside the package: an installed wheel has no tests/ folder.
PAPER_TABLE = Path(__file__).resolve().parent / "data" / "paper_table1.csv"
#: A cell agrees with the paper's when their ratio is within this factor either way.
AGREE_FACTOR = 1.25
#: How each way a run can end is abbreviated in the grid of ends.
END_LETTERS = {"time_limit": "T", "left_domain": "L", "blow_up": "B", "capsized": "C"}

Cells = dict[tuple[float, float], float]


def run_key(mu: float, theta: float, target: float) -> str:
    return f"mu={mu:g},theta={theta:g},z={target:g}"


def _cells(
    runs: dict[str, dict[str, Any]], mus: Sequence[float], thetas: Sequence[float], targets: Sequence[float]
) -> Iterator[tuple[tuple[float, float], list[dict[str, Any] | None]]]:
    """Each (mu, theta~) of the grid with its runs by target (None where not run yet)."""
    for mu in mus:
        for th in thetas:
            yield (mu, th), [runs.get(run_key(mu, th, tz)) for tz in targets]


def reason_counts(runs: Iterable[dict[str, Any]]) -> dict[str, int]:
    """How many runs ended each way, by the ``reason`` of their rows, in sorted order."""
    counts: dict[str, int] = {}
    for r in runs:
        counts[r["reason"]] = counts.get(r["reason"], 0) + 1
    return dict(sorted(counts.items()))


def table(
    runs: dict[str, dict[str, Any]],
    mus: Sequence[float],
    thetas: Sequence[float],
    targets: Sequence[float],
    key: str = "error_4_1",
) -> Cells:
    """(mu, theta~) -> (4.2) over the targets of each run's ``key`` ("error_4_1", the paper's,
    or "error_held"), for the cells whose runs are complete and all have it."""
    return {
        cell: mean_over_targets(r[key] for r in rows)
        for cell, rows in _cells(runs, mus, thetas, targets)
        if all(r is not None and key in r for r in rows)
    }


def paper_table() -> Cells:
    cells = {}
    with open(PAPER_TABLE) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header = rows[0]
    for r in rows[1:]:
        if r[0] == "CE":
            continue
        for name, v in zip(header[1:], r[1:], strict=False):
            if name.startswith("theta_") and v:
                cells[(float(r[0]), float(name[len("theta_") :]))] = float(v)
    return cells


def ends(
    runs: dict[str, dict[str, Any]], mus: Sequence[float], thetas: Sequence[float], targets: Sequence[float]
) -> dict[tuple[float, float], str]:
    """(mu, theta~) -> how the cell's runs so far ended, e.g. "2B 2L 1T" (letters:
    :data:`END_LETTERS`), for every cell with at least one run."""
    out = {}
    for cell, rows in _cells(runs, mus, thetas, targets):
        letters: dict[str, int] = {}
        for reason, n in reason_counts(r for r in rows if r is not None).items():
            letter = END_LETTERS.get(reason, "?")
            letters[letter] = letters.get(letter, 0) + n
        if letters:
            out[cell] = " ".join(f"{n}{k}" for k, n in sorted(letters.items()))
    return out


def mean_lengths(
    runs: dict[str, dict[str, Any]], mus: Sequence[float], thetas: Sequence[float], targets: Sequence[float]
) -> dict[tuple[float, float], float]:
    """(mu, theta~) -> the mean length (s) of the cell's runs so far, for every cell with one."""
    out = {}
    for cell, rows in _cells(runs, mus, thetas, targets):
        lengths = [r["duration_s"] for r in rows if r is not None]
        if lengths:
            out[cell] = sum(lengths) / len(lengths)
    return out


def rank_correlation(a: Sequence[float], b: Sequence[float]) -> float:
    """Spearman's rho of two equally long samples (average ranks for ties)."""
    if len(a) != len(b) or len(a) < 3:
        raise ValueError(f"rank correlation needs two samples of >= 3 values, got {len(a)} and {len(b)}")

    def ranks(x: Sequence[float]) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        order = np.argsort(x, kind="stable")
        r = np.empty(len(x))
        r[order] = np.arange(len(x), dtype=np.float64)
        for v in np.unique(x):  # ties share their mean rank
            tied = x == v
            r[tied] = r[tied].mean()
        return r

    ra, rb = ranks(a), ranks(b)
    ra, rb = ra - ra.mean(), rb - rb.mean()
    denom = float(np.sqrt((ra * ra).sum() * (rb * rb).sum()))
    return float((ra * rb).sum() / denom) if denom > 0 else float("nan")


def _least(cells: Cells, groups: Iterable[float], axis: int) -> tuple[float, float] | None:
    """The row (axis 0: mu) or column (axis 1: theta~) with the least cumulative error over
    the complete ones, and that error; None if fewer than two are complete."""
    sums = {}
    other = {k[1 - axis] for k in cells}
    for g in groups:
        keys = [k for k in cells if k[axis] == g]
        if keys and len(keys) == len(other):
            sums[g] = sum(cells[k] for k in keys)
    # with a single complete group there is nothing to rank
    return min(sums.items(), key=lambda kv: kv[1]) if len(sums) >= 2 else None


def agreement(ours: Cells, paper: Cells) -> dict[str, Any]:
    """How our cells compare with the paper's, over the cells both have."""
    common = sorted(k for k in ours if k in paper)
    if not common:
        return {"cells": 0}
    ratio = {k: ours[k] / paper[k] for k in common}
    r = np.array(list(ratio.values()))
    agree = [k for k in common if 1 / AGREE_FACTOR <= ratio[k] <= AGREE_FACTOR]
    out: dict[str, Any] = {
        "cells": len(common),
        "ratio": ratio,
        "ratio_median": float(np.median(r)),
        "ratio_min": float(r.min()),
        "ratio_max": float(r.max()),
        "agree": agree,
        "best_ours": min(common, key=lambda k: ours[k]),
        "best_paper": min(common, key=lambda k: paper[k]),
    }
    if len(common) >= 3:
        out["spearman"] = rank_correlation([ours[k] for k in common], [paper[k] for k in common])
    sub_paper = {k: paper[k] for k in common}
    for name, axis in (("row", 0), ("column", 1)):
        groups = sorted({k[axis] for k in common})
        out[f"least_{name}_ours"] = _least({k: ours[k] for k in common}, groups, axis)
        out[f"least_{name}_paper"] = _least(sub_paper, groups, axis)
    return out


def moved(new: Cells, old: Cells) -> dict[str, Any]:
    """How far the cells of one build moved from another's (new / old per cell, and the rows'
    cumulative errors), over the cells both have."""
    common = sorted(k for k in new if k in old)
    if not common:
        return {"cells": 0}
    ratio = {k: new[k] / old[k] for k in common}
    change = np.abs(np.array(list(ratio.values())) - 1.0)
    rows = {}
    for mu in sorted({k[0] for k in common}):
        keys = [k for k in common if k[0] == mu]
        if len(keys) == len({k[1] for k in common}):
            rows[mu] = (sum(old[k] for k in keys), sum(new[k] for k in keys))
    return {
        "cells": len(common),
        "ratio": ratio,
        "change_median": float(np.median(change)),
        "change_max": float(change.max()),
        "rows": rows,
    }


def _moved_lines(
    mv: dict[str, Any],
    mus: Sequence[float],
    thetas: Sequence[float],
    new_runs: dict,
    old_runs: dict,
    old_name: str,
) -> list[str]:
    builds = sorted({r.get("build", "?") for r in old_runs.values()})
    lines = [f"### Against {old_name} (build {', '.join(builds)})", ""]
    if not mv["cells"]:
        return lines + ["No cell is complete in both: nothing to compare."]
    lines += [f"New / old (4.2), per cell ({mv['cells']} cells in both):", ""]
    lines += _grid_lines(mv["ratio"], mus, thetas, fmt=".2f", sums=False)
    lines += [
        "",
        f"- A cell moved by a median {100 * mv['change_median']:.1f} %, "
        f"at most {100 * mv['change_max']:.1f} %.",
    ]
    if mv["rows"]:
        lines.append(
            "- Rows' C.E., old -> new: "
            + "; ".join(
                f"mu = {mu:g} {o:.3f} -> {n:.3f} ({100 * (n / o - 1):+.1f} %)"
                for mu, (o, n) in mv["rows"].items()
            )
            + "."
        )

    def counts(runs: dict) -> str:
        return ", ".join(f"{k} {v}" for k, v in reason_counts(runs.values()).items())

    lines.append(f"- Ends, old: {counts(old_runs)}; new: {counts(new_runs)}.")
    return lines


def _grid_lines(
    cells: dict[tuple[float, float], Any],
    mus: Iterable[float],
    thetas: Sequence[float],
    fmt: str = ".2e",
    sums: bool = True,
) -> list[str]:
    head = "| mu \\ theta~ | " + " | ".join(f"{t:g}" for t in thetas) + (" | C.E. |" if sums else " |")
    lines = [head, "|---|" + "---|" * (len(thetas) + int(sums))]
    mus = list(mus)

    def show(v: Any) -> str:
        return "" if v is None else (v if isinstance(v, str) else format(v, fmt))

    for mu in mus:
        vals = [cells.get((mu, t)) for t in thetas]
        row = f"| {mu:g} | " + " | ".join(show(v) for v in vals)
        if sums:
            ce = sum(vals) if all(v is not None for v in vals) else None
            row += f" | {show(ce)}"
        lines.append(row + " |")
    if sums:
        col = [[cells.get((mu, t)) for mu in mus] for t in thetas]
        lines.append(
            "| C.E. | "
            + " | ".join(show(sum(c)) if all(v is not None for v in c) else "" for c in col)
            + " | |"
        )
    return lines


def _agreement_lines(agr: dict[str, Any], mus: Sequence[float], thetas: Sequence[float]) -> list[str]:
    if not agr["cells"]:
        return ["No cell is complete yet: nothing to compare with the paper."]

    def cell(k: tuple[float, float]) -> str:
        return f"mu = {k[0]:g}, theta~ = {k[1]:g}"

    lines = [
        f"Ours / the paper's, per cell ({agr['cells']} of {len(mus) * len(thetas)} cells complete):",
        "",
    ]
    lines += _grid_lines(agr["ratio"], mus, thetas, fmt=".2f", sums=False)
    lines += [
        "",
        f"- Ratio median {agr['ratio_median']:.2f}, range {agr['ratio_min']:.2f}-{agr['ratio_max']:.2f}; "
        f"{len(agr['agree'])} of {agr['cells']} cells within a factor {AGREE_FACTOR:g} of the paper's"
        + (": " + "; ".join(cell(k) for k in agr["agree"]) if agr["agree"] else "")
        + ".",
        f"- Least (4.2): ours at {cell(agr['best_ours'])}, the paper's at {cell(agr['best_paper'])} "
        "(over the cells compared).",
    ]
    if "spearman" in agr:
        # two-sided 5 % level of no correlation, large-sample approximation 1.96 / sqrt(n - 1)
        level = 1.96 / (agr["cells"] - 1) ** 0.5
        lines.append(
            f"- Rank correlation of the cells (Spearman): {agr['spearman']:+.2f} "
            f"(+1: the same order as the paper's; |rho| < {level:.2f} is not told apart from no "
            f"order at the 5 % level over {agr['cells']} cells)."
        )
    for name, what in (("row", "mu"), ("column", "theta~")):
        o, p = agr[f"least_{name}_ours"], agr[f"least_{name}_paper"]
        if o and p:
            lines.append(
                f"- Least cumulative error by {name}: ours {what} = {o[0]:g} ({o[1]:.3f}), "
                f"the paper's {what} = {p[0]:g} ({p[1]:.3f}), over the complete {name}s."
            )
    return lines


def render_tables(
    runs: dict[str, dict[str, Any]],
    scene: str,
    mus: Sequence[float],
    thetas: Sequence[float],
    targets: Sequence[float],
    against: tuple[str, dict[str, dict[str, Any]]] | None = None,
) -> str:
    """The Markdown report; ``against`` = (name, runs) of another build's sweep of the same
    grid adds how far the cells moved from it."""
    ours = table(runs, mus, thetas, targets)
    lines = [f"## Table 1 on {scene}: (4.2) over Z~ in {{{', '.join(f'{t:g}' for t in targets)}}}", ""]
    lines += _grid_lines(ours, mus, thetas)
    if ours:
        (bmu, bth), best = min(ours.items(), key=lambda kv: kv[1])
        lines += ["", f"Best cell: mu = {bmu:g}, theta~ = {bth:g}, (4.2) = {best:.3e}."]
    ended = reason_counts(runs.values())
    durations = [r["duration_s"] for r in runs.values()]
    if durations:
        lines += [
            "",
            f"{len(runs)} runs; ended by "
            + ", ".join(f"{k} ({v})" for k, v in ended.items())
            + f"; run length {min(durations):.2f}-{max(durations):.2f} s.",
            "",
            "How each cell's runs ended (T time limit, L left the domain, B blow-up, C capsized):",
            "",
        ]
        lines += _grid_lines(ends(runs, mus, thetas, targets), mus, thetas, sums=False)
        lines += ["", "Mean run length per cell (s; (4.1) covers only the run):", ""]
        lines += _grid_lines(mean_lengths(runs, mus, thetas, targets), mus, thetas, fmt=".2f", sums=False)
    held = table(runs, mus, thetas, targets, key="error_held")
    if held:
        lines += [
            "",
            "(4.2) with an early end charged to the time limit (the exit error after leaving the "
            "domain, the worst error after a capsize or blow-up):",
            "",
        ]
        lines += _grid_lines(held, mus, thetas)
    lines += ["", "The paper's Table 1 (3D scene of Section 4, 10 s runs):", ""]
    paper = paper_table()
    lines += _grid_lines(paper, PAPER_MUS, PAPER_THETAS)
    lines += ["", "### Beside the paper", ""]
    lines += _agreement_lines(agreement(ours, paper), mus, thetas)
    if against is not None:
        name, old_runs = against
        mv = moved(ours, table(old_runs, mus, thetas, targets))
        lines += [""] + _moved_lines(mv, mus, thetas, runs, old_runs, name)
    return "\n".join(lines) + "\n"


def write_csv(runs: dict[str, dict[str, Any]], path: Path, mus, thetas, targets) -> None:
    ours = table(runs, mus, thetas, targets)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mu"] + [f"theta_{t:g}" for t in thetas])
        for mu in mus:
            w.writerow([f"{mu:g}"] + ["" if (mu, t) not in ours else f"{ours[(mu, t)]:.4e}" for t in thetas])


def plot_tables(
    runs: dict[str, dict[str, Any]],
    scene: str,
    mus: Sequence[float],
    thetas: Sequence[float],
    targets: Sequence[float],
    path: Path,
) -> Path:
    """Ours and the paper's Table 1 as two heat maps on one logarithmic colour scale, each of
    our cells marked with how its runs ended."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    ours, paper, how = table(runs, mus, thetas, targets), paper_table(), ends(runs, mus, thetas, targets)
    grids = [
        np.array([[ours.get((m, t), np.nan) for t in thetas] for m in mus]),
        np.array([[paper.get((m, t), np.nan) for t in thetas] for m in mus]),
    ]
    values = np.concatenate([g[np.isfinite(g)] for g in grids])
    norm = LogNorm(vmin=float(values.min()), vmax=float(values.max()))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5), sharey=True)
    titles = [
        f"ours: {scene} ({len(runs)} of {len(mus) * len(thetas) * len(targets)} runs)",
        "the paper (3D, 10 s runs)",
    ]
    for k, (ax, grid, title) in enumerate(zip(axes, grids, titles, strict=True)):
        image = ax.imshow(grid, norm=norm, cmap="viridis_r", aspect="auto")
        for a, mu in enumerate(mus):
            for b, th in enumerate(thetas):
                text = "" if np.isnan(grid[a, b]) else f"{grid[a, b]:.3f}"
                if k == 0 and (mu, th) in how:
                    text += ("\n" if text else "") + how[(mu, th)]
                # dark text on the light (low-error) end of the map
                light = np.isnan(grid[a, b]) or norm(grid[a, b]) < 0.5
                ax.text(
                    b, a, text, ha="center", va="center", fontsize=6.5, color="black" if light else "white"
                )
        ax.set_xticks(range(len(thetas)), [f"{t:g}" for t in thetas])
        ax.set_yticks(range(len(mus)), [f"{m:g}" for m in mus])
        ax.set_xlabel("theta~")
        ax.set_title(title, fontsize=10)
    axes[0].set_ylabel("mu")
    fig.colorbar(image, ax=axes, label="(4.2) (m)")
    fig.suptitle("Table 1: (4.2) per cell; ends T time limit, L left, B blow-up, C capsized", fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def load_runs(path: Path) -> dict[str, dict[str, Any]]:
    """The finished runs of a sweep's ``runs.jsonl`` (a torn last line, from a kill, is ignored)."""
    runs: dict[str, dict[str, Any]] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            runs[run_key(r["mu"], r["theta_tilde"], r["target_z"])] = r
    return runs


def write_report(
    out: Path,
    runs: dict[str, dict[str, Any]],
    scene: str,
    mus: Sequence[float] = PAPER_MUS,
    thetas: Sequence[float] = PAPER_THETAS,
    targets: Sequence[float] = PAPER_TARGETS,
    figure: bool = True,
    against: tuple[str, dict[str, dict[str, Any]]] | None = None,
) -> str:
    """Writes table.md, table.csv and (with matplotlib) table.png into ``out``; returns the text."""
    text = render_tables(runs, scene, mus, thetas, targets, against)
    (out / "table.md").write_text(text)
    write_csv(runs, out / "table.csv", mus, thetas, targets)
    if figure and runs and table(runs, mus, thetas, targets):
        try:
            plot_tables(runs, scene, mus, thetas, targets, out / "table.png")
        except ImportError:  # matplotlib is in the [train] extra
            pass
    return text


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, required=True, help="a sweep's folder (runs.jsonl, sweep.json)")
    ap.add_argument("--no-figure", action="store_true", help="skip table.png")
    ap.add_argument(
        "--against",
        type=Path,
        default=None,
        metavar="OLD",
        help="another build's sweep folder of the same scene: adds how far each cell moved from it",
    )
    args = ap.parse_args(argv)

    def meta(folder: Path, flag: str) -> dict[str, Any]:
        path = folder / "sweep.json"
        if not path.exists():
            ap.error(f"{flag} {folder} holds no sweep (no sweep.json): run baselines.sweep first")
        return json.loads(path.read_text())

    here = meta(args.out, "--out")
    against = None
    if args.against is not None:
        there = meta(args.against, "--against")

        # The same grid of the same scene; the numerics profile may differ (that is one thing
        # --against compares). A store from before the switch ran the paper's scheme.
        def grid(m: dict[str, Any]) -> dict[str, Any]:
            return {k: v for k, v in m.items() if k != "profile"}

        if grid(there) != grid(here):
            ap.error(f"--against {args.against} is a sweep of {there}, --out {args.out} one of {here}")
        against = (str(args.against), load_runs(args.against / "runs.jsonl"))
    runs = load_runs(args.out / "runs.jsonl")
    text = write_report(args.out, runs, here["scene"], figure=not args.no_figure, against=against)
    print(text)
    return text


if __name__ == "__main__":
    main()
