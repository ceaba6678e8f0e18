#!/usr/bin/env bash
# Runs that take longer than a session (the pixel grids) outlive it here. runs/ is not kept
# between sessions (each starts on a fresh machine); docs/results/parked/ is committed.
#
#   bash docs/results/park.sh park SWEEP     copy runs/SWEEP's unfinished and finished run
#                                            folders, checkpoints included, to parked/SWEEP
#   bash docs/results/park.sh unpark SWEEP   copy parked/SWEEP back to runs/SWEEP, to resume it
#                                            with `siams sweep GRID --out runs/SWEEP`
#
# SWEEP is the sweep's folder under runs/ (`pilots/pixels-nav1`). park copies only what a run
# writes whole or appends to (configs, logs, metrics, evaluations, the latest checkpoint, which
# is renamed into place whole), never the lock or a temporary, so it may run beside the sweep:
# metrics lines newer than the checkpoint are dropped when the run resumes. unpark refuses to
# write over a runs/SWEEP that exists. Both run from the repository root.
set -euo pipefail
cd "$(dirname "$0")/../.."
verb="${1:-}"
sweep="${2:-}"
if [ -z "$sweep" ] || { [ "$verb" != park ] && [ "$verb" != unpark ]; }; then
  echo "usage: bash docs/results/park.sh park|unpark SWEEP" >&2
  exit 2
fi
case "$sweep" in
  /* | *..*) echo "park.sh: SWEEP is a folder under runs/, like pilots/pixels-nav1" >&2; exit 2 ;;
esac
live="runs/$sweep"
parked="docs/results/parked/$sweep"
files=(grid.toml config.json sweep-config.json sweep.jsonl train.log metrics.jsonl checkpoint.bin
  eval.json eval-holdout.json)
copy_run() { # FROM TO
  mkdir -p "$2"
  for f in "${files[@]}"; do
    if [ -f "$1/$f" ]; then cp -p "$1/$f" "$2/$f"; fi
  done
}
copy_sweep() { # FROM TO: the grid and every run folder
  mkdir -p "$2"
  if [ -f "$1/grid.toml" ]; then cp -p "$1/grid.toml" "$2/grid.toml"; fi
  for run in "$1"/*/; do
    run="${run%/}"
    copy_run "$run" "$2/$(basename "$run")"
  done
}
if [ "$verb" = park ]; then
  [ -d "$live" ] || { echo "park.sh: $live does not exist" >&2; exit 2; }
  copy_sweep "$live" "$parked"
  echo "parked $live in $parked"
else
  [ -d "$parked" ] || { echo "park.sh: $parked does not exist" >&2; exit 2; }
  if [ -e "$live" ]; then
    echo "park.sh: $live exists; move it away first (nothing was copied)" >&2
    exit 2
  fi
  copy_sweep "$parked" "$live"
  echo "unparked $parked into $live"
fi
