#!/usr/bin/env bash
# The robust experiments (R1, R3) over training seeds, at the paper's scale: each seed trained
# (100,000 episodes with the league and the teacher), then measured on the same 1000 test starts
# (seed 20250101): against the co-trained evader, the greedy evader, and both sides' exact best
# responses and optimal players (`pursuit exploit`), with the behaviour analysis of the
# co-trained games. Resumable: a finished step's folder is kept, a killed training resumes.
#
#   experiments/robust-seeds.sh [OUT] [CONFIG:SEED ...]
#
# Default: results/robust, R1 on seeds 101-103 and R3 on seeds 103-105.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/robust}
shift || true
runs=("$@")
if [ ${#runs[@]} -eq 0 ]; then
    runs=(r1-robust:101 r3-robust-obstacles:103 r1-robust:102 r3-robust-obstacles:104
          r1-robust:103 r3-robust-obstacles:105)
fi
# PURSUIT_BIN: a pursuit binary to use instead of building this checkout's.
if [ -n "${PURSUIT_BIN:-}" ]; then
    pursuit=$PURSUIT_BIN
else
    cargo build --release -q
    pursuit=./target/release/pursuit
fi
starts=20250101
for run in "${runs[@]}"; do
    cfg=${run%%:*}
    seed=${run##*:}
    dir=$out/$cfg-seed$seed
    mkdir -p "$out"
    if [ ! -f "$dir/summary.json" ]; then
        if [ -f "$dir/checkpoint.safetensors" ]; then
            $pursuit train --resume --out "$dir"
        else
            $pursuit train --config "configs/$cfg.toml" --seed "$seed" --out "$dir"
        fi
    fi
    [ -d "$dir/test" ] || $pursuit eval --run "$dir" --games 1000 --seed $starts --out "$dir/test"
    [ -d "$dir/test-greedy" ] ||
        $pursuit eval --run "$dir" --games 1000 --seed $starts --evader greedy --out "$dir/test-greedy"
    [ -d "$dir/exploit" ] || $pursuit exploit --pursuers "learned:$dir" --evader "learned:$dir" \
        --starts "$dir/test" --out "$dir/exploit"
    [ -d "$dir/test/analysis" ] || $pursuit analyze "$dir/test"
done
