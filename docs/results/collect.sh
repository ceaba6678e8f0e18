#!/usr/bin/env bash
# Copies what the finished runs under runs/ produced into docs/results/runs/, then regenerates
# the tables and figures from those copies. Each run keeps its config.json, sweep-config.json,
# sweep.jsonl (wall time per phase), eval.json and eval-holdout.json, and a metrics.jsonl cut
# down to the updates that ran a curriculum test (what `siams table` and `siams plot` read).
# Checkpoints stay in runs/ (not committed).
#
# Usage: bash docs/results/collect.sh [SIAMS_BINARY]   (from the repository root)
set -euo pipefail
cd "$(dirname "$0")/../.."
siams="${1:-target/release/siams}"
dest=docs/results/runs
find runs -name eval.json -printf '%h\n' | sort | while read -r run; do
  # Pilots (runs/pilots/…) are kept apart from the tables' runs.
  case "$run" in
    runs/pilots/*) out="docs/results/pilot-runs/${run#runs/pilots/}" ;;
    *) out="$dest/${run#runs/}" ;;
  esac
  mkdir -p "$out"
  for f in config.json sweep-config.json sweep.jsonl eval.json eval-holdout.json; do
    if [ -f "$run/$f" ]; then cp "$run/$f" "$out/$f"; fi
  done
  grep '"tests":' "$run/metrics.jsonl" > "$out/metrics.jsonl" || true
done
find runs -name grid.toml | while read -r grid; do
  case "$grid" in
    runs/pilots/*) continue ;; # pilots' grids are in docs/results/grids/pilots
    *) out="$dest/${grid#runs/}" ;;
  esac
  mkdir -p "$(dirname "$out")"
  cp "$grid" "$out"
done
"$siams" table --runs "$dest" > docs/results/table.md
"$siams" table --runs "$dest" --json > docs/results/table.json
rm -rf docs/results/figures
"$siams" plot --runs "$dest" --out docs/results/figures > /dev/null
if [ -n "$(find docs/results/pilot-runs -name eval.json 2>/dev/null)" ]; then
  "$siams" table --runs docs/results/pilot-runs > docs/results/pilot-table.md
fi
echo "collected $(find "$dest" -name eval.json | wc -l) runs"
