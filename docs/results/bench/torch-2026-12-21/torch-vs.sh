#!/usr/bin/env bash
# siams bench train against PyTorch's PPO update, rounds back to back, sweep paused. Usage: torch-vs.sh OUT ROUNDS
set -u
out=$1; mkdir -p $out
stop() { for p in $(pgrep -f "siams (sweep|train) .*runs/"); do kill -$1 $p; done; }
stop STOP
for r in $(seq 1 $2); do
  /work/siams-main bench train --json > $out/train-r$r.jsonl
  (cd /work/shared/anchors/pytorch && for t in 1 2; do /tmp/siams-torch-venv/bin/python bench_ppo_update.py --threads $t --cnn miniworld --out $out/torch-$t-r$r.jsonl > /dev/null 2>&1; done)
done
stop CONT
