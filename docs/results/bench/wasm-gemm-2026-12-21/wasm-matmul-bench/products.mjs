// The timing loop shared by run.mjs (Node) and run-chromium.mjs (Chromium's worker): for each
// of the CNN's nine per-sample products, gemm's kernel and the 4×8 lanes kernel, three calls
// after three warm-up calls (so V8 has tiered the function up to its optimising compiler),
// each call repeating the product for about 4e8 FLOP, so that making the operands (inside
// the call, about a nanosecond per value) stays below 1 % of the time: with 2e7 FLOP per call
// it had been about half of it and hid most of the kernels' difference.

/** The CNN's layers: (K, P) = (patch values, output pixels); 32 channels. */
const LAYERS = [[75, 1064], [800, 204], [512, 35]];

/**
 * Times every product; returns one record per product and kernel.
 *
 * @param {{ products: Function }} exports the module's exports.
 * @param {string} target where it runs, for the records.
 * @returns {object[]} `{ target, kernel, views, m, k, n, gflops }` records.
 */
export function measure(exports, target) {
  const records = [];
  for (const [k, p] of LAYERS) {
    // Forward W · col, weight gradient g · colᵀ (b transposed), input gradient Wᵀ · g.
    for (const [views, m, kk, n] of [[0, 32, k, p], [1, 32, p, k], [2, k, 32, p]]) {
      for (const [kernel, name] of [[0, 'gemm'], [1, 'lanes4x8']]) {
        const flops = 2 * m * kk * n;
        const reps = Math.max(1, Math.floor(4e8 / flops));
        for (let i = 0; i < 3; i++) exports.products(kernel, views, m, kk, n, reps);
        const calls = 3;
        const start = performance.now();
        for (let i = 0; i < calls; i++) exports.products(kernel, views, m, kk, n, reps);
        const seconds = (performance.now() - start) / 1000;
        const gflops = (flops * reps * calls) / seconds / 1e9;
        records.push({ target, kernel: name, views, m, k: kk, n, gflops: +gflops.toFixed(2) });
      }
    }
  }
  return records;
}

/**
 * The 4-wide multiply-then-add limit (12 independent chains), in GFLOP/s.
 *
 * @param {{ peak: Function }} exports the module's exports.
 * @param {string} target where it runs.
 * @returns {object} `{ target, kernel: 'peak_mul_add_4x12', gflops }`.
 */
export function peak(exports, target) {
  const rounds = 1_000_000;
  for (let i = 0; i < 50; i++) exports.peak(rounds, 1);
  const calls = 200;
  const start = performance.now();
  for (let i = 0; i < calls; i++) exports.peak(rounds, 1);
  const seconds = (performance.now() - start) / 1000;
  return { target, kernel: 'peak_mul_add_4x12', gflops: +((calls * rounds * 12 * 8) / seconds / 1e9).toFixed(2) };
}
