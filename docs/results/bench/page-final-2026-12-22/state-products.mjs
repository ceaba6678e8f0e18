// The state network's linear products timed alone in wasm (Node's V8): gemm's simd128 kernel
// against siams-kernels' 4×8 lanes block, GFLOP/s. Build the module as
// ../wasm-gemm-2026-12-21/README.md says, then: node state-products.mjs PATH/wasm_matmul_bench.wasm
import { readFileSync } from 'node:fs';
const { instance } = await WebAssembly.instantiate(readFileSync(process.argv[2]), {});
const ex = instance.exports;
// (label, views, m, k, n): linear layers of the state network at minibatch 256 and rollout 16
const SHAPES = [];
for (const [b, tag] of [[256, 'mb'], [16, 'roll']]) for (const [i, o] of [[96, 64], [64, 64], [24, 64], [64, 5], [64, 1]]) {
  SHAPES.push([`${tag} fwd ${i}->${o}`, 0, b, i, o]);
  if (tag === 'mb') { SHAPES.push([`${tag} dW ${i}->${o}`, 2, i, b, o]); SHAPES.push([`${tag} dx ${i}->${o}`, 1, b, o, i]); }
}
for (const round of [1, 2, 3]) for (const [label, views, m, k, n] of SHAPES) {
  const row = { round, label };
  for (const [kernel, name] of [[0, 'gemm'], [1, 'lanes']]) {
    const flops = 2 * m * k * n; const reps = Math.max(1, Math.floor(2e8 / flops));
    for (let i = 0; i < 3; i++) ex.products(kernel, views, m, k, n, reps);
    const t = performance.now(); for (let i = 0; i < 3; i++) ex.products(kernel, views, m, k, n, reps);
    row[name] = +((flops * reps * 3) / ((performance.now() - t) / 1000) / 1e9).toFixed(1);
  }
  row.ratio = +(row.lanes / row.gemm).toFixed(2);
  console.log(JSON.stringify(row));
}
