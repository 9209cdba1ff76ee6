#!/usr/bin/env bash
# Two builds side by side in one run, interleaved round by round (old, new, old, new, ...), so
# that load from elsewhere on the machine hits both alike; each figure is the best round.
#
#   benchmarks/compare_builds.sh OLD_SURF_SIM NEW_SURF_SIM [OLD_PYTHON NEW_PYTHON]
#
# OLD_/NEW_SURF_SIM: `surf-sim` binaries (e.g. a `git worktree` of the old commit built with
# `cargo build --release`). OLD_/NEW_PYTHON: interpreters with each build's wheel installed
# (for the vector env); omitted, the vector env is not timed. ROUNDS (default 3) sets the rounds.
# Prints a Markdown table: the paper's 3D scene on 1 and 2 threads (`surf-sim bench`, point-steps
# per second; and `surf-sim run` with its steps back to back, ms per step, timed alike for both
# builds), one 10 s 2D episode (`surf-sim baseline --targets -0.2`, wall seconds, relaxation
# cached beforehand), the native vector env at N = 32 (`benchmarks/bench_env.py`), and a 2D
# `SurfEnv`'s reset and actions in 4-action episodes (`benchmarks/bench_reset.py`).
set -euo pipefail
OLD=${1:?usage: compare_builds.sh OLD_SURF_SIM NEW_SURF_SIM [OLD_PYTHON NEW_PYTHON]}
NEW=${2:?usage: compare_builds.sh OLD_SURF_SIM NEW_SURF_SIM [OLD_PYTHON NEW_PYTHON]}
OLD_PY=${3:-}
NEW_PY=${4:-}
ROUNDS=${ROUNDS:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

best_max() { sort -g | tail -1; }
best_min() { sort -g | head -1; }

for b in old new; do
    bin=$OLD; [ $b = new ] && bin=$NEW
    # The relaxation once per build, outside the timing.
    "$bin" baseline --targets -0.2 --duration 0.01 --quiet --out "$T/warm_$b" --cache "$T/cache_$b" > /dev/null
done

for r in $(seq "$ROUNDS"); do
    for b in old new; do
        bin=$OLD; [ $b = new ] && bin=$NEW
        # The column headed pt-step/s (pt-steps/s in older builds), wherever it stands.
        "$bin" bench surf_board_3d --threads 1,2 --steps 30 2>/dev/null |
            awk -v b=$b -v dir="$T" '$1 == "scene" { for (k = 1; k <= NF; k++) if ($k ~ /^pt-steps?\/s$/) col = k }
                $1 == "surf_board_3d" { print $col > (dir "/3d_" b "_" $2) }'
        for t in 1 2; do cat "$T/3d_${b}_$t" >> "$T/3d_${b}_${t}_all"; done
        # The same scene run with its steps back to back, as `surf-sim run` takes them, timed
        # the same way for both builds: 200 steps (0.1 s) after the first 10, set-up excluded.
        # (`bench` of 242cbbe counts the pairs on one thread between timed steps, which lets
        # the other thread fall asleep; the current `bench` counts them after the last.)
        for t in 1 2; do
            for e in 0.005 0.105; do
                /usr/bin/time -f "%e" -o "$T/run_$e" "$bin" --threads "$t" run surf_board_3d \
                    --end "$e" --quiet --out "$T/run_out_$b" > /dev/null
            done
            awk -v a="$(cat "$T/run_0.005")" -v b="$(cat "$T/run_0.105")" \
                'BEGIN { printf "%.2f\n", (b - a) / 200 * 1000 }' >> "$T/run_${b}_${t}_all"
        done
        /usr/bin/time -f "%e" -o "$T/ep" "$bin" baseline --targets -0.2 --quiet --out "$T/ep_$b" \
            --cache "$T/cache_$b" > /dev/null
        cat "$T/ep" >> "$T/episode_$b"
        if [ -n "$OLD_PY" ]; then
            py=$OLD_PY; [ $b = new ] && py=$NEW_PY
            "$py" "$HERE/bench_env.py" --sizes 32 --no-async --intervals 20 --cores 2 --rounds 1 \
                --seconds 3 --json "$T/env_$b.json" > /dev/null
            "$py" -c "import json,sys; d=json.load(open(sys.argv[1])); print(round(max(r['env_steps_per_s'] for r in d if r['env']=='SurfVectorEnv' and r['num_envs']==32), 1))" \
                "$T/env_$b.json" >> "$T/env_$b"
            # Short 2D episodes (4 actions of 5 SPH steps, 2 threads): the reset, and an action.
            "$py" "$HERE/bench_reset.py" --scenes surf_board_2d --episodes 300 --threads 2 \
                --cache "$T/reset_cache_$b" --json "$T/reset_$b.json" > /dev/null 2>&1
            "$py" -c "import json,sys; r=json.load(open(sys.argv[1]))[0]; print(round(r['reset_ms'], 3), round(r['other_steps_ms'], 3))" \
                "$T/reset_$b.json" >> "$T/reset_$b"
        fi
        echo "round $r $b done" >&2
    done
done

ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2fx", b / a }'; }
echo "| what | old | new | new / old |"
echo "|---|---|---|---|"
for t in 1 2; do
    o=$(best_max < "$T/3d_old_${t}_all"); n=$(best_max < "$T/3d_new_${t}_all")
    echo "| \`surf_board_3d\`, $t thread(s), point-steps/s | $o | $n | $(ratio "$o" "$n") |"
done
for t in 1 2; do
    o=$(best_min < "$T/run_old_${t}_all"); n=$(best_min < "$T/run_new_${t}_all")
    echo "| \`surf_board_3d\` run back to back, $t thread(s), ms per step | $o | $n | $(ratio "$n" "$o") |"
done
o=$(best_min < "$T/episode_old"); n=$(best_min < "$T/episode_new")
echo "| one 10 s 2D episode, wall s | $o | $n | $(ratio "$n" "$o") |"
if [ -n "$OLD_PY" ]; then
    o=$(best_max < "$T/env_old"); n=$(best_max < "$T/env_new")
    echo "| native vector env, N = 32, 2 cores, env steps/s | $o | $n | $(ratio "$o" "$n") |"
    o=$(cut -d' ' -f1 "$T/reset_old" | best_min); n=$(cut -d' ' -f1 "$T/reset_new" | best_min)
    echo "| \`SurfEnv.reset\` after a 2D episode, ms | $o | $n | $(ratio "$n" "$o") |"
    o=$(cut -d' ' -f2 "$T/reset_old" | best_min); n=$(cut -d' ' -f2 "$T/reset_new" | best_min)
    echo "| an action of a 4-action 2D episode (5 SPH steps, 2 threads), ms | $o | $n | $(ratio "$n" "$o") |"
fi
echo "(best of $ROUNDS interleaved rounds; $(nproc) cores; load average $(cut -d' ' -f1-3 /proc/loadavg))"
