"""The board scene's accuracy as ensemble statistics (issue 42): the front's surf rows
recomputed so that chaos is not read as error.

    python3 benchmarks/surf_ensemble.py --jobs 2             # 8 members per case, ~25 min
    python3 benchmarks/surf_ensemble.py --members 12 --docs  # and write docs/surf_ensemble.md
    python3 benchmarks/surf_ensemble.py --problem sheet_wave_2d --docs  # docs/sheet_ensemble.md

The board on the wave is chaotic: one ulp of one input moves (4.1) by several per cent, so one
run against one reference run measures chaos as much as accuracy. Here every case is an
ensemble of ``--members`` runs of ``surf-sim front-case PROBLEM`` (``--problem``: surf_board_2d,
or sheet_wave_2d, the same board on the 3.5 m/s sheet wave; the relaxation from
rest, then 10 s of the paper's controller at Z~ = -0.2, one thread each) that differ only in the
last bits of one input of the start: member k has the board's density moved k ulps away from
zero (member 0 is the scene itself). The board is held through the relaxation, so the members
share the relaxed flow bit for bit and differ from the release on. Two densities a few ulps
apart can round to the same board mass and so repeat one run bit for bit: such repeats are
dropped, and a case needs at least 8 distinct members (raise ``--members`` if it has fewer).

Cases: each variant (``paper``: the scenes' own scheme, the paper's plus alpha = 0.03; ``robust``)
at the spacing factors ``--dx`` (time step the scene's), and each variant's reference: the same
variant at half the spacing and half the step, the finest affordable. Every case is compared
with *both* references, so neither profile is judged against its own kind only.

Per ensemble: the mean of (4.1) with its 95 % interval, the seconds the board stays, and the
distribution of Z over the part each member held. Against a reference ensemble: the distance
D = RMS over t of (mean Z(t) - mean Z_ref(t)) over the time at least half of both ensembles'
members are still on the board, with a bootstrap 95 % interval (members resampled in both
ensembles) and the noise floor D would read between two ensembles of the same case; and the
difference of the mean (4.1) with its interval.

Runs are stored in ``OUT/runs.jsonl`` (resumable: a rerun skips the runs already there; start a
fresh ``--out`` after a change of the solver). The report goes to ``OUT/surf_ensemble.md`` and
``OUT/surf_ensemble.png`` (``--docs``: ``docs/surf_ensemble.md`` and
``docs/figures/surf_ensemble.png``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import front  # noqa: E402  (the front's case runner and binary pinning)

ROOT = front.ROOT
#: The board scenes `front-case` runs.
PROBLEMS = ("surf_board_2d", "sheet_wave_2d")
#: The input whose last bits tell the members apart.
MEMBER_INPUT = "board.density"
#: The reference of each variant: (dx factor, dt factor).
REFERENCE = (0.5, 0.5)
BOOTSTRAP = 2000
#: Members still on the board below which a time is no longer compared.
QUORUM = 0.5


def scene_value(problem: str, key: str) -> float:
    table = tomllib.loads((ROOT / "scenes" / f"{problem}.toml").read_text())
    section, name = key.split(".")
    return float(table[section][name])


def member_setting(problem: str, k: int) -> str:
    """Member k: the input moved k ulps away from zero (repr round-trips the double)."""
    value = scene_value(problem, MEMBER_INPUT)
    for _ in range(k):
        value = math.nextafter(value, math.copysign(math.inf, value))
    return f"{MEMBER_INPUT}={value!r}"


def run_key(variant: str, dx: float, dt: float, member: int) -> str:
    return f"{variant}|{dx:g}|{dt:g}|{member}"


@dataclass
class Ensemble:
    """The members of one case: Z(t) on a common grid (NaN once a member left), (4.1), held s."""

    label: str
    t: np.ndarray
    z: np.ndarray  # members x samples
    eps: np.ndarray
    held: np.ndarray
    cpu: float  # mean CPU seconds per member

    #: Runs made, before the repeats were dropped.
    runs: int = 0

    @property
    def size(self) -> int:
        return len(self.eps)


def distinct(runs: list[dict]) -> list[dict]:
    """The runs whose Z(t) no earlier run has bit for bit: k and k + 1 ulps of the density can
    round to the same board mass, and a repeated run is not a member of its own."""
    seen: set[tuple[float, ...]] = set()
    out = []
    for r in runs:
        key = tuple(r["z"])
        if key not in seen:
            seen.add(key)
            out.append(r)
    return out


def ensemble_of(label: str, runs: list[dict]) -> Ensemble:
    every = runs[0]["z_every"]
    n = max(len(r["z"]) for r in runs)
    z = np.full((len(runs), n), np.nan)
    for i, r in enumerate(runs):
        z[i, : len(r["z"])] = r["z"]
    return Ensemble(
        label=label,
        t=np.arange(n) * every,
        z=z,
        eps=np.array([r["metrics"]["eps_4_1"] for r in runs]),
        held=np.array([r["metrics"]["control_seconds"] for r in runs]),
        cpu=float(np.mean([r["cpu_seconds"] for r in runs])),
    )


def mean_interval(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float, float]:
    """Mean and its bootstrap 95 % interval."""
    boots = rng.choice(values, size=(BOOTSTRAP, len(values))).mean(axis=1)
    lo, hi = np.percentile(boots, [2.5, 97.5])
    return float(values.mean()), float(lo), float(hi)


def compared_span(a: np.ndarray, b: np.ndarray) -> int:
    """Samples from the release on while at least QUORUM of both ensembles are on the board."""
    n = min(a.shape[1], b.shape[1])
    alive = (np.mean(~np.isnan(a[:, :n]), axis=0) >= QUORUM) & (
        np.mean(~np.isnan(b[:, :n]), axis=0) >= QUORUM
    )
    return int(np.argmin(alive)) if not alive.all() else n


def distance(a: np.ndarray, b: np.ndarray, n: int) -> float:
    diff = np.nanmean(a[:, :n], axis=0) - np.nanmean(b[:, :n], axis=0)
    return float(np.sqrt(np.mean(diff**2)))


def noise_floor(a: np.ndarray, b: np.ndarray, n: int) -> float:
    """What D reads between two ensembles drawn from the same case: the members' spread over
    the square root of their number, both ensembles' added."""

    def var_of_mean(z: np.ndarray) -> np.ndarray:
        live = np.sum(~np.isnan(z[:, :n]), axis=0)
        return np.nanvar(z[:, :n], axis=0, ddof=1) / live

    return float(np.sqrt(np.mean(var_of_mean(a) + var_of_mean(b))))


@dataclass
class Comparison:
    d: float
    d_lo: float
    d_hi: float
    floor: float
    seconds: float
    eps_diff: tuple[float, float, float]


def compare(e: Ensemble, ref: Ensemble, rng: np.random.Generator) -> Comparison:
    n = compared_span(e.z, ref.z)
    boots = []
    for _ in range(BOOTSTRAP):
        ia = rng.integers(0, e.size, e.size)
        ib = rng.integers(0, ref.size, ref.size)
        a, b = e.z[ia], ref.z[ib]
        boots.append(distance(a, b, min(n, compared_span(a, b))))
    lo, hi = np.percentile(boots, [2.5, 97.5])
    diffs = rng.choice(e.eps, (BOOTSTRAP, e.size)).mean(axis=1) - rng.choice(
        ref.eps, (BOOTSTRAP, ref.size)
    ).mean(axis=1)
    eps_lo, eps_hi = np.percentile(diffs, [2.5, 97.5])
    return Comparison(
        d=distance(e.z, ref.z, n),
        d_lo=float(lo),
        d_hi=float(hi),
        floor=noise_floor(e.z, ref.z, n),
        seconds=float(e.t[n - 1]) if n else 0.0,
        eps_diff=(float(e.eps.mean() - ref.eps.mean()), float(eps_lo), float(eps_hi)),
    )


def held_z(e: Ensemble) -> np.ndarray:
    return e.z[~np.isnan(e.z)]


def fmt_interval(m: float, lo: float, hi: float, digits: int = 3) -> str:
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def report(
    problem: str,
    ensembles: dict[tuple[str, float, float], Ensemble],
    variants: list[str],
    dxs: list[float],
    members: int,
    out_md: Path,
    out_png: Path,
    build: str,
) -> None:
    rng = np.random.default_rng(20261225)
    refs = {v: ensembles[(v, *REFERENCE)] for v in variants}
    lines = [
        f"# The {'surf' if problem == PROBLEMS[0] else 'sheet-wave'} scene's accuracy as ensemble statistics",
        "",
        f"Written by `python3 benchmarks/surf_ensemble.py --problem {problem} --members {members}`"
        f" (build {build}).",
        f"Every case is {members} runs of `surf-sim front-case {problem}` (the relaxation from rest,",
        "then 10 s of the paper's controller at Z~ = -0.2, one thread) whose board density differs",
        "in the last bits (member k: k ulps from 100). Intervals are bootstrap 95 % (members",
        f"resampled, {BOOTSTRAP} draws). The references are each variant at dx x0.5, dt x0.5.",
        "",
        "## Each ensemble",
        "",
        "A run whose Z(t) repeats an earlier member's bit for bit (k and k + 1 ulps of the density can",
        "round to the same board mass) is dropped: `members` counts the distinct runs of those made.",
        "",
        "| variant | dx | dt | members | CPU s/run | (4.1) mean [95 %] | (4.1) spread (std) |"
        " held s mean [95 %] | stayed 10 s | Z over the held part: mean, std, 5-95 % |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (v, dx, dt), e in sorted(ensembles.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        zs = held_z(e)
        p5, p95 = np.percentile(zs, [5, 95])
        lines.append(
            f"| {v} | x{dx:g} | x{dt:g} | {e.size}/{e.runs} | {e.cpu:.1f} | "
            f"{fmt_interval(*mean_interval(e.eps, rng))} | "
            f"{e.eps.std(ddof=1):.3f} | {fmt_interval(*mean_interval(e.held, rng), digits=2)} | "
            f"{int(np.sum(e.held >= 10.0 - 1e-9))}/{e.size} | "
            f"{zs.mean():.3f}, {zs.std():.3f}, {p5:.3f} to {p95:.3f} |"
        )
    lines += [
        "",
        "## Against the references",
        "",
        "D: RMS over t of the ensemble-mean Z(t) minus the reference ensemble's, over the seconds",
        f"(given) at least {QUORUM:.0%} of both ensembles are still on the board; floor: what D",
        "reads between two ensembles of one case (the members' spread over sqrt(members), both",
        "added). d(4.1): the difference of the mean (4.1) from the reference's.",
        "",
        "| variant | dx | against | D (m) [95 %] | floor (m) | seconds compared | d(4.1) [95 %] |",
        "|---|---|---|---|---|---|---|",
    ]
    results: dict[tuple[str, float, str], Comparison] = {}
    for v in variants:
        for dx in dxs:
            e = ensembles.get((v, dx, 1.0))
            if e is None:
                continue
            for rv, ref in refs.items():
                c = compare(e, ref, rng)
                results[(v, dx, rv)] = c
                lines.append(
                    f"| {v} | x{dx:g} | {rv} x0.5 | {fmt_interval(c.d, c.d_lo, c.d_hi)} | {c.floor:.3f} | "
                    f"{c.seconds:.2f} | {fmt_interval(*c.eps_diff)} |"
                )
    if len(variants) == 2:
        a, b = variants
        c = compare(refs[a], refs[b], rng)
        lines += [
            "",
            f"The two references against each other ({a} x0.5 vs {b} x0.5): D = "
            f"{fmt_interval(c.d, c.d_lo, c.d_hi)} m (floor {c.floor:.3f}) over {c.seconds:.2f} s,"
            f" d(4.1) = {fmt_interval(*c.eps_diff)}.",
        ]
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text("\n".join(lines) + "\n")
    plot(ensembles, refs, variants, results, dxs, out_png)


def plot(ensembles, refs, variants, results, dxs, out_png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_z, ax_d) = plt.subplots(1, 2, figsize=(12, 4.5))
    colours = dict(zip(variants, ["tab:red", "tab:blue", "tab:green", "tab:purple"], strict=False))
    for v in variants:
        for dx, dt, style in ((1.0, 1.0, "-"), (*REFERENCE, "--")):
            e = ensembles.get((v, dx, dt))
            if e is None:
                continue
            mean = np.nanmean(e.z, axis=0)
            std = np.nanstd(e.z, axis=0)
            ax_z.plot(e.t, mean, style, color=colours[v], label=f"{v} dx x{dx:g} (mean of {e.size})")
            ax_z.fill_between(e.t, mean - std, mean + std, color=colours[v], alpha=0.12)
    ax_z.axhline(-0.2, color="k", lw=0.8, ls=":")
    ax_z.set(xlabel="t since the release (s)", ylabel="Z (m)", title="Z(t): ensemble mean +- std")
    ax_z.legend(fontsize=8)
    for i, v in enumerate(variants):
        for j, rv in enumerate(variants):
            pts = [(dx, results[(v, dx, rv)]) for dx in dxs if (v, dx, rv) in results]
            if not pts:
                continue
            x = np.array([p[0] for p in pts]) * (1 + 0.03 * (2 * i + j - 1.5))
            d = np.array([p[1].d for p in pts])
            err = np.array([[p[1].d - p[1].d_lo, p[1].d_hi - p[1].d] for p in pts]).T
            ax_d.errorbar(
                x,
                d,
                yerr=err,
                fmt="o-" if j == i else "s--",
                color=colours[v],
                capsize=3,
                label=f"{v} vs {rv} x0.5",
            )
            ax_d.plot(x, [p[1].floor for p in pts], ":", color=colours[v], lw=0.8)
    ax_d.set(xlabel="dx factor", ylabel="D (m)", title="distance to the reference ensembles (dotted: floor)")
    ax_d.invert_xaxis()
    ax_d.legend(fontsize=8)
    fig.tight_layout()
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problem", default=PROBLEMS[0], choices=PROBLEMS, help="the board scene")
    ap.add_argument("--out", type=Path, default=None, help="default: out/surf_ensemble (out/NAME_ensemble)")
    ap.add_argument("--variants", default="paper,robust")
    ap.add_argument("--dx", default="1.5,1,0.75", help="spacing factors of the compared ensembles")
    ap.add_argument("--members", type=int, default=8, help="runs per ensemble (>= 8)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once (each on one thread)")
    ap.add_argument(
        "--docs", action="store_true", help="write docs/surf_ensemble.md (sheet_ensemble.md) + figure"
    )
    args = ap.parse_args()
    if args.out is None:
        name = "surf" if args.problem == PROBLEMS[0] else args.problem
        args.out = ROOT / "out" / f"{name}_ensemble"
    variants = args.variants.split(",")
    bad = [v for v in variants if v not in front.VARIANTS or v in front.NO_BOARD]
    if bad:
        ap.error(
            f"--variants: {bad} are not variants a board scene takes; known: {', '.join(front.VARIANTS)}"
        )
    if args.members < 8:
        ap.error(f"--members must be >= 8 (an ensemble's interval needs them), got {args.members}")
    if args.jobs < 1:
        ap.error(f"--jobs must be >= 1, got {args.jobs}")
    dxs = [float(x) for x in args.dx.split(",")]
    cases = [(v, dx, 1.0) for v in variants for dx in dxs] + [(v, *REFERENCE) for v in variants]
    runs = [(v, dx, dt, k) for (v, dx, dt) in cases for k in range(args.members)]
    args.out.mkdir(parents=True, exist_ok=True)
    store = args.out / "runs.jsonl"
    done: dict[str, dict] = {}
    if store.exists():
        for line in store.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                done[row["run"]] = row
    todo = [r for r in runs if run_key(*r) not in done]
    # The longest first, so the pool does not end on one long run.
    todo.sort(key=lambda r: -(r[1] ** -2 / r[2]))
    exe = front.surf_sim(args.out)
    from tqdm import tqdm

    print(f"{len(runs)} runs, {len(runs) - len(todo)} already in {store}", file=sys.stderr)

    def one(r: tuple[str, float, float, int]) -> dict:
        v, dx, dt, k = r
        extra = (member_setting(args.problem, k),) if k else ()
        row = front.run_case(exe, args.problem, v, dx, dt, extra=extra)
        row["run"] = run_key(*r)
        return row

    with ThreadPoolExecutor(args.jobs) as pool, store.open("a") as f:
        bar = tqdm(total=len(todo), desc="surf ensemble", unit="run")
        for row in pool.map(one, todo):
            if "error" in row:
                raise SystemExit(f"run {row['run']} failed: {row['error']}")
            f.write(json.dumps(row) + "\n")
            f.flush()
            done[row["run"]] = row
            bar.set_postfix_str(row["run"])
            bar.update(1)
        bar.close()
    ensembles = {}
    for c in cases:
        made = [done[run_key(*c, k)] for k in range(args.members)]
        members = distinct(made)
        if len(members) < 8:
            raise SystemExit(
                f"{c}: only {len(members)} of {len(made)} runs differ (the others repeat one bit for bit):"
                " rerun with a larger --members"
            )
        ensembles[c] = ensemble_of(f"{c[0]} x{c[1]:g}", members)
        ensembles[c].runs = len(made)
    build = front.build_label()
    stem = "surf_ensemble" if args.problem == PROBLEMS[0] else "sheet_ensemble"
    md, png = args.out / f"{stem}.md", args.out / f"{stem}.png"
    if args.docs:
        md, png = ROOT / "docs" / f"{stem}.md", ROOT / "docs" / "figures" / f"{stem}.png"
    report(args.problem, ensembles, variants, dxs, args.members, md, png, build)
    print(f"wrote {md} and {png}", file=sys.stderr)


if __name__ == "__main__":
    main()
