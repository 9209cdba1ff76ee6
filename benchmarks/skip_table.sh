#!/usr/bin/env bash
# What each optional phase of the SPH step costs: every row times the same scene without and
# with one phase, the two interleaved round by round (A, B, A, B, ...), and prints the Markdown
# table of docs/performance.md, "What each optional phase costs".
#
#   bash benchmarks/skip_table.sh                      # ROUNDS=5, threads 1 and 2
#   ROUNDS=7 BIN=target/release/surf-sim bash benchmarks/skip_table.sh
#
# ms/step "without" and "with" are the best round of each; the cost is 1 - without/with of the
# median round's ratio with/without (the share of the step with the phase that the phase
# takes); the spread is the quartiles of the per-round ratios, and a row whose quartiles hold
# 1.00 is "level (within noise)". Bench rows time `surf-sim bench` (10 warm-up steps,
# then --steps), which computes no probes and writes no output; the output rows time
# `surf-sim run` (ms per step = the run's wall time over its steps, from its point-steps/s).
# About a minute a round on a loaded 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
export BIN="${BIN:-target/release/surf-sim}" ROUNDS="${ROUNDS:-5}"
[ -x "$BIN" ] || cargo build --release --bin surf-sim
echo "commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src scenes || echo ' (src or scenes modified)'), $(date -u +%Y-%m-%d), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $ROUNDS rounds"
exec python3 - <<'EOF'
import csv, os, re, shutil, statistics, subprocess, sys, tempfile

BIN, ROUNDS = os.environ["BIN"], int(os.environ["ROUNDS"])
tmp = tempfile.mkdtemp(prefix="skip_table_")

def strip(scene, sections, name=None):
    """A copy of scenes/<scene>.toml in tmp without the given [sections] (to their next header)."""
    out, skip = [], False
    for line in open(f"scenes/{scene}.toml"):
        s = line.strip()
        if s.startswith("["):
            skip = s in sections
        if not skip:
            out.append(line)
    text = "".join(out)
    if name:
        text = re.sub(r'^name = ".*"', f'name = "{name}"', text, count=1, flags=re.M)
    path = f"{tmp}/{name or scene}.toml"
    open(path, "w").write(text)
    return path

b2_noboard = strip("surf_board_2d", {"[board]", "[control]"}, "surf_board_2d_noboard")
b3_noboard = strip("surf_board_3d_coarse", {"[board]", "[control]"}, "surf_board_3d_coarse_noboard")
buchner_noprobes = strip("buchner_dam_break_2d", {"[[probes]]"}, "buchner_noprobes")

def S(*kv):
    return [a for x in kv for a in ("--set", x)]

B2, B3, DB, HS, BU = "surf_board_2d", "surf_board_3d_coarse", "dam_break_2d", "hydrostatic_2d", "buchner_dam_break_2d"
FREE = S("board.release_time=0.0")  # the board free from the start, as after the release
# (phase, scene shown, kind, steps or end, threads, (without scene, args), (with scene, args), note)
ROWS = [
    ("board", B2, "bench", 2000, [1, 2], (b2_noboard, []), (B2, FREE),
     "without: the TOML less [board], [control] (= surf_flow_2d with alpha 0.03); with: released at t = 0"),
    ("board", B3, "bench", 300, [1, 2], (b3_noboard, []), (B3, FREE),
     "without: the TOML less [board], [control]; with: released at t = 0"),
    ("artificial viscosity", B2, "bench", 2000, [1, 2], (B2, S("numerics.artificial_viscosity=0")), (B2, []),
     "alpha 0.03 against 0"),
    ("artificial viscosity", B3, "bench", 300, [1, 2], (B3, S("numerics.artificial_viscosity=0")), (B3, []),
     "alpha 0.03 against 0"),
    ("delta-SPH", DB, "bench", 1500, [1, 2], (DB, []), (DB, S("numerics.density_diffusion=0.1")), "delta 0.1"),
    ("delta-SPH", B2, "bench", 2000, [1, 2], (B2, []), (B2, S("numerics.density_diffusion=0.1")), "delta 0.1"),
    ("Adami walls", DB, "bench", 1500, [1, 2], (DB, []), (DB, S('numerics.boundary_density="adami"')), ""),
    ("Adami walls", B2, "bench", 2000, [1, 2], (B2, []), (B2, S('numerics.boundary_density="adami"')), ""),
    ("particle shifting", DB, "bench", 1500, [1, 2], (DB, []), (DB, S("numerics.shifting=2.0")), "A = 2"),
    ("particle shifting", B2, "bench", 2000, [1, 2], (B2, []), (B2, S("numerics.shifting=2.0")), "A = 2"),
    ("periodic axes", HS, "bench", 1000, [1, 2], (HS, S("domain.periodic=[false,false]")), (HS, []),
     "x periodic against closed without walls (leaks after 1,220 steps, so 1,000)"),
    ("periodic axes", B3, "bench", 200, [1, 2], (B3, S("domain.periodic=[false,false,false]")), (B3, []),
     "x periodic against closed (leaks after 250 steps, so 200)"),
    ("inflow", B2, "bench", 200, [1, 2], (B2, S("inflows=[]")), (B2, []),
     "inflows = []: the water stops coming in, so 200 steps only"),
    ("inflow", B3, "bench", 100, [1, 2], (B3, S("inflows=[]")), (B3, []),
     "inflows = []: the water stops coming in, so 100 steps only"),
    ("free boundary (open top)", DB, "bench", 1500, [1, 2], (DB, S("domain.open_faces=[]")), (DB, []),
     "open_faces = [] against the open top; nothing leaves in these steps"),
    ("probes", BU, "run", 0.2, [1, 2], (buchner_noprobes, []), (BU, []),
     "run --end 0.2 (2,500 steps); the TOML less its 3 [[probes]] (11 points), sampled every 50 steps"),
    ("diagnostics rows", BU, "run", 0.2, [1, 2], (buchner_noprobes, ["--every", "10"]), (buchner_noprobes, []),
     "run, no probes: a row every 0.004 s (50 steps) against only the first and last"),
    ("diagnostics rows, every step", BU, "run", 0.2, [2], (buchner_noprobes, ["--every", "10"]),
     (buchner_noprobes, ["--every", "8e-5"]), "run, no probes: --every 8e-5 (every step)"),
    ("VTK frames", BU, "run", 0.2, [2], (buchner_noprobes, []), (buchner_noprobes, ["--frames", "1"]),
     "run, no probes: --frames 1, a .vtu per row (50 frames, 25 MB)"),
]
PHASES = ["neighbours_ms", "density_ms", "forces_ms", "bodies_ms", "integrate_ms", "boundaries_ms"]

def bench(scene, args, steps, threads):
    out = f"{tmp}/bench.csv"
    cmd = [BIN, "bench", scene, "--steps", str(steps), "--threads", ",".join(map(str, threads)),
           "--csv", out] + args
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return {int(r["threads"]): {"ms": float(r["ms_per_step"]), "points": float(r["points"]),
                                "pairs": float(r["pairs_per_point"]),
                                **{p: float(r[p]) for p in PHASES}}
            for r in csv.DictReader(open(out))}

def run(scene, args, end, threads):
    res = {}
    for t in threads:
        out = f"{tmp}/run_out"
        cmd = [BIN, "--threads", str(t), "run", scene, "--end", str(end), "--quiet", "--out", out] + args
        text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        shutil.rmtree(out, ignore_errors=True)
        m = re.search(r"\(([0-9.e+]+) point-steps/s at the final (\d+) points\)", text)
        res[t] = {"ms": 1e3 * int(m.group(2)) / float(m.group(1)), "points": float(m.group(2))}
    return res

# samples[row][variant][threads] = list over rounds
samples = [[{t: [] for t in row[4]} for _ in range(2)] for row in ROWS]
for r in range(ROUNDS):
    for k, (phase, shown, kind, n, threads, without, with_, note) in enumerate(ROWS):
        if kind == "run":  # one thread count per process: interleave per thread count
            for t in threads:
                for v, (scene, args) in enumerate((without, with_)):
                    samples[k][v][t].append(run(scene, args, n, [t])[t])
        else:
            for v, (scene, args) in enumerate((without, with_)):
                for t, x in bench(scene, args, n, threads).items():
                    samples[k][v][t].append(x)
    print(f"round {r + 1}/{ROUNDS} done", file=sys.stderr, flush=True)

print()
print("| phase | scene | ms/step without | with | cost of the phase (% of the step) | threads | notes |")
print("|---|---|---|---|---|---|---|")
for k, (phase, shown, kind, n, threads, without, with_, note) in enumerate(ROWS):
    for t in threads:
        a, b = samples[k][0][t], samples[k][1][t]
        ratios = [y["ms"] / x["ms"] for x, y in zip(a, b)]
        q1, med, q3 = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3
        best_a, best_b = min(x["ms"] for x in a), min(y["ms"] for y in b)
        spread = f"x{med:.2f}, quartiles {q1:.2f}-{q3:.2f}, best-of x{best_b / best_a:.2f}"
        if q1 <= 1.0 <= q3:
            cost = f"level (within noise): {spread}"
        else:
            cost = f"{100 * (1 - 1 / med):+.0f} % ({spread})"
        extra = []
        pa = statistics.median(x["points"] for x in a)
        pb = statistics.median(y["points"] for y in b)
        if abs(pb - pa) > 0.005 * pa:
            extra.append(f"{pa:.0f} against {pb:.0f} points, per point-step x{med * pa / pb:.2f}")
        if kind == "bench":
            ca = statistics.median(x["pairs"] for x in a)
            cb = statistics.median(y["pairs"] for y in b)
            if abs(cb - ca) > 0.02 * ca:
                extra.append(f"{ca:.1f} against {cb:.1f} pairs per point")
            d = {p: statistics.median(y[p] - x[p] for x, y in zip(a, b)) for p in PHASES}
            p = max(d, key=lambda q: abs(d[q]))
            extra.append(f"most in {p[:-3]} ({d[p]:+.3f} ms)")
        print(f"| {phase} | `{shown}` | {best_a:.3f} | {best_b:.3f} | {cost} | {t} | "
              f"{'; '.join([note] + extra if note else extra)} |")
shutil.rmtree(tmp, ignore_errors=True)
EOF
