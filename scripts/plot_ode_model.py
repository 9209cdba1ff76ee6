#!/usr/bin/env python3
"""Z, V and theta of the linearised model (2.8) for each mu, like the paper's Figure 8, from
`surf-sim ode-model` output.

    python3 scripts/plot_ode_model.py out/ode_model -o out/ode_model/figure8.png
"""

import argparse
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder")
    ap.add_argument("-o", "--output", default=None)
    args = ap.parse_args(argv)

    def mu_of(path):
        return float(os.path.basename(path)[3:-4])

    files = sorted(glob.glob(os.path.join(args.folder, "mu_*.csv")), key=mu_of)
    if not files:
        sys.exit(f"no mu_*.csv in {args.folder}")
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for path in files:
        mu = float(os.path.basename(path)[3:-4])
        rows = list(csv.DictReader(open(path)))
        t = [float(r["t"]) for r in rows]
        for ax, key in zip(axes, ["z", "v", "theta"], strict=False):
            ax.plot(t, [float(r[key]) for r in rows], label=f"mu = {mu:g}")
    for ax, label in zip(axes, ["Z (m)", "V (m/s)", "theta (rad)"], strict=False):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].axhline(-0.5, color="k", ls=":", lw=0.8)
    axes[0].legend(fontsize=8, ncol=3)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Linearised model (2.8), mu_actual = 20, Z~ = -0.5")
    out = args.output or os.path.join(args.folder, "figure8.png")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
