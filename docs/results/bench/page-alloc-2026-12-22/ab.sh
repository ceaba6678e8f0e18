#!/usr/bin/env bash
# Page state (and pixel) training: baseline page (A), talc allocator (B), talc + burn's
# generic crates at opt-level 3 (C), alternating with native single-thread runs.
cd /work/main
B=/work/target-rel/release/siams
OBS=${OBS:-state}
ROUNDS=${ROUNDS:-3}
CFG=docs/results/bench/page-workers-2026-12-21/st.json
STEPS=24576
UPD=12
if [ "$OBS" = pixels ]; then CFG=docs/results/bench/page-workers-2026-12-21/pix.json; STEPS=2048; UPD=8; EXTRA="--envs 4 --steps 64 --minibatch 64 --epochs 4 --workers ${WORKERS:-1}"; fi
for i in $(seq $ROUNDS); do
  rm -rf /tmp/pst; $B train --quiet --threads 1 --config $CFG --steps $STEPS --out /tmp/pst >/dev/null 2>&1
  python3 -c "
import json;r=[json.loads(l) for l in open('/tmp/pst/metrics.jsonl')][1:]
s=sorted(x['sps'] for x in r)
print(json.dumps({'bench':'native_train','obs':'$OBS','threads':1,'median_sps':round(s[len(s)//2]),'sps':[round(x['sps']) for x in r]}))"
  for v in A:8111 B:8112 C:8113; do
    name=${v%%:*}; port=${v##*:}
    echo -n "$name "
    SIAMS_URL=http://127.0.0.1:$port/ node tests/browser/bench-page.mjs --obs $OBS --updates $UPD ${EXTRA}
  done
done
