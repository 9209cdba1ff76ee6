"""Point-steps per second against the number of points, 2D and 3D, 1 and 2 threads, for one or
more builds of `surf-sim` side by side (e.g. the old and the new build), in one interleaved run.

    python3 benchmarks/scaling.py --bin new=target/release/surf-sim --bin old=/path/to/old/surf-sim \
        --out docs/figures/scaling

Each point is a dam break (`dam_break_2d`, `dam_break_3d`) at a spacing (and h = the scene's
h/spacing ratio) chosen to give the number of points; every build runs every configuration in
turn, round after round (`--rounds`), and the best round counts, so that load from other
processes hits all builds alike. Writes `<out>.csv` and `<out>.png` (needs matplotlib).
"""

from __future__ import annotations

import argparse
import csv
import re
import subprocess
import sys
from pathlib import Path

# (scene, spacing) pairs from about 10^3 (2D) or 10^4 (3D) to about 2 x 10^5 points; h and dt
# follow the spacing.
CASES = {
    "2D": [("dam_break_2d", s) for s in (0.004, 0.002, 0.001, 0.0005)],
    # spacings that divide the 0.06 m periodic width
    "3D": [("dam_break_3d", s) for s in (0.006, 0.004, 0.003, 0.0025)],
}


def scene_scales(binary: str, scene: str) -> dict[str, float]:
    """spacing, h and dt of a built-in scene, read from `surf-sim show`."""
    text = subprocess.run([binary, "show", scene], capture_output=True, text=True, check=True).stdout
    keys = ("spacing", "h", "dt")
    return {k: float(re.search(rf"^{k} = ([0-9.eE+-]+)", text, re.M).group(1)) for k in keys}


def bench(binary: str, scene: str, spacing: float, base: dict[str, float], threads: int, steps: int):
    """(points, point-steps/s) of one `surf-sim bench` run at `spacing` (h and dt scaled with it)."""
    k = spacing / base["spacing"]
    cmd = [
        binary, "bench", scene, "--steps", str(steps), "--threads", str(threads),
        "--set", f"fluid.spacing={spacing}", "--set", f"fluid.h={base['h'] * k}",
        "--set", f"time.dt={base['dt'] * k}",
    ]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{out.stderr}")
    lines = [line for line in out.stdout.splitlines() if line.strip()]
    head = next(i for i, line in enumerate(lines) if line.split()[0] == "scene")
    names = lines[head].replace("|", " ").split()
    values = lines[head + 1].replace("|", " ").split()
    col = next(i for i, n in enumerate(names) if n.startswith("pt-step"))
    return float(values[names.index("points")]), float(values[col])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", action="append", default=[], help="NAME=PATH of a surf-sim binary")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--out", type=Path, default=Path("out/scaling"))
    ap.add_argument("--replot", action="store_true", help="only redraw <out>.png from <out>.csv")
    args = ap.parse_args()
    if args.replot:
        replot(args.out)
        return
    if not args.bin:
        ap.error("--bin NAME=PATH is needed (at least one build), unless --replot")
    builds = dict(b.split("=", 1) for b in args.bin)
    threads = [int(t) for t in args.threads.split(",")]
    first = next(iter(builds.values()))
    base = {dim: scene_scales(first, cases[0][0]) for dim, cases in CASES.items()}
    best: dict[tuple, tuple[float, float]] = {}
    configs = [(dim, scene, s, t) for dim, cases in CASES.items() for scene, s in cases for t in threads]
    total = args.rounds * len(configs) * len(builds)
    done = 0
    for _ in range(args.rounds):
        for dim, scene, s, t in configs:
            for name, binary in builds.items():
                done += 1
                msg = f"\r[{done}/{total}] {name} {scene} spacing {s} {t} thread(s)   "
                print(msg, end="", file=sys.stderr)
                pts, rate = bench(binary, scene, s, base[dim], t, args.steps)
                key = (name, dim, s, t)
                if key not in best or rate > best[key][1]:
                    best[key] = (pts, rate)
    print(file=sys.stderr)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["build", "dimension", "spacing", "threads", "points", "point_steps_per_s"])
        for (name, dim, s, t), (pts, rate) in sorted(best.items()):
            w.writerow([name, dim, s, t, int(pts), f"{rate:.4e}"])
    print(f"wrote {args.out.with_suffix('.csv')}")
    for (name, dim, s, t), (pts, rate) in sorted(best.items()):
        print(f"{name:8s} {dim} spacing {s:<7} {t} thr {int(pts):>8d} points {rate:10.3e} point-steps/s")
    plot(best, list(builds), threads, args.out)


def replot(out: Path) -> None:
    """`plot` of the rows of `<out>.csv`, in the builds' order there."""
    best: dict[tuple, tuple[float, float]] = {}
    builds: list[str] = []
    threads: set[int] = set()
    with open(out.with_suffix(".csv"), newline="") as f:
        for row in csv.DictReader(f):
            key = (row["build"], row["dimension"], float(row["spacing"]), int(row["threads"]))
            best[key] = (float(row["points"]), float(row["point_steps_per_s"]))
            if row["build"] not in builds:
                builds.append(row["build"])
            threads.add(int(row["threads"]))
    # The legend as a run would order it: the old build first where both are named so.
    builds.sort(key=lambda b: (b != "old", b))
    plot(best, builds, sorted(threads), out)


def plot(best: dict[tuple, tuple[float, float]], builds: list[str], threads: list[int], out: Path) -> None:
    """point-steps/s against points, a panel per dimension: `<out>.png`."""
    try:
        import matplotlib
        import matplotlib.ticker

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is missing: no plot (pip install matplotlib)")
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, dim in zip(axes, CASES, strict=True):
        for name in builds:
            for t in threads:
                pts = sorted((v for k, v in best.items() if k[0] == name and k[1] == dim and k[3] == t))
                ax.plot([p for p, _ in pts], [r for _, r in pts], "o-" if t == max(threads) else "s--",
                        label=f"{name}, {t} thread{'s' if t > 1 else ''}")  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        # Labels at the decades only: the minor ticks' labels overlap on the 3D panel.
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("points")
        ax.set_title(f"{dim} dam break")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("point-steps per second")
    axes[1].legend()
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=110)
    print(f"wrote {out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
