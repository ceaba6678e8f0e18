// The paper's Fig. 6 in the page: the world view's policy (`siams-agent` events) rolls out
// episodes of its own scenario, an episode per task so the page stays responsive; the wasm
// `Embedding` (crates/web/src/embedding.rs, the same rollouts as `siams embed`) projects their
// embeddings to 3-D by PCA and colours each point by its next symbol and by its spec. This
// module draws the points in a canvas you can rotate and reads out the one under the pointer.

import { readNumber } from './fields.js';
import { guard } from './guard.js';

const $ = (id) => document.getElementById(id);

/** The view a figure opens at, in radians (the CLI figure's yaw and pitch). */
const START_VIEW = { yaw: 0.75, pitch: 0.45 };

/** Radians of rotation per CSS pixel dragged, and per arrow key press. */
const DRAG_RATE = 0.01;
const KEY_STEP = 0.1;

/** A point's radius in CSS pixels, and how near the pointer must be to read it out. */
const POINT_RADIUS = 2.5;
const HOVER_RADIUS = 6;

/** The colour of a point with no spec colour (a reach symbol has no θ or d). */
const NO_SPEC = '#c4c8d0';

/**
 * Starts the card. `api` is the wasm exports. The world view announces the policy that drives
 * its agent with a `siams-agent` event on `window` (detail: `{bytes, label}`, or null).
 */
export function startEmbedding(api) {
  const canvas = $('embed-canvas');
  const run = $('embed-run');
  let agent = null; // {bytes, label} of the world view's policy
  let figure = null; // the last figure, and the policy it shows ({bytes, label})
  let figureOf = null;
  let collecting = null; // {embedding, timer} while collecting
  let view = { ...START_VIEW };
  let hover = -1; // the index of the point under the pointer, or -1
  let drawn = []; // [index, x, y] of each point drawn, back to front (CSS pixels)
  let reach = 1; // the figure's farthest point from the origin (every view fits it)

  function status(text) {
    $('embed-status').textContent = text;
  }

  function renderButtons() {
    run.textContent = collecting ? 'Stop' : 'Collect';
    run.disabled = !collecting && !agent;
  }

  function describe() {
    if (collecting) return;
    if (!figure) {
      status(agent
        ? `Collect episodes of ${agent.label} to see its embeddings.`
        : 'No policy drives the world view\'s agent yet: its shipped agent loads, or train one below.');
      return;
    }
    const [a, b, c] = figure.explained_variance_ratio.map((r) => `${(100 * r).toFixed(1)} %`);
    let stale = '';
    if (!agent) stale = ` Made with ${figureOf.label}; the world view has no policy now.`;
    else if (agent.bytes !== figureOf.bytes) stale = ` Made with ${figureOf.label}: the world view's policy has changed since.`;
    status(`${figure.points.length.toLocaleString('en')} steps of ${figure.episodes} episodes, `
      + `${figure.embedding_dim}-dimensional embeddings; the three components explain ${a}, ${b} and ${c} of their variance.${stale}`);
  }

  // ---- collecting ----------------------------------------------------------------------

  function start() {
    const fields = [
      readNumber($('embed-episodes'), { whole: true, min: 1 }),
      readNumber($('embed-seed'), { whole: true, min: 0 }),
    ];
    const bad = fields.find((f) => !f.ok);
    if (bad) {
      status(bad.message);
      return;
    }
    const [episodes, seed] = fields.map((f) => f.value);
    if (seed > 0xffffffff) {
      status(`Seed: ${seed} is above ${0xffffffff}`);
      return;
    }
    let embedding;
    try {
      embedding = new api.Embedding(agent.bytes, seed, episodes);
    } catch (err) {
      status(`Could not collect: ${err.message ?? err}`);
      return;
    }
    collecting = { embedding, of: agent, timer: setTimeout(() => guard(next), 0) };
    status(`Episode 0 of ${episodes}…`);
    renderButtons();
  }

  function next() {
    const { embedding } = collecting;
    const progress = embedding.step();
    if (!progress.ok) {
      finish(`Stopped: ${progress.error.message}`);
      return;
    }
    if (embedding.is_done()) {
      finish();
      return;
    }
    status(`Episode ${progress.episodes} of ${progress.of}: ${progress.points.toLocaleString('en')} steps with a next symbol…`);
    collecting.timer = setTimeout(() => guard(next), 0);
  }

  /** Ends the collection and draws what it gathered (also when stopped early). */
  function finish(message = null) {
    const { embedding, of, timer } = collecting;
    clearTimeout(timer);
    collecting = null;
    const result = embedding.figure();
    embedding.free();
    renderButtons();
    if (!result.ok) {
      status(message ?? `No figure: ${result.error.message}`);
      return;
    }
    figure = result;
    figureOf = of;
    // A loop, not Math.max(...points): a spread of 10^5 arguments overflows the stack.
    reach = 1e-6;
    for (const p of figure.points) reach = Math.max(reach, Math.hypot(...p.xyz));
    view = { ...START_VIEW };
    hover = -1;
    renderLegend();
    draw();
    describe();
    if (message) status(message);
  }

  // ---- drawing -------------------------------------------------------------------------

  const colourBy = () => $('embed-colour').value;

  /** Rotates a point by the view (yaw about the vertical axis, then pitch): [x, y, depth]. */
  function rotate([x, y, z]) {
    const [cy, sy, cp, sp] = [Math.cos(view.yaw), Math.sin(view.yaw), Math.cos(view.pitch), Math.sin(view.pitch)];
    const x1 = cy * x + sy * z;
    const z1 = -sy * x + cy * z;
    return [x1, cp * y - sp * z1, sp * y + cp * z1];
  }

  /** The canvas transform: the same scale on every axis, the farthest point inside. */
  function layout() {
    const ratio = window.devicePixelRatio || 1;
    const width = canvas.clientWidth || canvas.width;
    const height = Math.round(width * 0.75);
    if (canvas.width !== Math.round(width * ratio)) {
      canvas.width = Math.round(width * ratio);
      canvas.height = Math.round(height * ratio);
    }
    const scale = (0.45 * Math.min(width, height)) / reach;
    return { ratio, width, height, scale };
  }

  function draw() {
    const g = canvas.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, canvas.width, canvas.height);
    if (!figure) {
      g.fillStyle = '#5a6272';
      g.font = '14px system-ui, sans-serif';
      g.textAlign = 'center';
      g.fillText('Collect episodes to draw the figure here.', canvas.width / 2, canvas.height / 2);
      g.textAlign = 'start';
      return;
    }
    const { ratio, width, height, scale } = layout();
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    const toCanvas = ([x, y]) => [width / 2 + x * scale, height / 2 - y * scale];
    // The axes of the three components, from the mean (the origin of the projection).
    g.lineWidth = 1;
    g.font = '12px system-ui, sans-serif';
    for (let axis = 0; axis < 3; axis += 1) {
      const end = [0, 0, 0];
      end[axis] = reach;
      const [ex, ey] = toCanvas(rotate(end));
      const [ox, oy] = toCanvas([0, 0]);
      g.strokeStyle = '#9aa1ad';
      g.beginPath();
      g.moveTo(ox, oy);
      g.lineTo(ex, ey);
      g.stroke();
      g.fillStyle = '#5a6272';
      g.fillText(`PC${axis + 1}`, ex + 3, ey - 3);
    }
    const byDepth = figure.points
      .map((p, i) => ({ i, at: rotate(p.xyz) }))
      .sort((a, b) => a.at[2] - b.at[2]);
    const bySpec = colourBy() === 'spec';
    for (const { i, at } of byDepth) {
      const p = figure.points[i];
      const [cx, cy] = toCanvas(at);
      g.fillStyle = bySpec ? p.spec_colour ?? NO_SPEC : p.symbol_colour;
      g.beginPath();
      g.arc(cx, cy, i === hover ? POINT_RADIUS * 2 : POINT_RADIUS, 0, 2 * Math.PI);
      g.fill();
      if (i === hover) {
        g.strokeStyle = '#1d2330';
        g.stroke();
      }
    }
    drawn = byDepth.map(({ i, at }) => [i, ...toCanvas(at)]);
  }

  function renderLegend() {
    const list = $('embed-legend');
    list.replaceChildren();
    if (!figure) return;
    if (colourBy() === 'spec') {
      const item = document.createElement('li');
      item.innerHTML = '<span class="swatch spec-ramp"></span> a letter\'s or cone\'s spec: θ as hue '
        + '(red at its lowest, violet at its highest), d as brightness (dark near, bright far); '
        + `<span class="swatch" style="background:${NO_SPEC}"></span> a box to reach (no θ or d)`;
      list.append(item);
      return;
    }
    for (const entry of figure.legend) {
      const item = document.createElement('li');
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = entry.colour;
      item.append(swatch, ` next ${entry.symbol} (${entry.points.toLocaleString('en')})`);
      list.append(item);
    }
  }

  function readOut(event) {
    if (!figure) return;
    const box = canvas.getBoundingClientRect();
    const [x, y] = [event.clientX - box.left, event.clientY - box.top];
    let best = -1;
    let bestDistance = HOVER_RADIUS;
    // Front to back: the nearest of the points drawn on top.
    for (let k = drawn.length - 1; k >= 0; k -= 1) {
      const [i, cx, cy] = drawn[k];
      const distance = Math.hypot(cx - x, cy - y);
      if (distance < bestDistance) [best, bestDistance] = [i, distance];
    }
    if (best !== hover) {
      hover = best;
      $('embed-readout').textContent = best < 0 ? '' : figure.points[best].label;
      draw();
    }
  }

  // ---- input ---------------------------------------------------------------------------

  let dragging = null; // the pointer position a rotation started from
  canvas.addEventListener('pointerdown', (event) => guard(() => {
    if (!figure) return;
    dragging = { x: event.clientX, y: event.clientY };
    canvas.setPointerCapture(event.pointerId);
  }));
  canvas.addEventListener('pointermove', (event) => guard(() => {
    if (!dragging) {
      readOut(event);
      return;
    }
    rotateBy((event.clientX - dragging.x) * DRAG_RATE, (event.clientY - dragging.y) * DRAG_RATE);
    dragging = { x: event.clientX, y: event.clientY };
  }));
  const endDrag = () => {
    dragging = null;
  };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('keydown', (event) => guard(() => {
    const turns = { ArrowLeft: [-KEY_STEP, 0], ArrowRight: [KEY_STEP, 0], ArrowUp: [0, -KEY_STEP], ArrowDown: [0, KEY_STEP] };
    if (!figure || !turns[event.key]) return;
    event.preventDefault();
    rotateBy(...turns[event.key]);
  }));

  /** Turns the view; the pitch stays within a quarter turn either way. */
  function rotateBy(yaw, pitch) {
    view = {
      yaw: view.yaw + yaw,
      pitch: Math.max(-Math.PI / 2, Math.min(Math.PI / 2, view.pitch + pitch)),
    };
    draw();
  }

  $('embed-colour').addEventListener('change', () => guard(() => {
    renderLegend();
    draw();
  }));
  run.addEventListener('click', () => guard(() => (collecting ? finish('Stopped early: the figure shows the episodes collected.') : start())));
  addEventListener('siams-agent', (event) => guard(() => {
    agent = event.detail;
    renderButtons();
    describe();
  }));
  addEventListener('resize', () => guard(draw));

  // For the browser tests and the curious.
  window.siamsEmbedding = {
    figure: () => figure,
    collecting: () => collecting !== null,
    view: () => ({ ...view }),
    /** Where point `i` of the figure is drawn, in CSS pixels from the canvas's corner. */
    screenPoint: (i) => {
      const at = drawn.find(([j]) => j === i);
      return at ? { x: at[1], y: at[2] } : null;
    },
  };
  renderButtons();
  describe();
  draw();
}
