#!/usr/bin/env python3
"""Z(t) of the board for each target, like the paper's Figure 7, from `surf-sim baseline` output.

python3 scripts/plot_board.py out/baseline -o out/baseline/z_of_t.png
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
    ap.add_argument("folder", help="a folder with board_<Z~>.csv files")
    ap.add_argument("-o", "--output", default=None, help="PNG path (default: <folder>/z_of_t.png)")
    args = ap.parse_args(argv)
    files = sorted(glob.glob(os.path.join(args.folder, "board_*.csv")))
    if not files:
        sys.exit(f"no board_*.csv in {args.folder}")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, path in enumerate(files):
        target = float(os.path.basename(path)[len("board_") : -len(".csv")])
        rows = list(csv.DictReader(open(path)))
        t = [float(r["t"]) for r in rows]
        z = [float(r["z"]) for r in rows]
        colour = f"C{k % 10}"
        ax.plot(t, z, color=colour, label=f"Z~ = {target:+.1f}")
        ax.axhline(target, color=colour, ls=":", lw=0.8)
    ax.set_xlabel("t since release (s)")
    ax.set_ylabel("Z, board centre of mass along the flow (m)")
    ax.set_title(os.path.basename(os.path.abspath(args.folder)))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    out = args.output or os.path.join(args.folder, "z_of_t.png")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
