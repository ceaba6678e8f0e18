#!/usr/bin/env bash
# Page with the old panel JS (HEAD~1 of abe5f08, port 8096) against the new (8097) and native, state, alternating.
set -u
out=/work/jsab; cd /work/main
page() { SIAMS_URL=http://127.0.0.1:$1/ timeout 600 node tests/browser/bench-page.mjs --obs state --updates 8 | python3 -c "import json,sys; d=json.load(sys.stdin); d['build']='$2'; print(json.dumps(d))" >> $out/page.jsonl; }
native() { rm -rf /work/pb/run-state; /work/siams-main train --config /work/pb/st.json --threads 1 --steps 16384 --out /work/pb/run-state --quiet
  python3 -c "import json; print(json.dumps({'target':'native','updates':[{k:m[k] for k in ('sps','rollout_seconds','update_seconds')} for m in map(json.loads, open('/work/pb/run-state/metrics.jsonl'))]}))" >> $out/native.jsonl; }
native; page 8096 old; page 8097 new; native; page 8096 old; page 8097 new; native
