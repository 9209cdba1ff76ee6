#!/usr/bin/env bash
# PySPH's stock WCSPH scheme on surf-sim's 2D Martin & Moyce dam break (scenes/dam_break_2d.toml),
# a code-to-code reference for the surge front (benchmarks/pysph/README.md, "2D dam break, code
# to code").
#
#   bash benchmarks/pysph/dam_break_2d.sh
#
# Installs PySPH 1.0b2 into out/pysph-venv if needed (install_pysph.sh, as compare.sh), then runs
# benchmarks/pysph/pysph_dam_break_2d.py at each resolution a/N and writes
# tests/data/pysph_dam_break_2d_front_a<N>.csv ('# ' header lines saying what produced it, then
# T,Z sampled every 3.5e-4 s, dT = 0.0049, 715 rows), then prints the fronts' errors
# against Martin & Moyce Table 2 (front_stats.py). Settings (environment): RESOLUTIONS
# ("12.5 25 50", values of a/dx), ALPHA (artificial viscosity, 0), OUT_DIR (tests/data),
# OPENMP=1 (PySPH's OpenMP build; OMP_NUM_THREADS, default 2; OMP_WAIT_POLICY, default
# PASSIVE; the serial build is the default, faster on these small cases), PYSPH_VENV
# (out/pysph-venv), PYTHON (python3, to create the venv).
set -euo pipefail

die() { echo "dam_break_2d.sh: $*" >&2; exit 1; }

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
here=benchmarks/pysph
resolutions="${RESOLUTIONS:-12.5 25 50}"
alpha="${ALPHA:-0}"
out_dir="${OUT_DIR:-tests/data}"
venv="${PYSPH_VENV:-$root/out/pysph-venv}"
python="${PYTHON:-python3}"
every=3.5e-4 # s: 5, 10 and 20 steps at a/12.5, a/25 and a/50

source "$here/install_pysph.sh"
install_pysph "$venv" "$python" || die "installing PySPH into $venv failed"

extra=()
if [[ "${OPENMP:-0}" == 1 ]]; then
    extra+=(--openmp)
    export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
    export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}" # as compare.sh: spinning threads cost
fi
mkdir -p "$out_dir"
files=()
for n in $resolutions; do
    csv="$out_dir/pysph_dam_break_2d_front_a$n.csv"
    echo "== a/$n -> $csv"
    started=$SECONDS
    MADE_BY="bash benchmarks/pysph/dam_break_2d.sh" "$venv/bin/python" \
        "$here/pysph_dam_break_2d.py" --per-a "$n" --alpha "$alpha" --every "$every" \
        --out "$csv" -d "out/pysph_dam_break_2d/a$n" --disable-output -q "${extra[@]}" \
        || die "the PySPH run at a/$n failed"
    echo "   $((SECONDS - started)) s"
    files+=("$csv")
done
echo
"$venv/bin/python" "$here/front_stats.py" "${files[@]}"
