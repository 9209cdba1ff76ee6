"""The surge front of dam-break CSVs (T,Z; '#' lines skipped) against Martin & Moyce Table 2.

    python benchmarks/pysph/front_stats.py tests/data/pysph_dam_break_2d_front_a*.csv

For each file, as surf-sim's validation measures its own front (src/tools/validation/
dam_break.rs, resolution.rs): the RMS and the largest relative error (Z_run - Z) / Z at the
table's T values (the T = 0 row skipped, only rows the run reaches), the run's Z linearly
interpolated; the late speed dZ/dT, least squares over the table's rows with T >= 2 and over the
run's samples with 2 <= T <= the last table T reached; and, as a diagnosis, the delay s (0 to 1
in T, steps of 0.001) that brings Z_run(T - s) closest to the table (the run's Z(0) before its
start) with the RMS at that delay. Prints a Markdown table. Numpy only.
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TABLE2 = os.path.join(HERE, "..", "..", "tests", "data", "mm1952_surge_front_n2_2_a2.25in_table2.csv")
LATE_FROM = 2.0


def read_csv(path):
    """The two columns of a CSV with '#' comment lines and one header line."""
    with open(path) as f:
        lines = [ln for ln in f if ln.strip() and not ln.startswith("#")]
    data = np.array([[float(v) for v in ln.split(",")[:2]] for ln in lines[1:]])
    return data[:, 0], data[:, 1]


def slope(x, y):
    x, y = np.asarray(x), np.asarray(y)
    dx = x - x.mean()
    return float(np.sum(dx * (y - y.mean())) / np.sum(dx * dx))


def stats(path, table=TABLE2):
    t_mm, z_mm = read_csv(table)
    t_run, z_run = read_csv(path)
    keep = (t_mm > 0.0) & (t_mm <= t_run[-1])
    t_mm, z_mm = t_mm[keep], z_mm[keep]
    rel = (np.interp(t_mm, t_run, z_run) - z_mm) / z_mm
    late = t_mm >= LATE_FROM
    span = (t_run >= LATE_FROM) & (t_run <= t_mm[-1])
    z0 = z_run[0]

    def rms_at(shift):
        z = np.where(t_mm - shift <= 0.0, z0, np.interp(t_mm - shift, t_run, z_run))
        return float(np.sqrt(np.mean(((z - z_mm) / z_mm) ** 2)))

    shifts = np.arange(1001) * 1e-3
    errors = [rms_at(s) for s in shifts]
    best = int(np.argmin(errors))
    return {
        "file": path,
        "best_shift": float(shifts[best]),
        "rms_at_best_shift": errors[best],
        "samples": int(keep.sum()),
        "rms": float(np.sqrt(np.mean(rel**2))),
        "max": float(rel[np.argmax(np.abs(rel))]),
        "z_last": float(np.interp(t_mm[-1], t_run, z_run)),
        "t_last": float(t_mm[-1]),
        "late_mm": slope(t_mm[late], z_mm[late]),
        "late_run": slope(t_run[span], z_run[span]),
    }


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__.strip().splitlines()[0] + "\nusage: front_stats.py CSV...")
    print(
        "| file | front RMS vs M&M | max error | Z(3.33) (M&M 4.11) "
        "| late dZ/dT run | late dZ/dT M&M | best delay in T | RMS once delayed |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for path in sys.argv[1:]:
        s = stats(path)
        print(
            f"| {os.path.basename(path)} | {100 * s['rms']:.2f}% | {100 * s['max']:+.1f}% "
            f"| {s['z_last']:.3f} | {s['late_run']:.3f} ({100 * (s['late_run'] / s['late_mm'] - 1):+.1f}%) "
            f"| {s['late_mm']:.3f} | {s['best_shift']:.3f} | {100 * s['rms_at_best_shift']:.2f}% |"
        )


if __name__ == "__main__":
    main()
