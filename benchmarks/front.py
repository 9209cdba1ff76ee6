"""The run-time-against-error front: numerical variants x spacing x time step on the 2D
validation problems and the surf scene (issue 12).

    python3 benchmarks/front.py                       # all cases, resumable, ~1 h on one core
    python3 benchmarks/front.py --quick               # the scene's spacing and time step only
    python3 benchmarks/front.py --variants paper,robust,delta,adami,wendland --dx 1 --dt 1

Each case is one ``surf-sim front-case`` process (one thread; ``--jobs`` run at once), whose
result is appended to ``OUT/runs.jsonl``: a rerun skips the cases already there, so an
interrupted sweep resumes. Start a fresh ``--out`` after a change of the solver. The report,
``OUT/front.md`` and ``OUT/front.png`` (``--docs``: ``docs/accuracy_front.md`` and
``docs/figures/front.png``), gives each problem's error against wall time, which cases are on
the front (no other case is both faster and more accurate), and the observed orders of
convergence at the scene's time step.

Errors, all relative:
- hydrostatic_2d: the worst fluid layer more than 2h below the surface, the wall's own layer
  included, against the weight of the water above (time-averaged);
- dam_break_2d: RMS of the surge front against Martin & Moyce (1952), Table 2;
- elliptical_drop_2d: the larger semi-axis error at t = 0.0076 s against the exact solution;
- floating_box_2d: the draft against Archimedes, from the measured far-field surface;
- surf_board_2d: RMS of the board's Z(t) over 10 s of the paper's controller at Z~ = -0.2,
  against the reference run (the robust profile at half the spacing and half the time step),
  over the time both runs lasted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Variants: overrides on top of each scene, each naming its profile (the board scenes default to
# robust). `paper` in a board scene takes the scene's [numerics.paper] alpha = 0.03; the others
# are inviscid (INVISCID also clears a validation scene's own viscosity, where one sets it).
INVISCID = "numerics.artificial_viscosity=0"
VARIANTS = {
    "paper": ['numerics.profile="paper"'],
    "robust": ['numerics.profile="robust"', INVISCID],
    "delta": ["numerics.density_diffusion=0.1"],
    "adami": ['numerics.boundary_density="adami"'],
    "wendland": ['numerics.kernel="wendland_c2"'],
    # the step adapted by the CFL and force criteria (0.25 each), the scene's dt x factor its cap;
    # scenes with a board need a fixed step and are skipped
    "adaptive": ["time.adaptive.cfl=0.25", "time.adaptive.force=0.25"],
    "robust_adaptive": ['numerics.profile="robust"', INVISCID, "time.adaptive.cfl=0.25"],
    # the robust profile with the smoothing length at twice the spacing (the scenes: 1-1.3)
    "robust_h2": ['numerics.profile="robust"', INVISCID, "h/dx=2"],
}
#: Variants that board scenes cannot take.
NO_BOARD = {"adaptive", "robust_adaptive"}
BOARD_PROBLEMS = {"floating_box_2d", "surf_board_2d"}
PROBLEMS = {
    # name: (main error, dx factors, what the error is)
    "hydrostatic_2d": ("worst_layer", [2.0, 1.0, 0.5], "worst layer vs weight above"),
    "dam_break_2d": ("front_rms", [2.0, 1.0, 0.5], "surge front RMS vs Martin & Moyce"),
    "elliptical_drop_2d": ("semi_axis", [2.0, 1.0, 0.5], "semi-axis error at t = 0.0076 s"),
    "floating_box_2d": ("draft", [2.0, 1.0, 0.5], "draft vs Archimedes"),
    "surf_board_2d": ("z_rms", [1.5, 1.0, 0.75], "RMS of Z(t) vs the reference run"),
}
SURF_REFERENCE = ("robust", 0.5, 0.5)


def case_key(problem: str, variant: str, dx: float, dt: float) -> str:
    return f"{problem}|{variant}|{dx:g}|{dt:g}"


def build_label() -> str:
    """The build a report names: this tree's commit, or the binary $SURF_SIM ran instead."""
    build = (
        subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
        or "unknown"
    )
    if os.environ.get("SURF_SIM"):
        # The cases ran another binary than this tree's: say which, not the tree's commit.
        build = f"the tree at {build}, cases run by $SURF_SIM = {os.environ['SURF_SIM']}"
    return build


def surf_sim(out: Path) -> Path:
    """The binary the cases run: a copy in OUT (``$SURF_SIM`` if set), so that a rebuild of the
    tree during a long sweep cannot mix two builds in one front."""
    import shutil

    if os.environ.get("SURF_SIM"):
        return Path(os.environ["SURF_SIM"])
    built = ROOT / "target" / "release" / "surf-sim"
    subprocess.run(["cargo", "build", "--release", "--bin", "surf-sim"], cwd=ROOT, check=True)
    pinned = out / "surf-sim"
    shutil.copy2(built, pinned)
    return pinned


def run_case(
    exe: Path, problem: str, variant: str, dx: float, dt: float, extra: tuple[str, ...] = ()
) -> dict:
    """One ``front-case`` process; ``extra`` settings go after the variant's."""
    sets = list(VARIANTS[variant]) + list(extra)
    if dt > 1.0:
        sets.append("time.allow_dt_above_cfl=true")
    cmd = [str(exe), "--threads", "1", "front-case", problem, "--dx-factor", str(dx), "--dt-factor", str(dt)]
    for s in sets:
        if s.startswith("h/dx="):
            cmd += ["--h-over-dx", s.removeprefix("h/dx=")]
        else:
            cmd += ["--set", s]
    started = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    row = {
        "key": case_key(problem, variant, dx, dt),
        "problem": problem,
        "variant": variant,
        "dx_factor": dx,
        "dt_factor": dt,
        "process_seconds": time.perf_counter() - started,
    }
    if proc.returncode != 0:
        row["error"] = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "failed"
        return row
    row.update(tomllib.loads(proc.stdout))
    return row


def load_rows(path: Path) -> dict[str, dict]:
    rows = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                rows[row["key"]] = row
    return rows


def z_rms(run: dict, reference: dict) -> float:
    """RMS of Z(t) - Z_ref(t) over the time both lasted (linear interpolation of the reference)."""
    import numpy as np

    if not run.get("z") or not reference.get("z"):
        return math.nan
    t = np.arange(len(run["z"])) * run["z_every"]
    t_ref = np.arange(len(reference["z"])) * reference["z_every"]
    keep = t <= t_ref[-1]
    diff = np.asarray(run["z"])[keep] - np.interp(t[keep], t_ref, reference["z"])
    return float(np.sqrt(np.mean(diff**2)))


def error_of(row: dict, rows: dict[str, dict]) -> float:
    if "error" in row or row.get("stopped"):
        return math.nan
    main = PROBLEMS[row["problem"]][0]
    if main == "z_rms":
        ref = rows.get(case_key(row["problem"], *SURF_REFERENCE))
        return z_rms(row, ref) if ref else math.nan
    return float(row["metrics"][main])


def on_front(points: list[tuple[float, float]]) -> list[bool]:
    """A point is on the front if no other is at most as slow and as wrong, and better in one."""
    flags = []
    for i, (w, e) in enumerate(points):
        dominated = any(
            (w2 <= w and e2 <= e and (w2 < w or e2 < e)) for j, (w2, e2) in enumerate(points) if j != i
        )
        flags.append(not (math.isnan(e) or dominated))
    return flags


def orders(dx: list[float], err: list[float]) -> list[float]:
    return [
        math.log(err[i] / err[i + 1]) / math.log(dx[i] / dx[i + 1])
        if err[i] > 0 and err[i + 1] > 0
        else math.nan
        for i in range(len(dx) - 1)
    ]


def report(rows: dict[str, dict], variants: list[str], out_md: Path, out_png: Path, build: str) -> None:
    lines = [
        "# The run-time-against-error front",
        "",
        f"Written by `python3 benchmarks/front.py` (build {build}); every case one `surf-sim",
        "front-case` process on one thread of this 2-core machine; its cost is the process's CPU",
        "time (insensitive to other work on the machine; on a quiet machine it is the wall time),",
        "the whole run (the surf scene's 1.5 s relaxation included). dx and dt are factors of the",
        "scene's own (h and dt follow dx, then dt is scaled; adaptive variants: dt 4 is the cap, 4x",
        "the scene's step, and the criteria choose each step). `*`: on the front (no other case",
        "of the problem is both faster and more accurate). Variants: "
        + "; ".join(f"`{v}` = {VARIANTS[v] or 'the scene as shipped'}" for v in variants)
        + ".",
        "",
        f"![error against wall time]({os.path.relpath(out_png, out_md.parent)})",
        "",
    ]
    by_problem: dict[str, list[dict]] = {}
    for row in rows.values():
        if row["variant"] in variants and row["problem"] in PROBLEMS:
            by_problem.setdefault(row["problem"], []).append(row)
    for problem, (main, _, what) in PROBLEMS.items():
        cases = sorted(
            by_problem.get(problem, []), key=lambda r: (r["variant"], -r["dx_factor"], -r["dt_factor"])
        )
        if not cases:
            continue
        errs = [
            math.nan
            if main == "z_rms" and r["key"] == case_key(problem, *SURF_REFERENCE)
            else error_of(r, rows)
            for r in cases
        ]
        flags = on_front([(r.get("cpu_seconds", math.nan), e) for r, e in zip(cases, errs, strict=True)])
        lines += [
            f"## {problem}: {what}",
            "",
            "| variant | dx | dt | points | CPU s | error | other | ended |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r, e, f in zip(cases, errs, flags, strict=True):
            metrics = r.get("metrics", {})
            other = ", ".join(f"{k} {v:.3g}" for k, v in sorted(metrics.items()) if k != main)
            ended = r.get("error") or r.get("stopped") or "end"
            ended = ended if len(ended) < 90 else ended[:87] + "..."
            wall = r.get("cpu_seconds", math.nan)
            is_reference = main == "z_rms" and r["key"] == case_key(problem, *SURF_REFERENCE)
            shown = "reference" if is_reference else (f"{e:.4f} m" if main == "z_rms" else f"{100 * e:.2f} %")
            lines.append(
                f"| {r['variant']} | {r['dx_factor']:g} | {r['dt_factor']:g} | {r.get('points', '')} | "
                f"{wall:.1f} | {'*' if f and not is_reference else ''}{shown} | {other} | {ended} |"
            )
        lines.append("")
        for v in variants:
            at = sorted(
                (r for r, e in zip(cases, errs, strict=True) if r["variant"] == v and r["dt_factor"] == 1.0),
                key=lambda r: -r["dx_factor"],
            )
            if len(at) >= 3:
                es = [error_of(r, rows) for r in at]
                o = ", ".join(f"{x:+.2f}" for x in orders([r["dx_factor"] for r in at], es))
                lines.append(f"- `{v}`: observed orders at dt factor 1 (coarse to fine): {o}")
        lines.append("")
    out_md.write_text("\n".join(lines))
    plot(by_problem, rows, variants, out_png)


def plot(
    by_problem: dict[str, list[dict]], rows: dict[str, dict], variants: list[str], out_png: Path
) -> None:
    """One panel per problem: error against CPU time, colour = variant, marker = spacing (coarse
    circle, the scene's square, fine triangle), the front as a grey staircase."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    problems = [p for p in PROBLEMS if p in by_problem]
    ncols = 3
    nrows = (len(problems) + ncols - 1) // ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.0 * ncols, 4.0 * nrows), squeeze=False)
    colours = {v: f"C{k}" for k, v in enumerate(VARIANTS)}
    for ax, problem in zip(axes.flat, problems, strict=False):
        cases = by_problem[problem]
        factors = sorted({r["dx_factor"] for r in cases}, reverse=True)
        marker_of = dict(zip(factors, "os^v", strict=False))
        pts = [(r.get("cpu_seconds", math.nan), error_of(r, rows), r) for r in cases]
        pts = [(w, e, r) for w, e, r in pts if not math.isnan(e) and e > 0]
        for w, e, r in pts:
            ax.scatter(
                w,
                e,
                marker=marker_of[r["dx_factor"]],
                color=colours[r["variant"]],
                s=36,
                edgecolors="k",
                linewidths=0.4,
                alpha=0.9,
            )
        flags = on_front([(w, e) for w, e, _ in pts])
        front = sorted((w, e) for (w, e, _), f in zip(pts, flags, strict=True) if f)
        if front:
            ax.step([w for w, _ in front], [e for _, e in front], where="post", color="0.5", lw=1, zorder=0)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{problem}: {PROBLEMS[problem][2]}", fontsize=9)
        ax.set_xlabel("CPU time (s, one thread)")
        ax.set_ylabel("Z RMS (m)" if PROBLEMS[problem][0] == "z_rms" else "relative error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(
            handles=[
                Line2D([], [], marker=marker_of[f], ls="", color="0.3", label=f"dx x {f:g}") for f in factors
            ],
            fontsize=7,
            loc="upper right",
        )
    for ax in list(axes.flat)[len(problems) :]:
        ax.axis("off")
    handles = [Line2D([], [], marker="o", ls="", color=colours[v], label=v) for v in variants]
    fig.legend(handles=handles, loc="lower right", fontsize=9, title="variant", ncols=2)
    fig.tight_layout()
    fig.savefig(out_png, dpi=100)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "front")
    ap.add_argument("--variants", default="paper,robust", help=f"comma-separated, of {', '.join(VARIANTS)}")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--dx", default=None, help="dx factors (default: each problem's three)")
    ap.add_argument("--dt", default="2,1,0.5", help="time-step factors")
    ap.add_argument("--quick", action="store_true", help="dx 1 and dt 1 only")
    ap.add_argument("--jobs", type=int, default=1, help="cases run at once (each on one thread)")
    ap.add_argument(
        "--docs", action="store_true", help="write docs/accuracy_front.md and docs/figures/front.png"
    )
    args = ap.parse_args()
    variants = args.variants.split(",")
    problems = args.problems.split(",")
    for name, given, known in (("--variants", variants, VARIANTS), ("--problems", problems, PROBLEMS)):
        bad = [v for v in given if v not in known]
        if bad:
            ap.error(f"{name}: unknown {bad}; known: {', '.join(known)}")
    if args.jobs < 1:
        ap.error("--jobs must be >= 1")
    dts = [1.0] if args.quick else [float(x) for x in args.dt.split(",")]
    cases = []
    for problem in problems:
        dxs = (
            [1.0]
            if args.quick
            else ([float(x) for x in args.dx.split(",")] if args.dx else PROBLEMS[problem][1])
        )
        for v in variants:
            if v in NO_BOARD:
                # the criteria choose the step; its cap is 4x the scene's (dt factor 4)
                if problem not in BOARD_PROBLEMS:
                    cases += [(problem, v, dx, 4.0) for dx in dxs]
            else:
                cases += [(problem, v, dx, dt) for dx in dxs for dt in dts]
        if PROBLEMS[problem][0] == "z_rms" and not args.quick:
            cases.append((problem, *SURF_REFERENCE))
    args.out.mkdir(parents=True, exist_ok=True)
    store = args.out / "runs.jsonl"
    rows = load_rows(store)
    todo = [c for c in dict.fromkeys(cases) if case_key(*c) not in rows]
    # Cheap cases first: coarse, long steps.
    todo.sort(key=lambda c: c[2] ** -2 / c[3])
    exe = surf_sim(args.out)
    from tqdm import tqdm

    print(f"{len(cases)} cases, {len(cases) - len(todo)} already in {store}", file=sys.stderr)
    with ThreadPoolExecutor(args.jobs) as pool, store.open("a") as f:
        bar = tqdm(total=len(todo), desc="front", unit="case")
        for row in pool.map(lambda c: run_case(exe, *c), todo):
            f.write(json.dumps(row) + "\n")
            f.flush()
            rows[row["key"]] = row
            bar.set_postfix_str(
                f"{row['problem']} {row['variant']} dx {row['dx_factor']:g} dt {row['dt_factor']:g}"
            )
            bar.update(1)
        bar.close()
    build = build_label()
    md, png = args.out / "front.md", args.out / "front.png"
    if args.docs:
        md, png = ROOT / "docs" / "accuracy_front.md", ROOT / "docs" / "figures" / "front.png"
    report(rows, variants, md, png, build)
    print(f"wrote {md} and {png}", file=sys.stderr)
    if os.environ.get("FRONT_PRINT"):
        print(md.read_text())


if __name__ == "__main__":
    main()
