// The value overlay of the world map: what the view's policy makes of each place for the task
// and specs now — the critic's value over a grid of the floor, the best of the headings at
// each cell, with the most likely action there as an arrow (`WorldView.value_map`, the same
// computation and colours as `siams value-map`). It is recomputed when the task, a spec, the
// policy or the arm's height changes, at most every `THROTTLE_MS` while a disc is dragged.

import { cssColour } from './colours.js';
import { areasKey } from './world-map.js';

/** Cells along each side: the CLI's default for `state` policies, fewer for pixels (each
 * cell renders a frame per heading). */
const CELLS = { state: 20, pixels: 10 };

/** The least time between two computations (ms). */
const THROTTLE_MS = 120;

/** What the map depends on: the task now, every spec, the arm's height, the policy. */
function inputs(state, policy) {
  const height = state.env === 'arm' ? Math.round(state.agent[2] * 100) : 0;
  return JSON.stringify([state.scenario, state.formula, areasKey(state), height, policy.serial]);
}

/** The overlay: `update` after every state, `draw` on the map. */
export class ValueOverlay {
  /** `compute(cells)` returns the wasm's value map result; `redraw()` draws the map again. */
  constructor({ compute, redraw, note }) {
    this.compute = compute;
    this.redraw = redraw;
    this.note = note;
    this.enabled = false;
    /** The last map (`{cells, colours, lowest, highest, headings, grid, …}`), or null. */
    this.map = null;
    this.key = null;
    this.timer = 0;
    this.last = 0;
    /** The last state and policy `update` was given: what the next computation reads. */
    this.latest = { state: null, policy: null };
  }

  /** Turns the overlay on or off. */
  setEnabled(on, state, policy) {
    this.enabled = on;
    this.key = null;
    if (!on) {
      this.map = null;
      this.note('');
      clearTimeout(this.timer);
      this.timer = 0;
    }
    this.update(state, policy);
  }

  /**
   * Schedules a computation when what the map depends on changed. The computation reads the
   * world as it is when it runs, so it is keyed by the latest state then (a drag's last
   * position included).
   */
  update(state, policy) {
    this.latest = { state, policy };
    if (!this.enabled) return;
    if (!policy) {
      this.map = null;
      this.key = null;
      this.note('The value map needs a policy: load the shipped agent or train one.');
      return;
    }
    if (this.timer || inputs(state, policy) === this.key) return;
    const wait = Math.max(0, this.last + THROTTLE_MS - performance.now());
    this.timer = setTimeout(() => {
      this.timer = 0;
      const { state: now, policy: latest } = this.latest;
      if (!this.enabled || !latest) {
        this.update(now, latest);
        return;
      }
      this.key = inputs(now, latest);
      this.last = performance.now();
      const result = this.compute(CELLS[latest.obs] ?? CELLS.state);
      if (!result?.ok) {
        this.map = null;
        this.note(result ? `No value map: ${result.error.message}` : '');
      } else {
        this.map = result;
        const { lowest, highest, headings, grid } = result;
        const over = headings > 1 ? `, the best of ${headings} headings` : ' at the end effector\'s height';
        this.note(`Value map of ${result.formula}: ${grid.columns}×${grid.rows} places${over}; `
          + `dark ${fmt(lowest)} to bright ${fmt(highest)}; arrows: the most likely action.`);
      }
      this.redraw();
    }, wait);
  }

  /** Draws the cells and arrows on `g` with `toCanvas(x, y)` and the map's scale (px per m). */
  draw(g, toCanvas, scale) {
    const map = this.map;
    if (!this.enabled || !map) return;
    const [dx, dy] = [(map.max[0] - map.min[0]) / map.grid.columns, (map.max[1] - map.min[1]) / map.grid.rows];
    const [w, h] = [dx * scale, dy * scale];
    g.save();
    g.globalAlpha = 0.7;
    map.cells.forEach((cell, i) => {
      const colour = map.colours[i];
      if (!colour) return;
      const [cx, cy] = toCanvas(cell.x, cell.y);
      g.fillStyle = colour;
      g.fillRect(cx - w / 2, cy - h / 2, w + 0.5, h + 0.5);
    });
    g.globalAlpha = 0.9;
    g.strokeStyle = cssColour('--map-value-arrow');
    g.lineWidth = 1;
    const reach = 0.8 * Math.min(w, h);
    for (const cell of map.cells) {
      if (!cell.arrow || cell.value === null) continue;
      const [ax, ay] = cell.arrow;
      const length = Math.hypot(ax, ay);
      if (length < 1e-6) continue;
      const [ux, uy] = [ax / length, -ay / length]; // canvas y points down
      const half = 0.5 * reach * Math.min(length, 1);
      const [cx, cy] = toCanvas(cell.x, cell.y);
      const tip = [cx + half * ux, cy + half * uy];
      const angle = Math.atan2(uy, ux);
      g.beginPath();
      g.moveTo(cx - half * ux, cy - half * uy);
      g.lineTo(...tip);
      for (const turn of [0.5, -0.5]) {
        g.moveTo(...tip);
        g.lineTo(tip[0] - 0.25 * reach * Math.cos(angle + turn), tip[1] - 0.25 * reach * Math.sin(angle + turn));
      }
      g.stroke();
    }
    g.restore();
  }
}

function fmt(x) {
  return x === null || x === undefined ? '–' : x.toFixed(2);
}
