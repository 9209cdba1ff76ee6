#!/usr/bin/env bash
# surf-sim against PySPH 1.0b2 on the same 3D dam break (benchmarks/pysph/README.md).
#
#   bash benchmarks/pysph/compare.sh
#
# Creates a virtual environment with PySPH (once), builds surf-sim, then runs interleaved rounds
# (surf-sim, PySPH, PySPH with cached neighbour lists, then again) at each thread count, each
# timing the same number of steps after 10 warm-up steps, and prints the median seconds per step
# and the ratio. Settings (environment): STEPS (30), ROUNDS (3, at least 2), THREADS ("1 2"),
# PYSPH_VENV (out/pysph-venv), PYTHON (python3, to create the venv), NO_BUILD=1 (use the
# binary at target/release/surf-sim as it is), OMP_WAIT_POLICY (PASSIVE).
set -euo pipefail

die() { echo "compare.sh: $*" >&2; exit 1; }

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
here=benchmarks/pysph
scene="$here/dam_break_3d.toml"
steps="${STEPS:-30}"
rounds="${ROUNDS:-3}"
threads="${THREADS:-1 2}"
venv="${PYSPH_VENV:-$root/out/pysph-venv}"
python="${PYTHON:-python3}"
bin="$root/target/release/surf-sim"

[[ "$steps" =~ ^[1-9][0-9]*$ ]] || die "STEPS must be a whole number >= 1, got '$steps'"
[[ "$rounds" =~ ^[0-9]+$ && "$rounds" -ge 2 ]] || die "ROUNDS must be a whole number >= 2, got '$rounds'"
for n in $threads; do
    [[ "$n" =~ ^[1-9][0-9]*$ ]] || die "THREADS must list whole numbers >= 1, got '$threads'"
done
[[ -f "$scene" ]] || die "scene $scene is missing"

started=$SECONDS

# 1. PySPH in its own virtual environment (install_pysph.sh).
source "$here/install_pysph.sh"
install_pysph "$venv" "$python" || die "installing PySPH into $venv failed"
pysph_version="$("$venv/bin/python" -c 'import pysph; print(pysph.__version__)')"
installed=$SECONDS

# 2. Our binary.
if [[ "${NO_BUILD:-0}" != 1 ]]; then
    echo "== cargo build --release --bin surf-sim"
    cargo build --release --bin surf-sim || die "cargo build failed"
fi
[[ -x "$bin" ]] || die "no binary at $bin (run cargo build --release --bin surf-sim)"
"$bin" check "$scene"

# 3. Interleaved rounds: surf-sim, PySPH with its default neighbour search (Application's
# --nnps ll), PySPH with cached neighbour lists (--cache-nnps), then again. One line per run in
# $runs: threads side s_per_step.
runs="$(mktemp)"
trap 'rm -f "$runs"' EXIT

ours_once() { # threads -> s/step; bench prints a header and one row per thread count
    "$bin" --threads "$1" bench "$scene" --steps "$steps" --threads "$1" | awk '
        NR == 1 { for (i = 1; i <= NF; i++) if ($i == "ms/step") col = i; next }
        col && NF >= col && !found { printf "%.6f\n", $col / 1000; found = 1 }
        END { if (!found) exit 1 }'
}

# threads [--cache-nnps] -> s/step. One thread runs PySPH's serial build, more its OpenMP build
# with OMP_NUM_THREADS threads; OMP_WAIT_POLICY is PASSIVE unless set (on a loaded machine
# spinning OpenMP threads cost PySPH up to 2x).
pysph_once() {
    local args=(--steps "$steps" --warmup 10)
    [[ "$1" -gt 1 ]] && args+=(--openmp)
    [[ $# -gt 1 ]] && args+=("$2")
    OMP_NUM_THREADS="$1" OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}" \
        "$venv/bin/python" "$here/pysph_dam_break_3d.py" --scene "$scene" "${args[@]}" | "$venv/bin/python" -c '
import json, sys
r = json.loads(sys.stdin.read().strip().splitlines()[-1])
if not r["finite"]:
    sys.exit("PySPH run went non-finite")
print("%.6f" % r["s_per_step"])'
}

record() { # threads side round command... : runs the command, records and shows its s/step
    local n="$1" side="$2" round="$3" s
    shift 3
    echo "-- round $round/$rounds, $n thread(s): $side, $steps steps" >&2
    s="$("$@")" || die "$side failed (round $round, $n threads)"
    echo "$n $side $s" >> "$runs"
    echo "   $side: $s s/step" >&2
}

echo "== $rounds interleaved rounds at threads: $threads (the first PySPH run of each build compiles it)"
for ((r = 1; r <= rounds; r++)); do
    for n in $threads; do
        record "$n" surf-sim "$r" ours_once "$n"
        record "$n" pysph "$r" pysph_once "$n"
        record "$n" pysph-cached "$r" pysph_once "$n" --cache-nnps
    done
done

# 4. The table: the median over rounds of each side; the ratio against PySPH's faster variant.
echo
echo "surf-sim $("$bin" --version | awk '{print $2}') vs PySPH $pysph_version: $scene," \
    "$steps timed steps after 10 warm-up, median of $rounds interleaved rounds"
echo "| threads | surf-sim s/step | PySPH s/step | PySPH cached s/step | PySPH (faster) / surf-sim |"
echo "|---:|---:|---:|---:|---:|"
for n in $threads; do
    sort -k3 -g "$runs" | awk -v n="$n" '
        $1 == n { v[$2, ++k[$2]] = $3 }
        function median(side, c) {
            c = k[side]
            return c % 2 ? v[side, (c + 1) / 2] : (v[side, c / 2] + v[side, c / 2 + 1]) / 2
        }
        END {
            o = median("surf-sim"); p = median("pysph"); q = median("pysph-cached")
            best = p < q ? p : q
            printf "| %d | %.4f | %.4f | %.4f | %.1fx |\n", n, o, p, q, best / o
        }'
done
echo
echo "every run (threads side s/step):"
sort -s -k1,1n -k2,2 "$runs" | sed 's/^/  /'
echo "install $((installed - started)) s, build and runs $((SECONDS - installed)) s"
