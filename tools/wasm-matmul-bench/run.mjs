// The products in wasm (V8), one JSON line each, then the 4-wide multiply-add limit.
// Usage: node --no-liftoff run.mjs target/wasm32-unknown-unknown/release/wasm_matmul_bench.wasm
import { readFileSync } from 'node:fs';

const { instance } = await WebAssembly.instantiate(readFileSync(process.argv[2]), {});
const { products, peak } = instance.exports;
const layers = [[75, 1064], [800, 204], [512, 35]];
for (const [k, p] of layers) {
  for (const [m, kk, n] of [[32, k, p], [32, p, k], [k, 32, p]]) {
    for (const [kernel, name] of [[0, 'gemm'], [1, 'lanes4x8']]) {
      const reps = Math.max(1, Math.floor(2e9 / (2 * m * kk * n)));
      products(kernel, m, kk, n, 1);
      const start = performance.now();
      products(kernel, m, kk, n, reps);
      const seconds = (performance.now() - start) / 1000;
      const gflops = (2 * m * kk * n * reps) / seconds / 1e9;
      console.log(JSON.stringify({ target: 'wasm', kernel: name, m, k: kk, n, gflops: +gflops.toFixed(2) }));
    }
  }
}
const rounds = 200_000_000;
peak(1000, 1);
const start = performance.now();
peak(rounds, 1);
const seconds = (performance.now() - start) / 1000;
console.log(JSON.stringify({ target: 'wasm', kernel: 'peak_mul_add_4x12', gflops: +((rounds * 12 * 8) / seconds / 1e9).toFixed(2) }));
