#!/usr/bin/env bash
# surf-sim against PySPH 1.0b2 on the same 3D dam break (benchmarks/pysph/README.md).
#
#   bash benchmarks/pysph/compare.sh
#
# Creates a virtual environment with PySPH (once), builds surf-sim, then runs interleaved rounds
# (ours, PySPH, ours, PySPH, ...) at each thread count, each timing the same number of steps
# after 10 warm-up steps, and prints seconds per step and their ratio (the median over rounds).
# Settings (environment): STEPS (30), ROUNDS (2, at least 2), THREADS ("1 2"),
# PYSPH_VENV (out/pysph-venv), PYTHON (python3, to create the venv), NO_BUILD=1 (use the
# binary at target/release/surf-sim as it is).
set -euo pipefail

die() { echo "compare.sh: $*" >&2; exit 1; }

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
here=benchmarks/pysph
scene="$here/dam_break_3d.toml"
steps="${STEPS:-30}"
rounds="${ROUNDS:-2}"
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

# 1. PySPH in its own virtual environment (PySPH 1.0b2 builds against the packages below; it
# must be built without build isolation so that it sees them).
if ! "$venv/bin/python" -c "import pysph" 2>/dev/null; then
    command -v "$python" >/dev/null || die "no '$python' to create the venv (set PYTHON)"
    echo "== installing PySPH 1.0b2 into $venv"
    "$python" -m venv "$venv" || die "could not create the venv $venv (python3-venv missing?)"
    "$venv/bin/pip" install --quiet --upgrade pip
    "$venv/bin/pip" install --quiet "numpy>=2,<3" Cython mako Beaker pytools setuptools wheel \
        cyarray compyle || die "installing PySPH's build dependencies failed"
    "$venv/bin/pip" install --quiet --no-build-isolation pysph==1.0b2 \
        || die "installing pysph==1.0b2 failed"
    "$venv/bin/python" -c "import pysph" || die "pysph does not import from $venv"
fi
pysph_version="$("$venv/bin/python" -c 'import pysph; print(pysph.__version__)')"
installed=$SECONDS

# 2. Our binary.
if [[ "${NO_BUILD:-0}" != 1 ]]; then
    echo "== cargo build --release --bin surf-sim"
    cargo build --release --bin surf-sim || die "cargo build failed"
fi
[[ -x "$bin" ]] || die "no binary at $bin (run cargo build --release --bin surf-sim)"
"$bin" check "$scene"

# 3. Interleaved rounds. One line per run in $runs: threads code s_per_step.
runs="$(mktemp)"
trap 'rm -f "$runs"' EXIT

ours_once() { # threads -> s/step; bench prints a header and one row per thread count
    "$bin" --threads "$1" bench "$scene" --steps "$steps" --threads "$1" | awk '
        NR == 1 { for (i = 1; i <= NF; i++) if ($i == "ms/step") col = i; next }
        col && NF >= col { printf "%.6f\n", $col / 1000; found = 1 }
        END { if (!found) exit 1 }'
}

pysph_once() { # threads -> s/step; 1 thread runs PySPH's serial build, more its OpenMP build
    local openmp=()
    [[ "$1" -gt 1 ]] && openmp=(--openmp)
    OMP_NUM_THREADS="$1" "$venv/bin/python" "$here/pysph_dam_break_3d.py" \
        --steps "$steps" --warmup 10 "${openmp[@]}" | "$venv/bin/python" -c '
import json, sys
r = json.loads(sys.stdin.read().strip().splitlines()[-1])
if not r["finite"]:
    sys.exit("PySPH run went non-finite")
print("%.6f" % r["s_per_step"])'
}

for ((r = 1; r <= rounds; r++)); do
    for n in $threads; do
        echo "-- round $r/$rounds, $n thread(s): surf-sim, $steps steps" >&2
        s="$(ours_once "$n")" || die "surf-sim bench failed (round $r, $n threads)"
        echo "$n ours $s" >> "$runs"
        echo "   surf-sim $s s/step" >&2
        echo "-- round $r/$rounds, $n thread(s): PySPH, $steps steps (the first run of each build compiles)" >&2
        s="$(pysph_once "$n")" || die "PySPH run failed (round $r, $n threads)"
        echo "$n pysph $s" >> "$runs"
        echo "   PySPH    $s s/step" >&2
    done
done

# 4. The table: the median over rounds of each side, and PySPH / ours.
echo
echo "surf-sim $("$bin" --version | awk '{print $2}') vs PySPH $pysph_version: $scene, $steps timed steps after 10 warm-up, $rounds interleaved rounds"
echo "| threads | ours s/step | PySPH s/step | PySPH / ours | rounds (ours; PySPH) |"
echo "|---:|---:|---:|---:|---|"
for n in $threads; do
    sort -k3 -g "$runs" | awk -v n="$n" '
        $1 == n && $2 == "ours" { o[++no] = $3 }
        $1 == n && $2 == "pysph" { p[++np] = $3 }
        function median(a, k) { return k % 2 ? a[(k + 1) / 2] : (a[k / 2] + a[k / 2 + 1]) / 2 }
        END {
            mo = median(o, no); mp = median(p, np)
            so = o[1]; for (i = 2; i <= no; i++) so = so " " o[i]
            sp = p[1]; for (i = 2; i <= np; i++) sp = sp " " p[i]
            printf "| %d | %.4f | %.4f | %.1fx | %s; %s |\n", n, mo, mp, mp / mo, so, sp
        }'
done
echo
echo "install $((installed - started)) s, build and runs $((SECONDS - installed)) s"
