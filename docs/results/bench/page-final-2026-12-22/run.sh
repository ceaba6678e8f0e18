#!/usr/bin/env bash
# Issue 10's closing figures: native single-thread `siams train` against the page's CPU
# training (1 and 2 workers for pixels, 1 for state), alternating in the same minutes.
# Native: release build of 4689e7c; page: `trunk build --release` of 4689e7c.
cd /work/main
B=/work/target-rel/release/siams
D=docs/results/bench/page-workers-2026-12-21
native() { # obs config steps
  rm -rf /tmp/nat; $B train --quiet --threads 1 --config $2 --steps $3 --out /tmp/nat >/dev/null 2>&1
  python3 -c "
import json;r=[json.loads(l) for l in open('/tmp/nat/metrics.jsonl')][1:]
s=sorted(x['sps'] for x in r)
print(json.dumps({'bench':'native_train','obs':'$1','threads':1,'median_sps':round(s[len(s)//2]),'sps':[round(x['sps']) for x in r]}))"
}
page() { SIAMS_URL=http://127.0.0.1:8111/ node tests/browser/bench-page.mjs "$@"; }
# PIXELS_ONLY=1 leaves the state rows out (the second set of rounds, pixels-more.jsonl).
for i in 1 2 3; do
  native pixels $D/pix.json 2048
  for w in 1 2; do
    page --obs pixels --envs 4 --steps 64 --minibatch 64 --epochs 4 --updates 8 --workers $w
  done
  [ -n "$PIXELS_ONLY" ] && continue
  native state $D/st.json 24576
  page --obs state --updates 12
done
