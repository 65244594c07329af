#!/usr/bin/env bash
# Usage: bash scripts/reanalyse-sweep.sh SWEEP_FILE SWEEP_DIR, then pursuit report SWEEP_DIR --overwrite.
# Re-run the analysis step (and the job's report) of every job of a sweep with the current
# binary: remove what pursuit wrote for them, then resume the job's command line. Jobs started
# before t-SNE's default changed (tsne_max_games 3000 -> 10000; no difference at 1000 test
# games) have that one recorded setting updated in their suite.json, as `reproduce` resumes a
# folder only with the settings it was started with.
set -euo pipefail
cd "$(dirname "$0")/.."
toml=$1; out=$2  # e.g. sweeps/e1-e3-seeds.toml results/sweeps/e1-e3-seeds
.venv/bin/python -m pursuit.sweep list "$toml" --out "$out" --binary target/release/pursuit | sed 's/^[^:]*: //' | while read -r line; do
    job=$(echo "$line" | sed 's/.*--out //')
    python3 - "$job/suite.json" <<'PY'
import json, sys
path = sys.argv[1]
text = open(path).read()
suite = json.loads(text)
changed = False
for e in suite["experiments"]:
    a = e["config"]["analysis"]
    if a["tsne_max_games"] == 3000:
        a["tsne_max_games"] = 10000
        changed = True
if changed:
    open(path, "w").write(text.replace('"tsne_max_games": 3000', '"tsne_max_games": 10000'))
PY
    for a in "$job"/*/test/analysis; do rm -rf "$a"; done
    rm -f "$job/report.md" "$job/report.html"
    $line > "$out/logs/reanalyse.log" 2>&1 || { echo "failed: $line"; tail -3 "$out/logs/reanalyse.log"; exit 1; }
    echo "re-analysed $job"
done
