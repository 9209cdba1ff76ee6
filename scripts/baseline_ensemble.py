#!/usr/bin/env python3
"""`surf-sim baseline` as an ensemble: the board on the wave is chaotic (one ulp of one input
moves the 2D baseline's (4.2) by about 7 %), so a table row is a statistic over runs that
differ in the last bits of the start, reported with its interval.

    python3 scripts/baseline_ensemble.py                                  # surf_board_2d, 8 members
    python3 scripts/baseline_ensemble.py --mode none --out out/ens_none
    python3 scripts/baseline_ensemble.py --scene surf_board_3d_coarse --members 8 --jobs 1 --threads 2

Member k runs `surf-sim baseline` with the board's density moved k ulps away from zero (member 0
is the scene itself); the board is held through the relaxation, so every member starts from the
same cached relaxed flow and the members differ from the release on. Two densities a few ulps
apart can round to the same board mass and repeat a run bit for bit: a repeat is dropped and
members are added until --members distinct ones ran. Each member's folder is
kept and reused (a rerun only adds what is missing; use a fresh --out after a change of the
solver). Prints and writes OUT/ensemble.md: per target the mean (4.1) with its bootstrap 95 %
interval, the spread, how many members held the full run and the mean seconds held; and (4.2)
over the targets the same way.
"""

from __future__ import annotations

import argparse
import csv
import math
import subprocess
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BOOTSTRAP = 4000


def board_density(binary: Path, scene: str, sets: list[str]) -> float:
    """The board density of the scene in force (`surf-sim show` with the run's settings)."""
    shown = subprocess.run([str(binary), "show", scene, *sets], check=True, capture_output=True, text=True)
    return float(tomllib.loads(shown.stdout)["board"]["density"])


def density_setting(density: float, k: int) -> list[str]:
    """Member k's override: `density` moved k ulps from zero (none for member 0)."""
    if k == 0:
        return []
    value = density
    for _ in range(k):
        value = math.nextafter(value, math.copysign(math.inf, value))
    return ["--set", f"board.density={value!r}"]


def run_member(
    binary: Path, args: argparse.Namespace, sets: list[str], density: float, k: int, cache: Path
) -> Path:
    out = args.out / f"member_{k:02d}"
    if (out / "results.csv").exists():
        return out
    cmd = [str(binary), "baseline", args.scene, "--threads", str(args.threads), "--quiet"]
    cmd += ["--mode", args.mode, "--out", str(out), "--cache", str(cache), "--duration", str(args.duration)]
    cmd += ["--targets", ",".join(f"{t:g}" for t in args.targets), *sets]
    cmd += density_setting(density, k)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return out


def rows(folder: Path) -> dict[float, tuple[float, float, str]]:
    """Z~ -> ((4.1), controlled seconds, outcome) of a baseline's results.csv."""
    with open(folder / "results.csv") as f:
        return {
            round(float(r["target_z"]), 6): (float(r["positional_error"]), float(r["end_time"]), r["outcome"])
            for r in csv.DictReader(f)
        }


def interval(values: np.ndarray, rng: np.random.Generator) -> str:
    boots = rng.choice(values, size=(BOOTSTRAP, len(values))).mean(axis=1)
    lo, hi = np.percentile(boots, [2.5, 97.5])
    return f"{values.mean():.4f} [{lo:.4f}, {hi:.4f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="surf_board_2d")
    ap.add_argument("--mode", default="ode", help="surf-sim baseline --mode (ode, none)")
    ap.add_argument("--profile", default=None, choices=("paper", "robust"), help="default: the scene's")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene override")
    ap.add_argument("--targets", type=float, nargs="+", default=[-0.6, -0.5, -0.4, -0.3, -0.2])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--members", type=int, default=8, help="runs (>= 8)")
    ap.add_argument("--jobs", type=int, default=2, help="members run at once")
    ap.add_argument("--threads", type=int, default=1, help="threads per member")
    ap.add_argument("--binary", type=Path, default=ROOT / "target" / "release" / "surf-sim")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "baseline_ensemble")
    args = ap.parse_args()
    if args.members < 8:
        ap.error(f"--members must be >= 8, got {args.members}")
    if args.jobs < 1 or args.threads < 1:
        ap.error("--jobs and --threads must be >= 1")
    if not args.binary.exists():
        ap.error(f"--binary {args.binary} does not exist: cargo build --release --bin surf-sim")
    sets = (["--profile", args.profile] if args.profile else []) + [x for s in args.set for x in ("--set", s)]
    cache = args.out / "cache"
    # The first member relaxes the flow into the cache; the others then read it.
    density = board_density(args.binary, args.scene, sets)
    first = run_member(args.binary, args, sets, density, 0, cache)
    from tqdm import tqdm

    folders, members, repeats, k = [first], [rows(first)], 0, 1
    bar = tqdm(total=args.members, initial=1, desc=f"{args.scene} ensemble", unit="member")
    with ThreadPoolExecutor(args.jobs) as pool:
        while len(members) < args.members:
            wanted = args.members - len(members)
            batch = list(range(k, k + wanted))
            k += wanted
            for folder in pool.map(lambda m: run_member(args.binary, args, sets, density, m, cache), batch):
                got = rows(folder)
                if got in members:  # the same board mass: the same run, bit for bit
                    repeats += 1
                    continue
                folders.append(folder)
                members.append(got)
                bar.update(1)
    bar.close()
    heading = (Path(first) / "results.md").read_text().splitlines()[0]
    rng = np.random.default_rng(20261225)
    lines = [
        f"# `surf-sim baseline {args.scene} --mode {args.mode}` over {len(members)} members",
        "",
        f"Member 0: {heading}",
        f"Command: `python3 scripts/baseline_ensemble.py {' '.join(sys.argv[1:])}`; member k has the",
        f"board's density k ulps from the scene's ({repeats} runs that repeated a member bit for bit",
        f"dropped; members: {', '.join(f.name for f in folders)}). Intervals: bootstrap 95 % of the mean.",
        "",
        "| Z~ | (4.1) member 0 | (4.1) mean [95 %] | std | held the full run | seconds held, mean (range) |",
        "|---|---|---|---|---|---|",
    ]
    for t in args.targets:
        key = round(t, 6)
        errs = np.array([m[key][0] for m in members])
        held = np.array([m[key][1] for m in members])
        full = sum(m[key][2] == "completed" for m in members)
        lines.append(
            f"| {t:g} | {errs[0]:.4f} | {interval(errs, rng)} | {errs.std(ddof=1):.4f} | "
            f"{full}/{len(members)} | {held.mean():.2f} ({held.min():.2f}-{held.max():.2f}) |"
        )
    means = np.array([np.mean([m[round(t, 6)][0] for t in args.targets]) for m in members])
    lines += [
        "",
        f"(4.2) over the targets: member 0 {means[0]:.4f}, mean {interval(means, rng)}, std "
        f"{means.std(ddof=1):.4f} ({100 * means.std(ddof=1) / means.mean():.1f} %), range "
        f"{means.min():.4f}-{means.max():.4f}.",
    ]
    text = "\n".join(lines) + "\n"
    (args.out / "ensemble.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
