// The products in wasm under Node's V8, one JSON line each, then the 4-wide multiply-add limit.
// Usage: node run.mjs target/wasm32-unknown-unknown/release/wasm_matmul_bench.wasm
import { readFileSync } from 'node:fs';

import { measure, peak } from './products.mjs';

const { instance } = await WebAssembly.instantiate(readFileSync(process.argv[2]), {});
for (const record of measure(instance.exports, 'node')) console.log(JSON.stringify(record));
console.log(JSON.stringify(peak(instance.exports, 'node')));
