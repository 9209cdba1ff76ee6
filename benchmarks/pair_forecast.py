"""What the 3D pair work would cost under other list layouts, counted on a jittered lattice.

    python benchmarks/pair_forecast.py            # the table in docs/performance.md
    python benchmarks/pair_forecast.py --jitter 0 # on the exact lattice

Issue 41 asks for cluster pair lists (GROMACS' nbnxm: 4 x 4 clusters, lanes masked outside the
support) and Verlet-buffer (skin) lists. Before building either, this counts, for points on a
cubic lattice of spacing dx, jittered by +-``--jitter`` dx (a relaxed flow is a disturbed
lattice), the work per pair inside the support (r < 2h) of:

- the cell scan of today's build: cells of side c, a point tests every point of the cells whose
  nearest points can lie within 2h (half of them: each pair once). Candidates per half pair;
  today's cells are 2h (``surf-sim bench`` reads 3.55-4.0 candidates per directed pair, i.e.
  7.1-8.0 per half pair, on ``surf_board_3d``);
- a skin list of radius 2h + s: pairs listed per pair inside the support, i.e. the candidate
  tests a step pays between rebuilds;
- cluster pairs: clusters of 2 x 2 x 1 (4) or 2 x 2 x 2 (8) lattice points, a cluster pair kept
  when the clusters' bounding boxes come within 2h (+ s): 4 x 4 (i and j clusters, nbnxm's
  layout) and 1 x 4 (each point against j clusters); pairs computed (every lane of a kept
  cluster pair) per pair inside the support. Its inverse is the cluster efficiency.

A count, not a timing: a cluster pair evaluates the whole pair term on every lane, masked or not,
where today's build tests candidates (a few operations each, on cell-ordered columns) and the sums
evaluate the term of listed pairs only.
"""

from __future__ import annotations

import argparse

import numpy as np


def lattice(n: int, jitter: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3).astype(float)
    return g + rng.uniform(-jitter, jitter, g.shape)


def interior(pos: np.ndarray, n: int, margin: float) -> np.ndarray:
    return np.all((pos > margin) & (pos < n - 1 - margin), axis=1)


def in_support(pos: np.ndarray, inner: np.ndarray, radius: float) -> np.ndarray:
    """Per interior point, the other points within `radius` (a boolean matrix)."""
    d = pos[inner][:, None, :] - pos[None, :, :]
    r2 = (d * d).sum(-1)
    return (r2 < radius * radius) & (r2 > 0)


def cell_candidates(pos: np.ndarray, inner: np.ndarray, cell: float, support: float) -> float:
    """Points tested per interior point by a scan of the cells that can hold a neighbour."""
    c = np.floor(pos / cell).astype(int)
    dc = c[inner][:, None, :] - c[None, :, :]
    gap = np.maximum(np.abs(dc) - 1, 0) * cell
    return float(((gap * gap).sum(-1) < support * support).sum(1).mean() - 1)


def cluster_computed(
    pos: np.ndarray, inner: np.ndarray, shape: tuple[int, int, int], radius: float, whole_i: bool
) -> float:
    """Pairs computed per interior point when every kept cluster pair computes all its lanes:
    an i cluster (``whole_i``; else each point on its own) against every j cluster whose bounding
    box comes within `radius` of the i cluster's (of the point)."""
    key = np.floor(np.round(pos) / np.array(shape)).astype(int)
    _, label = np.unique(key, axis=0, return_inverse=True)
    label = label.ravel()
    clusters = [np.flatnonzero(label == k) for k in range(label.max() + 1)]
    lo = np.array([pos[c].min(0) for c in clusters])
    hi = np.array([pos[c].max(0) for c in clusters])
    size = np.array([len(c) for c in clusters])
    computed, points = 0, 0
    if whole_i:
        owners = [k for k, c in enumerate(clusters) if inner[c].all()]
        for k in owners:
            gap = np.maximum(0, np.maximum(lo - hi[k], lo[k] - hi))
            computed += size[k] * size[(gap * gap).sum(1) < radius * radius].sum() - size[k]
            points += size[k]
    else:
        for i in np.flatnonzero(inner):
            gap = np.maximum(0, np.maximum(lo - pos[i], pos[i] - hi))
            computed += size[(gap * gap).sum(1) < radius * radius].sum() - 1
            points += 1
    return computed / points


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jitter", type=float, default=0.15, help="lattice jitter, in spacings")
    ap.add_argument("--h-over-dx", default="1,1.3,2", help="smoothing lengths to count, in spacings")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    print(
        "| h/dx | pairs in 2h per point | cell scan 2h | cell scan h | cell scan 2h/3 |"
        " skin 0.1h | skin 0.2h | skin 0.3h | skin 0.5h | 1 x 4 | 4 x 4 | 4 x 4, skin 0.2h | 8 x 8 |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for ratio in (float(x) for x in args.h_over_dx.split(",")):
        support = 2.0 * ratio
        margin = support + 2.5
        n = int(2 * margin + 6)
        pos = lattice(n, args.jitter, args.seed)
        inner = interior(pos, n, margin)
        pairs = in_support(pos, inner, support).sum(1).mean()
        half = pairs / 2
        scans = [cell_candidates(pos, inner, f * ratio, support) / 2 / half for f in (2.0, 1.0, 2 / 3)]
        skins = [
            in_support(pos, inner, support + s * ratio).sum(1).mean() / pairs for s in (0.1, 0.2, 0.3, 0.5)
        ]
        clusters = [
            cluster_computed(pos, inner, (2, 2, 1), support, whole_i=False) / pairs,
            cluster_computed(pos, inner, (2, 2, 1), support, whole_i=True) / pairs,
            cluster_computed(pos, inner, (2, 2, 1), support + 0.2 * ratio, whole_i=True) / pairs,
            cluster_computed(pos, inner, (2, 2, 2), support, whole_i=True) / pairs,
        ]
        cells = " | ".join(f"{x:.2f}" for x in scans + skins + clusters)
        print(f"| {ratio:g} | {pairs:.1f} | {cells} |")


if __name__ == "__main__":
    main()
