#!/usr/bin/env bash
# Page state training with 1 worker, 2 shards in turn (no helper) and 2 workers, alternating,
# beside native single-thread runs of the same settings.
cd /work/main
B=/work/target-rel/release/siams
kill -STOP $(pgrep -f "siams-fresh|sweep-bin/siams")
for i in 1 2 3; do
  rm -rf /tmp/pst; $B train --quiet --threads 1 --config docs/results/bench/page-workers-2026-12-21/st.json --steps 24576 --out /tmp/pst >/dev/null 2>&1
  python3 -c "
import json;r=[json.loads(l) for l in open('/tmp/pst/metrics.jsonl')][1:]
s=sorted(x['sps'] for x in r)
print(json.dumps({'bench':'native_train','obs':'state','threads':1,'median_sps':round(s[len(s)//2]),'sps':[round(x['sps']) for x in r],'update':[round(x['update_seconds'],3) for x in r]}))"
  for cfg in "1 15" "2 0" "2 15"; do
    set -- $cfg
    SIAMS_URL=http://127.0.0.1:8111/ node tests/browser/bench-page.mjs --obs state --updates 12 --workers $1 --max-helpers $2
  done
done
kill -CONT $(pgrep -f "siams-fresh|sweep-bin/siams")
