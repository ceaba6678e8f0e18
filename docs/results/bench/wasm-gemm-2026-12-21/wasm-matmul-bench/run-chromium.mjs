// The products in wasm in a dedicated worker of headless Chromium, where the page trains, one
// JSON line each. Uses the browser tests' Playwright and launch flags (install them first:
// `npm ci` in tests/browser).
// Usage: node run-chromium.mjs target/wasm32-unknown-unknown/release/wasm_matmul_bench.wasm
import { readFileSync } from 'node:fs';

import { launch } from '../../../../../tests/browser/harness.mjs';

const ORIGIN = 'http://wasm-matmul-bench.invalid';
const files = {
  '/index.html': ['text/html', '<!doctype html><title>wasm-matmul-bench</title>'],
  '/products.mjs': ['text/javascript', readFileSync(new URL('./products.mjs', import.meta.url))],
  '/worker.mjs': ['text/javascript', `
    import { measure, peak } from './products.mjs';
    onmessage = async (event) => {
      const { instance } = await WebAssembly.instantiate(event.data, {});
      postMessage([...measure(instance.exports, 'chromium-worker'), peak(instance.exports, 'chromium-worker')]);
    };`],
  '/bench.wasm': ['application/wasm', readFileSync(process.argv[2])],
};

const browser = await launch();
try {
  const page = await browser.newPage();
  await page.route(`${ORIGIN}/**`, (route) => {
    const [type, body] = files[new URL(route.request().url()).pathname] ?? [];
    return body ? route.fulfill({ contentType: type, body }) : route.fulfill({ status: 404 });
  });
  await page.goto(`${ORIGIN}/index.html`);
  const records = await page.evaluate(async () => {
    const bytes = await (await fetch('/bench.wasm')).arrayBuffer();
    const worker = new Worker('/worker.mjs', { type: 'module' });
    return new Promise((resolve, reject) => {
      worker.onmessage = (event) => resolve(event.data);
      worker.onerror = (event) => reject(new Error(event.message));
      worker.postMessage(bytes);
    });
  });
  for (const record of records) console.log(JSON.stringify(record));
} finally {
  await browser.close();
}
