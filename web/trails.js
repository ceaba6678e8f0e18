// The agent's trails on the world map: its path in this episode, and the path before the last
// change of task, spec or episode as a faint trail beside it, so "the area moved, the agent goes
// somewhere else" shows both paths at once.

import { areasKey } from './world-map.js';

/** How many earlier paths stay on the map (the newest drawn strongest). */
const KEPT = 2;

/** What makes a path a different one: the episode's world, task and every spec. */
function signature(state) {
  return JSON.stringify([state.scenario, state.seed, state.task, areasKey(state)]);
}

/** The agent's paths, fed every world state the map draws. */
export class Trails {
  constructor() {
    /** The path since the last change: `[x, y]` floor points, one per step. */
    this.current = [];
    /** Earlier paths, oldest first (at most `KEPT`). */
    this.earlier = [];
    this.key = null;
    this.steps = -1;
  }

  /** Takes the world's state after a step, a reset or an edit. */
  observe(state) {
    const key = signature(state);
    const point = [state.agent[0], state.agent[1]];
    if (key !== this.key || state.steps < this.steps) {
      // A new episode, task or spec: the path so far becomes an earlier one.
      if (this.current.length > 1) this.earlier = [...this.earlier, this.current].slice(-KEPT);
      this.current = [point];
    } else if (state.steps > this.steps) {
      this.current.push(point);
    }
    this.key = key;
    this.steps = state.steps;
  }

  /** Forgets every path but the agent's place now. */
  clear() {
    this.earlier = [];
    this.current = this.current.slice(-1);
  }

  /** How many paths are drawn (each of at least two points). */
  count() {
    return this.earlier.length + (this.current.length > 1 ? 1 : 0);
  }

  /** Draws the paths on `g` with `toCanvas(x, y)`, in `colour`. */
  draw(g, toCanvas, colour) {
    g.save();
    g.lineJoin = 'round';
    g.lineCap = 'round';
    g.strokeStyle = colour;
    this.earlier.forEach((path, i) => {
      g.globalAlpha = 0.3 + (0.2 * (i + 1)) / KEPT;
      g.lineWidth = 2;
      g.setLineDash([6, 5]);
      line(g, toCanvas, path);
    });
    g.globalAlpha = 1;
    g.lineWidth = 3;
    g.setLineDash([]);
    line(g, toCanvas, this.current);
    g.restore();
  }
}

function line(g, toCanvas, path) {
  if (path.length < 2) return;
  g.beginPath();
  path.forEach(([x, y], i) => {
    const [cx, cy] = toCanvas(x, y);
    if (i) g.lineTo(cx, cy);
    else g.moveTo(cx, cy);
  });
  g.stroke();
}
