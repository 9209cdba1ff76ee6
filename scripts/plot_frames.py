#!/usr/bin/env python3
"""Side views of surf-sim VTK frames: points coloured by speed (fluid) or kind.

python3 scripts/plot_frames.py out/surf_flow_2d/frame_00003.vtu ... -o strip.png
"""

import argparse
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_vtu(path):
    text = open(path).read()
    arrays = {}
    for name, body in re.findall(r'<DataArray[^>]*Name="(\w+)"[^>]*>(.*?)</DataArray>', text, re.S):
        arrays[name] = np.array(body.split(), dtype=float)
    pts = re.search(r"<Points>\s*<DataArray[^>]*>(.*?)</DataArray>", text, re.S).group(1)
    arrays["points"] = np.array(pts.split(), dtype=float).reshape(-1, 3)
    arrays["velocity"] = arrays["velocity"].reshape(-1, 3)
    return arrays


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("frames", nargs="+")
    ap.add_argument("-o", "--output", default="frames.png")
    ap.add_argument("--titles", nargs="*", help="one title per frame")
    args = ap.parse_args(argv)
    n = len(args.frames)
    fig, axes = plt.subplots(n, 1, figsize=(6.4, 2.5 * n), squeeze=False)  # the domain is 2.4:1
    for k, (ax, path) in enumerate(zip(axes[:, 0], args.frames, strict=False)):
        d = read_vtu(path)
        p, kind = d["points"], d["kind"].astype(int)
        speed = np.linalg.norm(d["velocity"], axis=1)
        # Side view: z along the flow (horizontal), y up. 3D frames are projected.
        z, y = p[:, 2], p[:, 1]
        fluid = kind == 0
        sc = ax.scatter(z[fluid], y[fluid], c=speed[fluid], s=3, cmap="viridis", vmin=0, vmax=4)
        others = [
            (1, "navy", "wall"),
            (2, "deepskyblue", "inflow ghost"),
            (3, "lightgrey", "outflow ghost"),
            (4, "red", "board"),
        ]
        for kd, colour, label in others:
            m = kind == kd
            if m.any():
                ax.scatter(z[m], y[m], s=3, c=colour, label=label)
        ax.set_aspect("equal")
        ax.set_xlim(-0.9, 0.9)
        ax.set_ylim(-0.4, 0.35)
        ax.set_title(args.titles[k] if args.titles and k < len(args.titles) else path, fontsize=9)
        ax.set_xlabel("z (m)")
        ax.set_ylabel("y (m)")
        fig.colorbar(sc, ax=ax, label="|u| (m/s)", fraction=0.025)
    axes[0, 0].legend(loc="upper right", fontsize=7, markerscale=3)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    sys.exit(main())
