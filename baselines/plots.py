"""Z(t) per target for one policy, like the paper's Figure 7 (matplotlib, Agg: no display)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .episodes import Episode


def plot_z_of_t(episodes: Sequence[Episode], title: str, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    targets = sorted({e.target_z for e in episodes})
    for k, tz in enumerate(targets):
        colour = colours[k % len(colours)]
        for j, e in enumerate(x for x in episodes if x.target_z == tz):
            t = [m * e.dt for m in range(len(e.z))]
            label = f"Z~ = {tz:g} ({e.reason}, {e.duration:.2f} s)" if j == 0 else None
            ax.plot(t, e.z, color=colour, lw=1.2, label=label)
        ax.axhline(tz, color=colour, ls="--", lw=0.8)
    ax.set_xlabel("t since the start of control (s)")
    ax.set_ylabel("Z (m)")
    ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
