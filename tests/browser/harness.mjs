// Shared helpers for the Playwright tests of the siams page (`node --test tests/browser/`).
//
// `cargo xtask test` serves the release build in dist/ and sets SIAMS_URL to it; without it the
// tests expect `cargo xtask serve` on the default address. The browser is Debian's chromium
// (/usr/bin/chromium) driven by playwright-core: nothing is downloaded.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { inflateSync } from 'node:zlib';

import { chromium } from 'playwright-core';

/** The page under test: `SIAMS_URL`, or the address `cargo xtask serve` listens on. */
export const url = process.env.SIAMS_URL || 'http://127.0.0.1:8080/';

/** How long the page may take to load its wasm and set `window.siamsReady` (milliseconds). */
const READY_TIMEOUT_MS = 60_000;

/** Chromium flags for a headless, offline-friendly run (see DESIGN.md, toolchain facts). */
const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--enable-unsafe-swiftshader',
];

/**
 * Launches headless chromium.
 *
 * @param {{ webgpu?: boolean, extraArgs?: string[] }} [options] `webgpu: true` adds
 *   `--enable-unsafe-webgpu`, which gives `navigator.gpu.requestAdapter()` a SwiftShader
 *   adapter; without it the adapter is null (the page's CPU fallback path). `extraArgs` are
 *   further Chromium flags.
 * @returns {Promise<import('playwright-core').Browser>} close it with `browser.close()`.
 */
export async function launch({ webgpu = false, extraArgs = [] } = {}) {
  const args = [...CHROMIUM_ARGS, ...(webgpu ? ['--enable-unsafe-webgpu'] : []), ...extraArgs];
  return chromium.launch({ executablePath: '/usr/bin/chromium', headless: true, args });
}

/**
 * Opens a new page at `url` and waits until the page reports `window.siamsReady === true`.
 *
 * @param {import('playwright-core').Browser} browser from `launch()`.
 * @param {{ hash?: string, autoplay?: boolean, init?: () => void }} [options] `hash`: what
 *   follows the page's address (`#f=…`); `autoplay`: let the shipped agent start driving on
 *   arrival, as it does for a person (off by default, so a test's steps are its own:
 *   `window.siamsAutoplay = false`); `init`: a function run in the page before its own scripts
 *   (Playwright's `addInitScript`).
 * @returns {Promise<{ page: import('playwright-core').Page, errors: string[] }>} `errors` collects
 *   console messages of type 'error' and uncaught page errors, from before navigation on; a test
 *   usually ends with `assert.deepEqual(errors, [])`.
 */
export async function openPage(browser, { hash = '', autoplay = false, init } = {}) {
  const page = await browser.newPage();
  if (!autoplay) await page.addInitScript(() => { window.siamsAutoplay = false; });
  if (init) await page.addInitScript(init);
  const errors = [];
  page.on('console', (msg) => {
    if (msg.type() !== 'error') return;
    const where = msg.location()?.url;
    errors.push(`console.error: ${msg.text()}${where ? ` (${where})` : ''}`);
  });
  page.on('pageerror', (err) => {
    errors.push(`pageerror: ${err.stack || err.message || String(err)}`);
  });
  await page.goto(url + hash);
  try {
    await page.waitForFunction(() => window.siamsReady === true, null, {
      timeout: READY_TIMEOUT_MS,
    });
  } catch (err) {
    const detail = errors.length ? `; page errors so far:\n${errors.join('\n')}` : '';
    throw new Error(`page at ${url} did not set window.siamsReady within ${READY_TIMEOUT_MS} ms${detail}`, {
      cause: err,
    });
  }
  return { page, errors };
}

/**
 * Decodes a PNG (8-bit RGB or RGBA, not interlaced — what Chromium's screenshots are) into
 * `{width, height, channels, pixels}`, so tests can look at WebGL/WebGPU canvases, whose pixels
 * `getImageData` cannot read.
 *
 * @param {Buffer} png the file's bytes.
 */
export function decodePng(png) {
  const chunks = [];
  let width = 0;
  let height = 0;
  let channels = 0;
  for (let at = 8; at < png.length;) {
    const length = png.readUInt32BE(at);
    const type = png.toString('ascii', at + 4, at + 8);
    const data = png.subarray(at + 8, at + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      const [depth, colour, , , interlace] = data.subarray(8, 13);
      if (depth !== 8 || interlace !== 0 || (colour !== 2 && colour !== 6)) {
        throw new Error(`unsupported PNG: depth ${depth}, colour type ${colour}, interlace ${interlace}`);
      }
      channels = colour === 6 ? 4 : 3;
    } else if (type === 'IDAT') {
      chunks.push(data);
    }
    at += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(chunks));
  const stride = width * channels;
  const pixels = Buffer.alloc(height * stride);
  for (let y = 0; y < height; y += 1) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x += 1) {
      const a = x >= channels ? pixels[y * stride + x - channels] : 0;
      const b = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      const p = a + b - c;
      const paeth = Math.abs(p - a) <= Math.abs(p - b) && Math.abs(p - a) <= Math.abs(p - c)
        ? a
        : Math.abs(p - b) <= Math.abs(p - c) ? b : c;
      const predict = [0, a, b, (a + b) >> 1, paeth][filter];
      pixels[y * stride + x] = (line[x] + predict) & 0xff;
    }
  }
  return { width, height, channels, pixels };
}

/** How long a UI update may take to show (ms). */
export const SHOW_MS = 5_000;

/** Sets the playground's formula, which becomes the world's task. */
export async function setTask(page, text) {
  await page.getByTestId('formula-input').fill(text);
  await page.getByTestId('world-task').filter({ hasText: text }).waitFor({ timeout: SHOW_MS });
}

/** The page coordinates of the world's floor point (x, y) on the map canvas. */
export async function mapPoint(page, x, y) {
  await page.getByTestId('world-map').scrollIntoViewIfNeeded();
  const [cx, cy] = await page.evaluate(([wx, wy]) => window.siamsWorld.toCanvas(wx, wy), [x, y]);
  const map = page.getByTestId('world-map');
  const box = await map.boundingBox();
  const size = await map.evaluate((c) => [c.width, c.height]);
  return [box.x + (cx / size[0]) * box.width, box.y + (cy / size[1]) * box.height];
}

/** Drags the detectable area of `proposition` from its centre to the floor point `to`. */
export async function dragArea(page, proposition, to) {
  const area = await page.evaluate(
    (p) => window.siamsWorld.state().areas.find((a) => a.proposition === p),
    proposition,
  );
  const [fx, fy] = await mapPoint(page, area.centre[0], area.centre[1]);
  const [tx, ty] = await mapPoint(page, to[0], to[1]);
  await page.mouse.move(fx, fy);
  await page.mouse.down();
  await page.mouse.move((fx + tx) / 2, (fy + ty) / 2, { steps: 4 });
  await page.mouse.move(tx, ty, { steps: 4 });
  await page.mouse.up();
}

/** How many distinct colours a 2D canvas shows. */
export async function colours(page, testid) {
  return page.evaluate((id) => {
    const canvas = document.querySelector(`[data-testid="${id}"]`);
    const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    const seen = new Set();
    for (let i = 0; i < data.length; i += 4) seen.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    return seen.size;
  }, testid);
}

// ---- the training panel -------------------------------------------------------------------

/** How long the first updates may take (ms): SwiftShader WebGPU compiles every kernel. */
export const TRAIN_MS = 180_000;

/**
 * A run small enough for a headless browser: 4 × 32 steps an update, a test every 2, seed 1
 * (the seed these tests were written with; the form's default is the config's, 0).
 */
export const SMALL = {
  'train-seed': 1,
  'train-envs': 4,
  'train-steps': 32,
  'train-minibatch': 64,
  'train-epochs': 2,
  'train-test-every': 2,
  'train-test-episodes': 2,
};

/** Fills the training form's fields (`{testid: value}`). */
export async function fillForm(page, fields) {
  for (const [id, value] of Object.entries(fields)) await page.getByTestId(id).fill(String(value));
}

/** The training panel's state (`window.siamsTrain.state()`). */
export const trainState = (page) => page.evaluate(() => window.siamsTrain.state());

/** Waits until `predicate(window.siamsTrain.state())` holds. */
export async function waitTrain(page, predicate, arg, timeout = TRAIN_MS) {
  await page.waitForFunction(
    ([body, a]) => new Function('s', 'a', `return (${body})(s, a)`)(window.siamsTrain.state(), a),
    [predicate.toString(), arg],
    { timeout },
  );
}

/** Clicks Save and returns the downloaded checkpoint's path. */
export async function saveCheckpoint(page) {
  const [download] = await Promise.all([
    page.waitForEvent('download', { timeout: TRAIN_MS }),
    page.getByTestId('train-save').click(),
  ]);
  const path = await download.path();
  assert.equal(readFileSync(path).subarray(0, 8).toString('latin1'), 'SIAMSCKP');
  return path;
}

/** Loads the checkpoint file at `path` (or `{name, mimeType, buffer}`) through the Load button. */
export async function loadCheckpoint(page, file) {
  const [chooser] = await Promise.all([
    page.waitForEvent('filechooser'),
    page.getByTestId('train-load-button').click(),
  ]);
  await chooser.setFiles(file);
}

/** A digest of a 2D canvas's pixels (it changes when anything drawn changes). */
export function canvasDigest(page, testid) {
  return page.evaluate((id) => {
    const c = document.querySelector(`[data-testid="${id}"]`);
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let h = 0;
    for (let i = 0; i < d.length; i += 1) h = (h * 31 + d[i]) >>> 0;
    return h;
  }, testid);
}
