"""The results table of the README's "Baselines" section from the evaluation summaries.

python -m baselines.report out/baselines/eval/*/summary.json [--sweep out/baselines/sweep_2d]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .sweep import load_runs, table


def _policy_name(s: dict[str, Any]) -> str:
    meta = s.get("policy_meta", {})
    law = ", ".join(f"{k} = {meta[k]:g}" for k in ("mu", "theta_tilde", "k_nudge") if k in meta)
    return f"{s['label']} ({law})" if law else s["label"]


def markdown(summaries: list[dict[str, Any]]) -> str:
    targets = list(summaries[0]["per_target"]) if summaries else []
    head = (
        ["policy", "(4.2)"]
        + [f"Z~ = {t}" for t in targets]
        + ["mean run (s)", "control interval", "training steps", "training wall (s)", "eval wall (s)"]
    )
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in sorted(summaries, key=lambda s: s["eps_bar"]):
        meta = s.get("policy_meta", {})
        row = [_policy_name(s), f"{s['eps_bar']:.3e}"]
        row += [f"{s['per_target'].get(t, float('nan')):.3e}" for t in targets]
        row += [
            f"{s['mean_duration_s']:.2f}",
            str(s["control_interval"]),
            str(meta.get("steps_trained", "-")),
            str(meta.get("wall_seconds", "-")),
            str(s["wall_seconds"]),
        ]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def best_sweep_cell(sweep_dir: Path) -> tuple[float, float, float] | None:
    """(mu, theta~, (4.2)) of the best complete cell of a sweep folder."""
    runs = load_runs(sweep_dir / "runs.jsonl")
    mus = sorted({r["mu"] for r in runs.values()})
    thetas = sorted({r["theta_tilde"] for r in runs.values()})
    targets = sorted({r["target_z"] for r in runs.values()})
    cells = table(runs, mus, thetas, targets)
    if not cells:
        return None
    (mu, th), e = min(cells.items(), key=lambda kv: kv[1])
    return mu, th, e


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("summaries", type=Path, nargs="+", help="summary.json files of baselines.evaluate")
    ap.add_argument("--sweep", type=Path, default=None, help="a sweep folder: print its best cell")
    args = ap.parse_args(argv)
    text = markdown([json.loads(p.read_text()) for p in args.summaries])
    if args.sweep is not None:
        best = best_sweep_cell(args.sweep)
        if best is not None:
            mu, th, e = best
            text += f"\nBest sweep cell ({args.sweep}): mu = {mu:g}, theta~ = {th:g}, (4.2) = {e:.3e}\n"
    print(text)
    return text


if __name__ == "__main__":
    main()
