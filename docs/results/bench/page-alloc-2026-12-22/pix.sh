#!/usr/bin/env bash
# Page pixel training with 1 and 2 CPU workers (the page of 7f8fd26), alternating with native
# single-thread runs (release build of 773823e).
cd /work/main
B=/work/target-rel/release/siams
for i in 1 2 3; do
  rm -rf /tmp/px; $B train --quiet --threads 1 --config docs/results/bench/page-workers-2026-12-21/pix.json --steps 2048 --out /tmp/px >/dev/null 2>&1
  python3 -c "
import json;r=[json.loads(l) for l in open('/tmp/px/metrics.jsonl')][1:]
s=sorted(x['sps'] for x in r)
print(json.dumps({'bench':'native_train','obs':'pixels','threads':1,'median_sps':round(s[len(s)//2]),'sps':[round(x['sps']) for x in r]}))"
  for w in 1 2; do
    SIAMS_URL=http://127.0.0.1:8111/ node tests/browser/bench-page.mjs --obs pixels --envs 4 --steps 64 --minibatch 64 --epochs 4 --updates 8 --workers $w
  done
done
