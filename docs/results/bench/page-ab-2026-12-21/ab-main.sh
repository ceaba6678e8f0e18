#!/usr/bin/env bash
# main's page (8091) against main's native binary, sweep paused. Usage: ab-main.sh OUT
# /work/siams-main: the release binary of f6b364a; /work/pb/: pix.json, st.json (here).
set -u
out=$1; mkdir -p $out
stop() { for p in $(pgrep -f "siams (sweep|train) .*runs/"); do kill -$1 $p; done; }
stop STOP
cd /work/main
page() { if [ $1 = pixels ]; then a="--obs pixels --envs 4 --steps 64 --minibatch 64 --epochs 4 --updates 6"; else a="--obs state --updates 8"; fi
  SIAMS_URL=http://127.0.0.1:8091/ timeout 600 node tests/browser/bench-page.mjs $a >> $out/page-train.jsonl; }
native() { rm -rf /work/pb/run-$1; /work/siams-main train --config /work/pb/$2 --threads 1 --steps $3 --out /work/pb/run-$1 --quiet > /dev/null
  python3 -c "import json; print(json.dumps({'target':'native','obs':'$1','updates':[{k:m[k] for k in ('sps','rollout_seconds','update_seconds')} for m in map(json.loads, open('/work/pb/run-$1/metrics.jsonl'))]}))" >> $out/native-train.jsonl; }
native state st.json 16384; page state; native state st.json 16384; page state; native state st.json 16384
native pixels pix.json 1536; page pixels; native pixels pix.json 1536
/work/siams-main bench train --json --seconds 1 > $out/bench-train-main.jsonl
stop CONT
