#!/usr/bin/env python3
"""The draft of a floating body against time, one line per spacing and folder, from the
`*_series.csv` files that `surf-sim validate` writes for the floating box and the thin board,
with the linear-hydrostatics draft as a dashed line.

    surf-sim validate --full --only floating_board_2d_small --out out/board_paper
    python3 scripts/plot_floating.py out/board_paper out/board_robust --draft 0.01 \\
        --titles "paper;robust" -o docs/figures/floating_board_draft.png
"""

import argparse
import csv
import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def series(path):
    rows = list(csv.DictReader(open(path)))
    return [float(r["t"]) for r in rows], [1e3 * float(r["draft"]) for r in rows]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folders", nargs="+", help="`surf-sim validate --out` folders (one panel each)")
    ap.add_argument("--draft", type=float, required=True, help="the linear-hydrostatics draft (m)")
    ap.add_argument("--titles", default=None, help="the panels' titles, ';' between (default: the folders)")
    ap.add_argument("-o", "--output", required=True, help="PNG path")
    args = ap.parse_args(argv)
    n = len(args.folders)
    names = [os.path.basename(os.path.normpath(f)) for f in args.folders]
    titles = args.titles.split(";") if args.titles else names
    if len(titles) != n:
        sys.exit(f"--titles has {len(titles)} titles for {n} folders")
    fig, axes = plt.subplots(1, n, figsize=(6 * n, 4), sharey=True, squeeze=False)
    for ax, folder, title in zip(axes[0], args.folders, titles, strict=True):
        files = glob.glob(os.path.join(folder, "*_series.csv"))
        if not files:
            sys.exit(f"no *_series.csv in {folder}")
        spacing = {f: float(re.search(r"_dx([0-9.e-]+)_series\.csv$", f).group(1)) for f in files}
        for path in sorted(files, key=spacing.get, reverse=True):
            t, d = series(path)
            ax.plot(t, d, lw=0.8, label=f"dx {spacing[path]:g}")
        ax.axhline(1e3 * args.draft, color="k", ls="--", lw=1, label="Archimedes")
        ax.set_title(title)
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=8)
    axes[0][0].set_ylabel("draft against the far-field surface (mm)")
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
