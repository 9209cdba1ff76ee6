#!/usr/bin/env python3
"""How far a one-ulp change of one input moves the controlled board: the noise floor of every
comparison between builds whose arithmetic differs in the last bit (a new pair order, another
summation, another compiler).

    python3 scripts/last_bit_ensemble.py                     # surf_board_2d, the five targets
    python3 scripts/last_bit_ensemble.py --targets -0.4 -0.2 --out out/last_bit

Runs `surf-sim baseline` once as it is and once per member, each member one input moved to
the next double (a member's folder that exists is reused), then prints: per target, when the
member's Z(t) first leaves the reference's by 1 um, 1 mm and 1 cm (time since the release),
and the spread of (4.1), (4.2) and the run lengths over the ensemble (reference and members).
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Each member moves one input of surf_board_2d to the next double away from zero:
#: (what, the scene's value, how it is set, whether the relaxed flow stays bitwise the same).
#: The board is held still through the relaxation, so its density and the controller's
#: inputs change only the controlled run; the fluid's density and the board's place (which
#: fluid points are carved out) change the relaxation too, which is itself chaotic.
MEMBERS = (
    ("control.surfer_weight", 50.0, "control.surfer_weight={}", True),
    ("board.density", 100.0, "board.density={}", True),
    ("control.sigma", 10.0, "control.sigma={}", True),
    ("control.theta_max", -0.05, "control.theta_max={}", True),
    ("the board's centre z", -0.27, "board.centre=[-0.04, {}]", False),
    ("fluid.rho0", 1000.0, "fluid.rho0={}", False),
)
THRESHOLDS = (1e-6, 1e-3, 1e-2)


def next_away(x: float) -> float:
    return math.nextafter(x, math.copysign(math.inf, x))


def member_setting(pattern: str, value: float) -> str:
    return pattern.format(repr(next_away(value)))


def run(binary: Path, out: Path, targets: list[float], cache: Path, setting: str | None) -> None:
    if (out / "results.csv").exists():
        return
    cmd = [str(binary), "baseline", "--threads", "1", "--quiet", "--out", str(out), "--cache", str(cache)]
    cmd += ["--targets", ",".join(f"{t:g}" for t in targets)]
    if setting:
        cmd += ["--set", setting]
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def board(folder: Path, target: float) -> tuple[list[float], list[float]]:
    with open(folder / f"board_{target:.2f}.csv") as f:
        rows = list(csv.DictReader(f))
    return [float(r["t"]) for r in rows], [float(r["z"]) for r in rows]


def results(folder: Path) -> dict[float, tuple[float, float]]:
    """Z~ -> ((4.1), controlled seconds) of a baseline's results.csv."""
    with open(folder / "results.csv") as f:
        rows = list(csv.DictReader(f))
    return {
        round(float(r["target_z"]), 6): (float(r["positional_error"]), float(r["end_time"])) for r in rows
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--targets", type=float, nargs="+", default=[-0.6, -0.5, -0.4, -0.3, -0.2])
    ap.add_argument("--binary", type=Path, default=ROOT / "target" / "release" / "surf-sim")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "last_bit")
    args = ap.parse_args()
    if not args.binary.exists():
        ap.error(f"--binary {args.binary} does not exist: cargo build --release --bin surf-sim")
    cache = args.out / "cache"
    folders = {"reference": (args.out / "reference", None)}
    same_relaxation = set()
    for k, (what, value, pattern, same) in enumerate(MEMBERS, 1):
        name = f"{what} + 1 ulp" + ("" if same else " (relaxation differs)")
        folders[name] = (args.out / f"member_{k}", member_setting(pattern, value))
        if same:
            same_relaxation.add(name)
    for folder, setting in folders.values():
        run(args.binary, folder, args.targets, cache, setting)

    ref = folders["reference"][0]
    print(f"## One ulp of one input: {len(MEMBERS)} members against the reference (surf_board_2d)\n")
    print("Time since the release when |Z_member - Z_reference| first exceeds 1 um / 1 mm / 1 cm:\n")
    print("| member | " + " | ".join(f"Z~ = {t:g}" for t in args.targets) + " |")
    print("|---|" + "---|" * len(args.targets))
    firsts = {thr: [] for thr in THRESHOLDS}
    for name, (folder, _) in folders.items():
        if folder == ref:
            continue
        cells = []
        for t in args.targets:
            tr, zr = board(ref, t)
            _, zm = board(folder, t)
            n = min(len(zr), len(zm))
            times = []
            for thr in THRESHOLDS:
                k = next((i for i in range(n) if abs(zr[i] - zm[i]) > thr), None)
                times.append("-" if k is None else f"{tr[k]:.2f}")
                if k is not None and name in same_relaxation:
                    firsts[thr].append(tr[k])
            cells.append(" / ".join(times))
        print(f"| {name} | " + " | ".join(cells) + " |")
    for thr in THRESHOLDS:
        if firsts[thr]:
            v = firsts[thr]
            print(
                f"\nOver the members with the same relaxed flow: |dZ| > {thr:g} m first at "
                f"{min(v):.2f}-{max(v):.2f} s "
                f"(median {statistics.median(v):.2f} s)."
            )

    table = {name: results(folder) for name, (folder, _) in folders.items()}
    print(f"\nOver the ensemble ({len(table)} runs: the reference and the members):\n")
    print("| Z~ | (4.1) reference | mean | std | range | run length (s), range |")
    print("|---|---|---|---|---|---|")
    for t in args.targets:
        key = round(t, 6)
        errs = [r[key][0] for r in table.values()]
        lens = [r[key][1] for r in table.values()]
        print(
            f"| {t:g} | {table['reference'][key][0]:.4f} | {statistics.mean(errs):.4f} | "
            f"{statistics.stdev(errs):.4f} | {min(errs):.4f}-{max(errs):.4f} | "
            f"{min(lens):.2f}-{max(lens):.2f} |"
        )
    means = [statistics.mean(r[round(t, 6)][0] for t in args.targets) for r in table.values()]
    print(
        f"\n(4.2) over the targets: reference {means[0]:.4f}, ensemble mean {statistics.mean(means):.4f}, "
        f"std {statistics.stdev(means):.4f} "
        f"({100 * statistics.stdev(means) / statistics.mean(means):.1f} %), "
        f"range {min(means):.4f}-{max(means):.4f}."
    )


if __name__ == "__main__":
    main()
