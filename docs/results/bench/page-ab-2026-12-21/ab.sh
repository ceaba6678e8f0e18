#!/usr/bin/env bash
# Page A (lanes) against page B (gemm in wasm) and native, alternating, sweep paused.
# Servers: A on 8094, B on 8095.  Usage: ab.sh OUTDIR
# /work/siams-linear: the release binary of the same tree (7abe773 + a902e48); /work/pb/: pix.json, st.json (here).
set -u
out=$1; mkdir -p $out
for p in $(pgrep -f "siams (sweep|train) .*runs/"); do kill -STOP $p; done
cd /work/main
page() { # port label obs
  if [ $3 = pixels ]; then a="--obs pixels --envs 4 --steps 64 --minibatch 64 --epochs 4 --updates 6"; else a="--obs state --updates 8"; fi
  SIAMS_URL=http://127.0.0.1:$1/ timeout 600 node tests/browser/bench-page.mjs $a | python3 -c "import json,sys; d=json.load(sys.stdin); d['build']='$2'; print(json.dumps(d))" >> $out/page.jsonl
}
native() { # obs config steps
  rm -rf /work/pb/run-$1; /work/siams-linear train --config /work/pb/$2 --threads 1 --steps $3 --out /work/pb/run-$1 --quiet
  python3 -c "import json; print(json.dumps({'target':'native','obs':'$1','updates':[{k:m[k] for k in ('sps','rollout_seconds','update_seconds')} for m in map(json.loads, open('/work/pb/run-$1/metrics.jsonl'))]}))" >> $out/native.jsonl
}
native pixels pix.json 1536
page 8094 lanes pixels
page 8095 gemm pixels
page 8094 lanes pixels
page 8095 gemm pixels
native pixels pix.json 1536
page 8094 lanes state
page 8095 gemm state
native state st.json 16384
page 8094 lanes state
page 8095 gemm state
for p in $(pgrep -f "siams (sweep|train) .*runs/"); do kill -CONT $p; done
