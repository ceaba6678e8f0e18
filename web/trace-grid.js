// The world view's trace grid: a timing diagram of the episode (the world state's `trace`,
// from crates/web/src/trace.rs). One row per subformula of the task — its propositions first,
// the task last — one column per step, each cell whether the row holds from that step on:
// true (green), false (red) or pending (light grey). The latest steps are shown. Its colours
// are the page's (colours.js).

import { cssColour } from './colours.js';

/** Layout sizes (px). */
const LABEL_W = 230;
const CELL_W = 9;
const ROW_H = 16;
const HEADER_H = 16;

/** The cells' colours: the page's CSS custom properties, which its legend uses too. */
function colours() {
  return { T: cssColour('--trace-true'), F: cssColour('--trace-false'), '.': cssColour('--trace-pending') };
}

/** Longest row label drawn in full. */
const MAX_LABEL = 30;

/** Draws `trace` into `canvas` (resizing it to fit). */
export function drawTrace(canvas, trace) {
  const columns = Math.max(...trace.cells.map((c) => c.length), 1);
  canvas.width = LABEL_W + columns * CELL_W + 4;
  canvas.height = HEADER_H + trace.rows.length * ROW_H + 4;
  const g = canvas.getContext('2d');
  const palette = colours();
  g.fillStyle = cssColour('--card');
  g.fillRect(0, 0, canvas.width, canvas.height);
  g.font = '11px ui-monospace, SFMono-Regular, Menlo, monospace';
  g.textBaseline = 'middle';
  // Step numbers every 10 steps.
  g.fillStyle = cssColour('--trace-step');
  for (let i = 0; i < columns; i += 1) {
    const step = trace.first_step + i + 1;
    if (step % 10 === 0) g.fillText(String(step), LABEL_W + i * CELL_W, HEADER_H / 2);
  }
  trace.rows.forEach((label, r) => {
    const y = HEADER_H + r * ROW_H;
    g.fillStyle = cssColour('--trace-label');
    const text = label.length > MAX_LABEL ? `${label.slice(0, MAX_LABEL - 1)}…` : label;
    g.fillText(text, 4, y + ROW_H / 2);
    [...trace.cells[r]].forEach((c, i) => {
      g.fillStyle = palette[c] ?? palette['.'];
      g.fillRect(LABEL_W + i * CELL_W, y + 2, CELL_W - 1, ROW_H - 4);
    });
  });
}
