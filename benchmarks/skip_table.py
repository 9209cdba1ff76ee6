"""What each optional phase of the SPH step costs, each measured side by side on a scene that has
it: every row times one configuration without the phase (A) and one with it (B), the two
interleaved round by round (A B, then B A, ...), and prints the Markdown table of
docs/performance.md, "What each optional phase costs".

    python3 benchmarks/skip_table.py --bin target/release/surf-sim --rounds 10   # about 12 min
    python3 benchmarks/skip_table.py --rounds 3 --only shifting,inflow     # a few rows
    python3 benchmarks/skip_table.py --replot                              # the table from the CSV
    python3 benchmarks/skip_table.py --replot --csv a.csv b.csv            # the rounds of two sittings

`bench` rows read `surf-sim bench --csv` (10 warm-up steps, then `steps` timed back to back; the
relaxation of a `--relaxed` row is cached in `--cache` and not timed) and its per-phase split;
`run` rows (probes, diagnostics, frames, which `bench` does not compute or write) time
`surf-sim run --quiet`, ms per step = the run's loop wall time over its steps (from the
point-steps/s it prints; building the scene is not in it). 2D rows run on 1 thread, 3D rows on
1 and 2 (`--threads-3d`), one process per thread count. A progress line per run goes to stderr.

Per row and thread count: the best (minimum) and the median ms/step of A and of B over the
rounds, the cost B - A of the best rounds in ms and as a share of the step with the phase, and
the per-round ratio B / A (median and quartiles); a row whose quartiles hold 1 is level (within
noise). On 1 thread also the CPU time per step (the process's user + system time less that of
the same command with one step, the set-up, over the steps; medians), which other processes'
load inflates far less than the wall time. Writes every run to `<out>/skip_table.csv` and the
table to `<out>/skip_table.md`.
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PHASES = ["neighbours_ms", "density_ms", "forces_ms", "bodies_ms", "integrate_ms", "boundaries_ms"]
FIELDS = [
    "round",
    "row",
    "phase",
    "scene",
    "variant",
    "threads",
    "kind",
    "ms_per_step",
    "points",
    "pairs_per_point",
    *PHASES,
    "steps",
    "cpu_s",
    "setup_cpu_s",
    "cpu_ms_per_step",
    "args",
]

B2, B3, DB, HS, BU = (
    "surf_board_2d",
    "surf_board_3d_coarse",
    "dam_break_2d",
    "hydrostatic_2d",
    "buchner_dam_break_2d",
)
B3F = "surf_board_3d"


def S(*kv: str) -> list[str]:
    return [a for x in kv for a in ("--set", x)]


@dataclass
class Row:
    phase: str
    scene: str  # the scene shown in the table
    kind: str  # "bench" or "run"
    length: float  # bench: timed steps; run: --end in s
    dims: int
    without: tuple[str, list[str]]  # (scene or TOML path, extra arguments)
    with_: tuple[str, list[str]]
    note: str
    relaxed: bool = False
    key: str = field(default="")
    dt: float = 0.0  # the scene's step (run rows)


def strip(tmp: Path, scene: str, sections: set[str], name: str) -> str:
    """scenes/<scene>.toml less the given [sections] (each to its next header), renamed."""
    out, skip = [], False
    for line in (ROOT / "scenes" / f"{scene}.toml").read_text().splitlines(keepends=True):
        s = line.strip()
        if s.startswith("["):
            skip = s in sections
        if not skip:
            out.append(line)
    text = re.sub(r'^name = ".*"', f'name = "{name}"', "".join(out), count=1, flags=re.M)
    path = tmp / f"{name}.toml"
    path.write_text(text)
    return str(path)


def rows(tmp: Path) -> list[Row]:
    b3_noboard = strip(tmp, B3, {"[board]", "[control]"}, "surf_board_3d_coarse_noboard")
    bu = strip(tmp, BU, {"[[probes]]"}, "buchner_noprobes")  # buchner_dam_break_2d less its probes
    free = S("board.release_time=0.0")  # the board free from the first step, as after the release
    nu0, nu3 = S("numerics.artificial_viscosity=0"), S("numerics.artificial_viscosity=0.03")
    d0, d1 = S("numerics.density_diffusion=0"), S("numerics.density_diffusion=0.1")
    ref, adami = S('numerics.boundary_density="reference"'), S('numerics.boundary_density="adami"')
    shift = S("numerics.shifting=2.0")
    closed, surf_open = S("domain.open_faces=[]"), S('domain.open_faces=["y_min","y_max","z_min","z_max"]')
    each = ["--every", "8e-5"]  # a diagnostics row every step of buchner_dam_break_2d
    # fmt: off
    r = [
        # phase, scene shown, kind, steps (bench) or end (run), dimension, without, with, note[, relaxed]
        Row("board", B2, "bench", 2000, 2, ("surf_flow_2d", ["--profile", "robust"]), (B2, free),
            "without: `surf_flow_2d --profile robust` (this scene less `[board]`, `[control]`); "
            "with: released at t = 0"),
        Row("board", B3, "bench", 300, 3, (b3_noboard, []), (B3, free),
            "without: the TOML less `[board]`, `[control]`; with: released at t = 0"),
        Row("board", B3F, "bench", 50, 3, ("surf_flow_3d", ["--profile", "robust"]), (B3F, free),
            "without: `surf_flow_3d --profile robust` (this scene less `[board]`, `[control]`); "
            "with: released at t = 0"),
        Row("artificial viscosity", B2, "bench", 1000, 2, (B2, []), (B2, nu3),
            "alpha 0 (robust) against 0.03", True),
        Row("artificial viscosity", BU, "bench", 1000, 2, (BU, nu0), (BU, []),
            "the scene's alpha 0.03 against 0 (paper profile)"),
        Row("artificial viscosity", B3, "bench", 200, 3, (B3, []), (B3, nu3),
            "alpha 0 (robust) against 0.03", True),
        Row("delta-SPH", B2, "bench", 1000, 2, (B2, d0), (B2, []),
            "delta 0.1 against 0; from the initial state (without delta the relaxation blows up at "
            "1.38 s)"),
        Row("delta-SPH", B3, "bench", 200, 3, (B3, d0), (B3, []), "delta 0.1 against 0", True),
        Row("delta-SPH", B3F, "bench", 50, 3, (B3F, d0), (B3F, []),
            "delta 0.1 against 0, from the initial state"),
        Row("delta-SPH", DB, "bench", 1000, 2, (DB, []), (DB, d1), "paper profile, delta 0 against 0.1"),
        Row("Adami walls", B2, "bench", 1000, 2, (B2, ref), (B2, []),
            '`boundary_density = "adami"` against `"reference"`', True),
        Row("Adami walls", B3, "bench", 200, 3, (B3, ref), (B3, []), '"adami" against "reference"', True),
        Row("Adami walls", B3F, "bench", 50, 3, (B3F, ref), (B3F, []),
            '"adami" against "reference", from the initial state'),
        Row("Adami walls", DB, "bench", 1000, 2, (DB, []), (DB, adami),
            'paper profile, "reference" against "adami"'),
        Row("particle shifting", B2, "bench", 1000, 2, (B2, []), (B2, shift),
            "`shifting = 2`; from the initial state (with it the relaxation blows up at 0.91 s, "
            "docs/accuracy.md)"),
        Row("particle shifting", B3, "bench", 200, 3, (B3, []), (B3, shift),
            "`shifting = 2`, from the initial state"),
        Row("particle shifting", DB, "bench", 1000, 2, (DB, []), (DB, shift),
            "paper profile, `shifting = 2`"),
        Row("periodic axes", HS, "bench", 1000, 2, (HS, S("domain.periodic=[false,false]")), (HS, []),
            "x periodic against closed (no side walls: it leaks after about 1,220 steps, so 1,000)"),
        Row("periodic axes", B3, "bench", 150, 3, (B3, S("domain.periodic=[false,false,false]")), (B3, []),
            "x periodic against closed (closed, it leaks at step 224, so 150 steps)"),
        Row("inflow", B2, "bench", 200, 2, (B2, S("inflows=[]")), (B2, []),
            "`inflows = []`: the water stops coming in, so 200 steps"),
        Row("inflow", B3, "bench", 100, 3, (B3, S("inflows=[]")), (B3, []), "`inflows = []`, 100 steps"),
        Row("outflow (open faces)", B2, "bench", 12, 2, (B2, closed), (B2, surf_open),
            "`open_faces = []` against the scene's 4: closed, the flow leaks through z_max at step 25, "
            "so 12 steps after the 10 warm-up steps"),
        Row("outflow (open faces)", B3, "bench", 30, 3, (B3, closed), (B3, surf_open),
            "as above; closed, it leaks at step 49, so 30 steps"),
        Row("free boundary, idle", DB, "bench", 1000, 2, (DB, closed), (DB, []),
            '`open_faces = []` against `["y_max"]`: nothing leaves in these steps, the pass runs'),
        Row("noise floor (A/A)", B2, "bench", 1000, 2, (B2, []), (B2, []), "the same run twice", True),
        Row("noise floor (A/A)", B3, "bench", 200, 3, (B3, []), (B3, []), "the same run twice", True),
        Row("probes", BU, "run", 0.2, 2, (bu, []), (BU, []),
            "`run --end 0.2` (2,500 steps): the TOML less its 3 `[[probes]]` (11 points), sampled "
            "with each diagnostics row (every 50 steps)"),
        Row("probes, every step", BU, "run", 0.2, 2, (bu, each), (BU, each),
            "both with a diagnostics row every step (`--every 8e-5`): probes sampled every step"),
        Row("diagnostics rows", BU, "run", 0.2, 2, (bu, ["--every", "10"]), (bu, []),
            "no probes: a row every 50 steps (`output.every`) against the first and last (`--every 10`)"),
        Row("diagnostics, every step", BU, "run", 0.2, 2, (bu, ["--every", "10"]), (bu, each),
            "no probes: `--every 8e-5` against `--every 10`"),
        Row("diagnostics, every step", B2, "run", 1.0, 2, (B2, ["--every", "100"]),
            (B2, ["--every", "0.0005"]),
            "`run --end 1` (2,000 steps, the board held): a row every step against none; `board.csv` "
            "gets a row every step in both"),
        Row("VTK frames", BU, "run", 0.2, 2, (bu, []), (bu, ["--frames", "1"]),
            "no probes: `--frames 1`, a .vtu with each row (50 frames)"),
    ]
    # fmt: on
    for k, row in enumerate(r):
        row.key = f"{k:02d}"
    return r


def child_cpu() -> float:
    """CPU seconds (user + system) of the finished children so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd: list[str]) -> tuple[str, float]:
    """stdout of `cmd` and the CPU seconds it took (children run one at a time)."""
    before = child_cpu()
    text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return text, child_cpu() - before


def bench_cmd(binary: str, cache: str, out: Path, row: Row, variant, threads: int, steps: int) -> list[str]:
    scene, args = variant
    cmd = [binary, "bench", scene, "--steps", str(steps), "--threads", str(threads), "--csv", str(out), *args]
    return cmd + (["--relaxed", "--cache", cache] if row.relaxed else [])


def run_cmd(binary: str, out: Path, variant, threads: int, end: float) -> list[str]:
    scene, args = variant
    return [
        binary,
        "--threads",
        str(threads),
        "run",
        scene,
        "--end",
        repr(end),
        "--quiet",
        "--out",
        str(out),
        *args,
    ]


RUN_LINE = re.compile(
    r"in (\d+) steps, wall [0-9.]+ s \(([0-9.e+-]+) point-steps/s at the final (\d+) points\)"
)


def once(args, tmp: Path, row: Row, variant, threads: int, short: bool = False) -> dict:
    """One process: ms/step (the tool's own timing of its steps) and the CPU seconds of the
    whole process; `short`: one step (bench) or one step's end time (run), for the set-up."""
    if row.kind == "bench":
        out = tmp / "bench.csv"
        steps = 1 if short else int(row.length)
        _, cpu = timed(bench_cmd(args.bin, args.cache, out, row, variant, threads, steps))
        with open(out) as f:
            (r,) = list(csv.DictReader(f))
        x = {k: float(r[k]) for k in ("ms_per_step", "points", "pairs_per_point", *PHASES)}
        return {**x, "cpu_s": cpu, "steps": steps}
    out = tmp / "run_out"
    end = row.dt if short else row.length
    text, cpu = timed(run_cmd(args.bin, out, variant, threads, end))
    shutil.rmtree(out, ignore_errors=True)
    m = RUN_LINE.search(text)
    if not m:
        raise RuntimeError(f"no timing line in the output of `run`:\n{text}")
    steps, rate, points = int(m.group(1)), float(m.group(2)), int(m.group(3))
    return {"ms_per_step": 1e3 * points / rate, "points": float(points), "cpu_s": cpu, "steps": steps}


def scene_dt(binary: str, scene: str, extra: list[str]) -> float:
    text = subprocess.run([binary, "show", scene, *extra], capture_output=True, text=True, check=True).stdout
    return float(re.search(r"^dt = ([0-9.eE+-]+)", text, re.M).group(1))


def measure(args, table: list[Row], tmp: Path) -> list[dict]:
    records = []
    out_csv = Path(args.out) / "skip_table.csv"
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    threads3 = [int(t) for t in args.threads_3d.split(",")]
    # The relaxed flows of every variant, made (and cached) before anything is timed, and the CPU
    # seconds of each variant's set-up on 1 thread (the process with one step: start, scene,
    # relaxed snapshot, the 10 warm-up steps, the machine limits bench measures), the least of 3.
    setup = {}
    for row in table:
        if row.kind == "run":
            row.dt = scene_dt(args.bin, row.without[0], [])
        for name, variant in (("without", row.without), ("with", row.with_)):
            print(f"set-up on 1 thread: {row.phase}, {row.scene}, {name}", file=sys.stderr, flush=True)
            setup[row.key, name] = min(
                once(args, tmp, row, variant, 1, short=True)["cpu_s"] for _ in range(3)
            )
    total = sum(2 * (len(threads3) if r.dims == 3 else 1) for r in table) * args.rounds
    done, started = 0, time.monotonic()
    with open(out_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for rnd in range(args.rounds):
            for row in table:
                for t in [1] if row.dims == 2 else threads3:
                    variants = [("without", row.without), ("with", row.with_)]
                    if rnd % 2:  # A B, then B A: neither always runs first
                        variants.reverse()
                    for name, variant in variants:
                        x = once(args, tmp, row, variant, t)
                        done += 1
                        # CPU ms per step on 1 thread: the process less its set-up, over the steps
                        # beyond the set-up's one
                        cpu_ms = (
                            1e3 * (x["cpu_s"] - setup[row.key, name]) / (x["steps"] - 1) if t == 1 else None
                        )
                        rec = {
                            "round": rnd + 1,
                            "row": row.key,
                            "phase": row.phase,
                            "scene": row.scene,
                            "variant": name,
                            "threads": t,
                            "kind": row.kind,
                            "cpu_ms_per_step": cpu_ms,
                            "setup_cpu_s": setup[row.key, name],
                            "args": " ".join([Path(variant[0]).stem, *variant[1]]),
                            **x,
                        }
                        w.writerow({k: rec.get(k, "") for k in FIELDS})
                        f.flush()
                        records.append(rec)
                        cpu_s = f", CPU {cpu_ms:.3f}" if cpu_ms is not None else ""
                        print(
                            f"[{time.monotonic() - started:6.0f} s] round {rnd + 1}/{args.rounds} "
                            f"run {done}/{total}: {row.phase}, {row.scene}, {name}, {t} thr: "
                            f"{x['ms_per_step']:.4f} ms/step{cpu_s}",
                            file=sys.stderr,
                            flush=True,
                        )
    return records


def load(path: Path) -> list[dict]:
    with open(path) as f:
        recs = list(csv.DictReader(f))
    for r in recs:
        for k in (
            "ms_per_step",
            "points",
            "pairs_per_point",
            *PHASES,
            "cpu_s",
            "setup_cpu_s",
            "cpu_ms_per_step",
        ):
            r[k] = float(r[k]) if r.get(k) not in (None, "") else None
        r["threads"], r["round"] = int(r["threads"]), int(r["round"])
    return recs


def fmt_ratio(x: float) -> str:
    return f"x{x:.2f}"


def table_md(table: list[Row], records: list[dict]) -> str:
    lines = [
        "| phase | scene | start, steps | thr | without: best / median ms | with: best / median ms "
        "| cost: ms, % of the step (best) | with / without: best, median per round [quartiles] "
        "| CPU ms/step, 1 thr: without / with, cost % (medians) | rounds | notes |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    absent = []
    for row in table:
        recs = [r for r in records if r["row"] == row.key]
        if not recs:
            continue
        for t in sorted({r["threads"] for r in recs}):
            a = {r["round"]: r for r in recs if r["threads"] == t and r["variant"] == "without"}
            b = {r["round"]: r for r in recs if r["threads"] == t and r["variant"] == "with"}
            rounds = sorted(set(a) & set(b))
            am = [a[k]["ms_per_step"] for k in rounds]
            bm = [b[k]["ms_per_step"] for k in rounds]
            ratios = [y / x for x, y in zip(am, bm, strict=True)]
            q1, med, q3 = (
                statistics.quantiles(ratios, n=4, method="inclusive") if len(ratios) > 1 else ratios * 3
            )
            best_a, best_b = min(am), min(bm)
            cost = best_b - best_a
            level = q1 <= 1.0 <= q3
            cost_s = f"{cost:+.3f}, {100 * cost / best_b:+.1f} %" + (" (level)" if level else "")
            ratio_s = f"{fmt_ratio(best_b / best_a)}, {fmt_ratio(med)} [{q1:.2f}-{q3:.2f}]"
            cpu_s = ""
            if t == 1 and a[rounds[0]].get("cpu_ms_per_step") is not None:
                ca = statistics.median(a[k]["cpu_ms_per_step"] for k in rounds)
                cb = statistics.median(b[k]["cpu_ms_per_step"] for k in rounds)
                cpu_s = f"{ca:.4f} / {cb:.4f}, {100 * (cb - ca) / cb:+.1f} %"
                # under 0.1 s of steps the set-up's spread (a few ms) swamps the difference
                if (float(a[rounds[0]]["steps"]) - 1) * ca < 100:
                    cpu_s = "(too few steps)"
            extra = []
            pa = statistics.median(a[k]["points"] for k in rounds)
            pb = statistics.median(b[k]["points"] for k in rounds)
            if abs(pb - pa) > 0.005 * pa:
                extra.append(
                    f"{pa:.0f} against {pb:.0f} points: per point-step {fmt_ratio(best_b / best_a * pa / pb)}"
                )
            if row.kind == "bench":
                ca = statistics.median(a[k]["pairs_per_point"] for k in rounds)
                cb = statistics.median(b[k]["pairs_per_point"] for k in rounds)
                if abs(cb - ca) > 0.02 * ca:
                    extra.append(f"{ca:.1f} against {cb:.1f} pairs per point")
                d = {p: statistics.median(b[k][p] - a[k][p] for k in rounds) for p in PHASES}
                p = max(d, key=lambda q: abs(d[q]))
                extra.append(f"by phase timer (median of rounds): {p[:-3]} {d[p]:+.4f} ms")
                for v, side in (("without", a), ("with", b)):
                    absent.append(
                        (
                            row,
                            t,
                            v,
                            max(side[k]["bodies_ms"] for k in rounds),
                            statistics.median(side[k]["boundaries_ms"] for k in rounds),
                            statistics.median(side[k]["ms_per_step"] for k in rounds),
                            side[rounds[0]]["args"],
                        )
                    )
            start = ("relaxed" if row.relaxed else "initial") if row.kind == "bench" else "run"
            length = f"{int(row.length)}" if row.kind == "bench" else f"end {row.length:g} s"
            lines.append(
                f"| {row.phase} | `{row.scene}` | {start}, {length} | {t} "
                f"| {best_a:.4f} / {statistics.median(am):.4f} "
                f"| {best_b:.4f} / {statistics.median(bm):.4f} | {cost_s} | {ratio_s} | {cpu_s} "
                f"| {len(rounds)} "
                f"| {'; '.join([row.note, *extra])} |"
            )
    lines += [
        "",
        "Phase timer `bodies` (ms/step, the largest of the rounds) of the bench runs of scenes "
        "without a board, and `boundaries` (median) beside the step:",
        "",
        "| configuration | thr | bodies (max) | boundaries (median) | step (median) |",
        "|---|---|---|---|---|",
    ]
    seen = set()
    for row, t, v, bodies, bnd, step, args in absent:
        has_board = row.scene in (B2, B3, B3F) and not (row.phase == "board" and v == "without")
        if has_board or (args, t) in seen:
            continue
        seen.add((args, t))
        lines.append(f"| `{args}` | {t} | {bodies:.6f} | {bnd:.4f} | {step:.4f} |")
    return "\n".join(lines)


def header(binary: str, rounds: int) -> str:
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    cpu = next(
        (ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?"
    )
    load_avg = " ".join(open("/proc/loadavg").read().split()[:3])
    return (
        f"tree {commit}, binary {binary}, {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC, {cpu}, "
        f"{os.cpu_count()} cores, {platform.node()}, load {load_avg}, {rounds} rounds"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(ROOT / "target/release/surf-sim"))
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--cache", default=str(ROOT / "out/cache"), help="relaxed-flow snapshots (bench --cache)")
    ap.add_argument("--out", default=str(ROOT / "results/skip_table"))
    ap.add_argument("--threads-3d", default="1,2", help="thread counts of the 3D bench rows")
    ap.add_argument("--only", default="", help="comma-separated substrings of the phases to time")
    ap.add_argument("--replot", action="store_true", help="print the table from <out>/skip_table.csv")
    ap.add_argument("--csv", nargs="+", help="with --replot: the CSVs to read (their rounds pooled)")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="skip_table_"))
    try:
        table = rows(tmp)
        if args.only:
            table = [r for r in table if any(s in r.phase for s in args.only.split(","))]
        out = Path(args.out)
        if args.replot:
            paths = [Path(c) for c in args.csv] if args.csv else [out / "skip_table.csv"]
            records = []
            for k, path in enumerate(paths):  # each sitting's rounds numbered apart
                for r in load(path):
                    r["round"] += 1000 * k
                    records.append(r)
            info = f"pooled from {', '.join(p.name for p in paths)}"
        else:
            info = header(args.bin, args.rounds)
            print(info, file=sys.stderr)
            records = measure(args, table, tmp)
        out.mkdir(parents=True, exist_ok=True)
        md = f"{info}\n\n{table_md(table, records)}\n"
        (out / "skip_table.md").write_text(md)
        print(md)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
