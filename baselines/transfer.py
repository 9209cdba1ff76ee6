"""The transfer matrix: policies trained on one scene, evaluated as they are on others, beside the
paper's law and no control on each.

    python -m baselines.transfer \\
        --source Surf2D=results/train/sac_tuned_surf2d_default_s0/model.zip,...s1/model.zip \\
        --source SheetWave2D=results/train/sac_tuned_sheet_s0/model.zip,... \\
        --scene surf_env/Surf2D-v0 --scene surf_env/SheetWave2D-v0 \\
        --scene surf_env/Surf3D-v0 --scene surf_env/SurfPaper3D-v0=-0.2 \\
        --seed 500000 --start-velocity 0.3 --start-pitch-rate 0.5 --threads 1 --out results/transfer

A source is NAME=POLICY[,POLICY...]: several policies are the seeds of one training (model
``.zip`` files, or any name ``baselines.evaluate --policy`` takes). A scene is a scene name or a
registered env id, optionally with its own targets after ``=`` (``SCENE=-0.2,-0.4``; default
``--targets``). The observation (Z, U, theta^, omega, T) means the same in 2D and 3D, so every
policy runs on every scene; each runs through ``baselines.evaluate`` with the pipeline it was
trained behind, at its own control interval (every scene steps dt = 5e-4 s).

Each evaluation is written to ``OUT/<scene>/<row>/`` (``episodes.csv``, ``summary.json``, the
settings in ``transfer.json``) and skipped when it is there with the same settings, so the
command resumes, and several invocations (e.g. the 3D columns later, or with fewer targets)
fill one matrix. After every evaluation the matrix is rewritten from all the folders under OUT:
``transfer.md`` / ``transfer.json`` (per cell the held error's IQM with its stratified bootstrap
95 % interval (rliable, as ``baselines.compare``), its ratio to the law's IQM on that scene, the
probability of a run beating the law's on the same target, and how many runs held the board to
the time limit) and ``transfer.png`` (the ratio to the law, a heat map).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .metrics import PAPER_TARGETS
from .policies import policy_spec
from .profiles import add_profile_argument
from .start_kick import add_kick_args, kick_kwargs, start_kick_of

#: The rows every scene gets besides the sources: (row name, folder, policy).
REFERENCE_ROWS = (("paper's law", "law", "ode"), ("no control", "none", "none"))
LAW_ROW = REFERENCE_ROWS[0][0]
#: The matrix's column and row order, kept across invocations.
ORDER_FILE = "order.json"
#: An evaluation's claim by the process running it (its pid), removed when it is written.
RUNNING_FILE = "running.pid"
#: The cells' bootstrap statistics, keyed by the episodes they were computed from.
CACHE_FILE = "cells_cache.json"
#: The bootstrap resamples of a cell's intervals (fewer than compare's 2,000: a matrix has many
#: cells, and a cell's interval moves by about 1 % between 500 and 2,000).
REPS = 500


def slug(text: str) -> str:
    """A folder name for a row or scene: letters, digits, '-', '_' and '.' kept."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "row"


def parse_source(text: str) -> tuple[str, list[str]]:
    name, sep, policies = text.partition("=")
    found = [p for p in policies.split(",") if p]
    if not sep or not name or not found:
        raise argparse.ArgumentTypeError(f"expected NAME=POLICY[,POLICY...], got {text!r}")
    if name in {r[0] for r in REFERENCE_ROWS}:
        raise argparse.ArgumentTypeError(f"source name {name!r} is taken by a reference row")
    return name, found


def parse_scene(text: str) -> tuple[str, list[float] | None]:
    """SCENE or SCENE=Z1,Z2,...: the scene (an env id is mapped to its scene) and its targets."""
    import surf_env

    name, sep, targets = text.partition("=")
    scenes = dict(surf_env.ENV_SCENES)
    scene = scenes.get(name, name)
    if not scene:
        raise argparse.ArgumentTypeError(f"expected SCENE[=Z1,Z2,...], got {text!r}")
    if not sep:
        return scene, None
    try:
        zs = [float(z) for z in targets.split(",") if z]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: the targets after '=' must be numbers") from None
    if not zs:
        raise argparse.ArgumentTypeError(f"{text!r}: no targets after '='")
    return scene, zs


def plan(
    sources: Sequence[tuple[str, list[str]]],
    scenes: Sequence[tuple[str, list[float] | None]],
    references: bool = True,
) -> list[tuple[str, str, str, str]]:
    """Every evaluation of the matrix: (scene, row name, folder name, policy), scene by scene
    (the law and no control first, so a cell can be read against the law as soon as it is in;
    without ``references``, the sources only)."""
    items = []
    for scene, _ in scenes:
        for row, folder, policy in REFERENCE_ROWS if references else ():
            items.append((scene, row, folder, policy))
        for name, policies in sources:
            for k, policy in enumerate(policies):
                folder = slug(name) if len(policies) == 1 else f"{slug(name)}_s{k}"
                items.append((scene, name, folder, policy))
    return items


def settings_of(
    scene: str, row: str, policy: str, targets: Sequence[float], args: argparse.Namespace
) -> dict[str, Any]:
    """What an evaluation folder must have been run with to be reused."""
    return {
        "scene": scene,
        "row": row,
        "policy": policy,
        "targets": [float(t) for t in targets],
        "episodes": args.episodes,
        "seed": args.seed,
        "episode_time": args.episode_time,
        "profile": args.profile,
        "start_kick": start_kick_of(args),
    }


def is_done(folder: Path, settings: dict[str, Any]) -> bool:
    path = folder / "transfer.json"
    if not (path.is_file() and (folder / "episodes.csv").is_file()):
        return False
    try:
        return json.loads(path.read_text()) == settings
    except json.JSONDecodeError:
        return False


def claimed_elsewhere(folder: Path) -> bool:
    """Whether another live process is running this evaluation (its ``RUNNING_FILE`` names a
    process id that still exists): two invocations on one OUT then split the work."""
    try:
        pid = int((folder / RUNNING_FILE).read_text())
    except (OSError, ValueError):
        return False
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False  # a process that died mid-evaluation: redo it
    except PermissionError:
        pass
    return True


def run_evaluation(scene: str, policy: str, targets: Sequence[float], args: argparse.Namespace, folder: Path):
    """One evaluation, written to ``folder`` (its settings last: a folder without them is redone)."""
    from .evaluate import evaluate, write_outputs

    spec = policy_spec(policy)
    runs, summary = evaluate(
        spec,
        scene=scene,
        targets=targets,
        seed=args.seed,
        episodes=args.episodes,
        episode_time=args.episode_time,
        cache_dir=args.cache_dir,
        threads=args.threads,
        **kick_kwargs(args),
        profile=args.profile,
    )
    summary["policy"] = policy
    write_outputs(runs, summary, folder)


def read_cells(out: Path) -> dict[str, dict[str, list[Path]]]:
    """scene -> row -> the evaluation folders under OUT (those with their settings written)."""
    cells: dict[str, dict[str, list[Path]]] = {}
    for path in sorted(out.glob("*/*/transfer.json")):
        settings = json.loads(path.read_text())
        cells.setdefault(settings["scene"], {}).setdefault(settings["row"], []).append(path.parent)
    return cells


def read_order(out: Path) -> dict[str, list[str]]:
    """OUT/order.json: the matrix's column and row order, the order the commands named them in
    over every invocation."""
    path = out / ORDER_FILE
    return json.loads(path.read_text()) if path.is_file() else {"scenes": [], "rows": []}


def remember_order(out: Path, scenes: Sequence[str], rows: Sequence[str]) -> None:
    """Adds scenes and rows to OUT/order.json (:func:`read_order`)."""
    order = read_order(out)
    for key, new in (("scenes", scenes), ("rows", rows)):
        order[key] += [x for x in new if x not in order[key]]
    (out / ORDER_FILE).write_text(json.dumps(order, indent=2) + "\n")


def ordered(found: Sequence[str], order: Sequence[str]) -> list[str]:
    """``found`` in the remembered order, anything else after it sorted."""
    return [x for x in order if x in found] + sorted(x for x in found if x not in order)


def matrix(out: Path, seed: int = 0, reps: int = REPS) -> dict[str, Any]:
    """The cells of every (row, scene) evaluated under OUT, against the law on each scene."""
    from .compare import held_to_the_end, improvement, interval_estimates, pairs_with, score_matrix

    cells = read_cells(out)
    order = read_order(out)
    # rliable's bootstrap runs in Python (about 50 s of CPU for a matrix of 20 cells): a cell
    # whose episodes (and the law's) are unchanged is read back from the cache
    cache_path = out / CACHE_FILE
    try:
        cache = json.loads(cache_path.read_text())
    except (OSError, json.JSONDecodeError):
        cache = {}
    fresh: dict[str, Any] = {}

    def statistics(m: np.ndarray, law: np.ndarray | None, folders: list[Path], refs: list[Path]) -> dict:
        digest = hashlib.sha256(f"{seed} {reps}".encode())
        for f in [*folders, None, *refs]:
            digest.update(b"|" if f is None else (f / "episodes.csv").read_bytes())
        key = digest.hexdigest()
        if key not in cache:
            s = interval_estimates({"row": m}, seed, reps)["row"]
            found = {k: s[k] for k in ("iqm", "iqm_ci", "mean", "mean_ci")}
            if law is not None:
                found["improvement"] = improvement(m, law, seed, reps)
            cache[key] = found
        fresh[key] = cache[key]
        return cache[key]

    result: dict[str, Any] = {
        "reps": reps,
        "scenes": ordered(list(cells), order["scenes"]),
        "rows": [],
        "cells": {},
    }
    for scene, rows in cells.items():
        law = score_matrix(rows[LAW_ROW]) if LAW_ROW in rows else None
        law_iqm = None
        for row, folders in rows.items():
            m = score_matrix(folders)
            pairs = row != LAW_ROW and law is not None and pairs_with(m, law)
            s = statistics(m, law if pairs else None, folders, rows[LAW_ROW] if pairs else [])
            held, _ = held_to_the_end(folders)
            cell = {
                "iqm": s["iqm"],
                "iqm_ci": s["iqm_ci"],
                "mean": s["mean"],
                "mean_ci": s["mean_ci"],
                "runs": int(m.size),
                "runs_per_target": int(m.shape[0]),
                "seeds": len(folders),
                "held_to_end": held,
                # each seed's held (4.2): the mean over the targets of its held (4.1)
                "held_4_2_per_seed": [
                    float(json.loads((f / "summary.json").read_text())["eps_bar_held"]) for f in folders
                ],
                "targets": sorted(
                    {t for f in folders for t in json.loads((f / "transfer.json").read_text())["targets"]}
                ),
            }
            if row == LAW_ROW:
                law_iqm = s["iqm"]
            elif "improvement" in s:
                cell["improvement"] = s["improvement"]
            result["cells"].setdefault(row, {})[scene] = cell
            if row not in result["rows"]:
                result["rows"].append(row)
        for row in rows:
            cell = result["cells"][row][scene]
            cell["ratio_to_law"] = None if not law_iqm else cell["iqm"] / law_iqm
    cache_path.write_text(json.dumps(fresh, indent=1) + "\n")
    # the reference rows first, then the sources in the order the commands named them
    refs = [r for r, _, _ in REFERENCE_ROWS if r in result["rows"]]
    result["rows"] = refs + ordered([r for r in result["rows"] if r not in refs], order["rows"])
    return result


def markdown(result: dict[str, Any], command: str | None = None) -> str:
    scenes = result["scenes"]
    lines = [
        "# Transfer matrix",
        "",
        "Held error per run ((4.1), exit error held to the time limit; lower is better): IQM with its "
        f"stratified bootstrap 95 % interval ({result['reps']} resamples, rliable), (x law) = IQM / the "
        "law's IQM on that scene, P = probability that a run beats a run of the law on the same "
        "target, held = runs that held the board to the time limit, (4.2) = each seed's held (4.2) "
        "(its mean over the targets). The intervals take in the seeds and the starts; a row with "
        "one run per target has none (the env and the law are deterministic: its runs differ "
        "only by their starts).",
        "",
        "| trained on \\ evaluated on | " + " | ".join(scenes) + " |",
        "|---|" + "---|" * len(scenes),
    ]
    for row in result["rows"]:
        parts = []
        for scene in scenes:
            c = result["cells"].get(row, {}).get(scene)
            if c is None:
                parts.append("")
                continue
            # one run per target: the stratified bootstrap has nothing to resample
            if c["runs_per_target"] > 1:
                text = f"{c['iqm']:.3f} [{c['iqm_ci'][0]:.3f}, {c['iqm_ci'][1]:.3f}]"
            else:
                text = f"{c['iqm']:.3f} (1 run per target: no interval)"
            if c.get("ratio_to_law") is not None and row != LAW_ROW:
                text += f" (x{c['ratio_to_law']:.2f})"
            if "improvement" in c:
                text += f", P {c['improvement']['p']:.2f}"
            text += f", held {c['held_to_end']}/{c['runs']}"
            text += "; (4.2) " + " / ".join(f"{x:.3f}" for x in c["held_4_2_per_seed"])
            parts.append(text)
        lines.append(f"| {row} | " + " | ".join(parts) + " |")
    lines += ["", "Runs per cell and targets:", ""]
    for scene in scenes:
        counts = ", ".join(
            f"{row} {result['cells'][row][scene]['runs']} ({result['cells'][row][scene]['seeds']} seed(s))"
            for row in result["rows"]
            if scene in result["cells"].get(row, {})
        )
        some = next(c for r in result["rows"] if (c := result["cells"].get(r, {}).get(scene)))
        lines.append(f"- {scene}, targets {some['targets']}: {counts}")
    if command:
        lines += ["", f"Command: `{command}`"]
    return "\n".join(lines) + "\n"


def plot(result: dict[str, Any], path: Path) -> None:
    """The IQM ratio to the law, rows x scenes, on a log colour scale centred on 1."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    rows, scenes = result["rows"], result["scenes"]
    ratio = np.full((len(rows), len(scenes)), np.nan)
    for i, row in enumerate(rows):
        for j, scene in enumerate(scenes):
            c = result["cells"].get(row, {}).get(scene)
            if c is not None and c.get("ratio_to_law"):
                ratio[i, j] = c["ratio_to_law"]
    finite = ratio[np.isfinite(ratio)]
    spread = max(float(np.max(np.abs(np.log10(finite)))) if finite.size else 1.0, 0.3)
    fig, ax = plt.subplots(figsize=(1.9 * len(scenes) + 2.5, 0.55 * len(rows) + 1.6))
    im = ax.imshow(ratio, cmap="RdYlGn_r", norm=LogNorm(10**-spread, 10**spread), aspect="auto")
    for i, row in enumerate(rows):
        for j, scene in enumerate(scenes):
            c = result["cells"].get(row, {}).get(scene)
            if c is not None:
                label = f"{c['iqm']:.3f}" + ("" if np.isnan(ratio[i, j]) else f"\nx{ratio[i, j]:.2f}")
                ax.text(j, i, label, ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(scenes)), scenes, rotation=20, ha="right", fontsize=8)
    ax.set_yticks(range(len(rows)), rows, fontsize=8)
    ax.set_xlabel("evaluated on")
    ax.set_ylabel("trained on")
    fig.colorbar(im, ax=ax, label="held-error IQM / the law's")
    ax.set_title("Transfer: held error (IQM) and its ratio to the paper's law")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_matrix(out: Path, command: str | None = None) -> dict[str, Any]:
    result = matrix(out)
    result["command"] = command
    (out / "transfer.json").write_text(json.dumps(result, indent=2) + "\n")
    (out / "transfer.md").write_text(markdown(result, command))
    plot(result, out / "transfer.png")
    return result


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(
        prog="python -m baselines.transfer",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--source", type=parse_source, action="append", default=[], help="NAME=POLICY[,POLICY...]"
    )
    ap.add_argument("--scene", type=parse_scene, action="append", default=[], help="SCENE or SCENE=Z1,Z2")
    ap.add_argument("--targets", type=float, nargs="+", default=list(PAPER_TARGETS))
    ap.add_argument("--episodes", type=int, default=1, help="episodes per target and policy")
    ap.add_argument(
        "--seed", type=int, default=500_000, help="the evaluation seed (episode seeds seed + 1000 k + i)"
    )
    ap.add_argument(
        "--episode-time", type=float, default=None, help="seconds of control (default: the scene's)"
    )
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--cache-dir", default=None)
    add_kick_args(ap, "start", 0.3, 0.5)
    add_profile_argument(ap)
    ap.add_argument("--matrix-only", action="store_true", help="rewrite the matrix from OUT; run nothing")
    ap.add_argument(
        "--sources-only",
        action="store_true",
        help="evaluate the sources only, not the law and no control (e.g. a second process on the same OUT)",
    )
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    given = sys.argv[1:] if argv is None else list(argv)
    command = shlex.join(["python", "-m", "baselines.transfer", *given])
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.matrix_only:
        if not args.scene:
            ap.error("--scene is required (repeatable), unless --matrix-only")
        for source, policies in args.source:
            for p in policies:
                try:
                    policy_spec(p)
                except (ValueError, ImportError) as e:
                    ap.error(f"--source {source}: {e}")
        targets_of = {scene: zs or args.targets for scene, zs in args.scene}
        items = plan(args.source, args.scene, references=not args.sources_only)
        remember_order(args.out, [scene for scene, _ in args.scene], [name for name, _ in args.source])
        for n, (scene, row, folder_name, policy) in enumerate(items, 1):
            folder = args.out / slug(scene) / folder_name
            settings = settings_of(scene, row, policy, targets_of[scene], args)
            if is_done(folder, settings) or claimed_elsewhere(folder):
                continue
            print(f"[{n}/{len(items)}] {row} ({policy}) on {scene}", flush=True)
            folder.mkdir(parents=True, exist_ok=True)
            (folder / "transfer.json").unlink(missing_ok=True)
            (folder / RUNNING_FILE).write_text(str(os.getpid()))
            run_evaluation(scene, policy, targets_of[scene], args, folder)
            (folder / "transfer.json").write_text(json.dumps(settings, indent=2) + "\n")
            (folder / RUNNING_FILE).unlink(missing_ok=True)
            write_matrix(args.out, command)
    if not list(args.out.glob("*/*/transfer.json")):
        ap.error(f"{args.out} holds no evaluations yet")
    if args.matrix_only and (args.out / "transfer.json").is_file():
        # the command that ran the evaluations, not this redraw
        command = json.loads((args.out / "transfer.json").read_text()).get("command") or command
    result = write_matrix(args.out, command)
    print((args.out / "transfer.md").read_text(), end="")
    print(f"wrote {args.out}/transfer.md, transfer.json, transfer.png")
    return result


if __name__ == "__main__":
    main()
