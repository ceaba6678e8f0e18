// The progression automaton as an SVG graph: one box per state (a formula progression
// reaches), one arrow per edge labelled with its guard, laid out by crates/web/src/automaton.rs
// in columns. The playground's current formula and the world's are highlighted as they move.

import { svgElement as el } from './svg.js';

/** Layout sizes (px). */
const COLUMN_W = 300;
const ROW_H = 110;
const BOX_W = 176;
const BOX_H = 34;
const MARGIN = 30;

/** Longest formula or guard text drawn in full; longer ones are cut, with the whole as a tooltip. */
const MAX_TEXT = 23;

/**
 * Where along an edge its guard is written (0 at the source, 1 at the target): the edges
 * leaving one state take these in turn, so their guards do not sit on top of each other.
 */
const LABEL_AT = [0.5, 0.3, 0.7];

const cut = (s) => (s.length > MAX_TEXT ? `${s.slice(0, MAX_TEXT - 1)}…` : s);

/** A guard's box, from its text (11 px monospace: at most 7 px a character) around (x, y). */
const GUARD_CHAR_W = 7;
const GUARD_H = 14;

/**
 * The offsets a guard tries, nearest first (a row of text up or down counts as much as 48 px
 * sideways), until its box meets no state and no other guard.
 */
const NUDGES = [-6, -5, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6]
  .flatMap((dy) => [-3, -2, -1, 0, 1, 2, 3].map((dx) => [dx * 48, dy * GUARD_H]))
  .sort((p, q) => Math.hypot(p[0] / 48, p[1] / GUARD_H) - Math.hypot(q[0] / 48, q[1] / GUARD_H));

function guardBox(x, y, text) {
  const w = text.length * GUARD_CHAR_W + 4;
  return { x0: x - w / 2, x1: x + w / 2, y0: y - GUARD_H + 3, y1: y + 3 };
}

/** How much of `a` and `b` overlaps (px²). */
const shared = (a, b) => Math.max(0, Math.min(a.x1, b.x1) - Math.max(a.x0, b.x0))
  * Math.max(0, Math.min(a.y1, b.y1) - Math.max(a.y0, b.y0));

/**
 * Moves each guard (in order) to the nearest of `NUDGES` where it overlaps no state box and
 * no guard placed before it (where every one overlaps, to the one that overlaps least);
 * returns the boxes of everything drawn.
 */
function placeGuards(guards, stateBoxes) {
  const taken = [...stateBoxes];
  for (const g of guards) {
    let best = null;
    for (const [dx, dy] of NUDGES) {
      const box = guardBox(g.x + dx, g.y + dy, g.text);
      const clash = taken.reduce((sum, t) => sum + shared(t, box), 0);
      if (best === null || clash < best.clash) best = { dx, dy, box, clash };
      if (clash === 0) break;
    }
    g.x += best.dx;
    g.y += best.dy;
    taken.push(best.box);
  }
  return taken;
}

/**
 * The path of an edge from the state box centred at `[x1, y1]` to the one at `[x2, y2]`, and
 * where its guard is written: a loop over the box's top edge when it goes back to the same
 * state (`loop`), else a curve with its guard at the `k`-th of `LABEL_AT` along it (`k`: how
 * many edges leaving the same state came before).
 *
 * @returns {{path: string, label: [number, number]}}
 */
function edgeShape([x1, y1], [x2, y2], loop, k) {
  if (loop) {
    // A loop over the box's top edge.
    const top = y1 - BOX_H / 2;
    const path = `M ${x1 - 18} ${top} C ${x1 - 30} ${top - 34}, ${x1 + 30} ${top - 34}, ${x1 + 18} ${top}`;
    return { path, label: [x1, top - 30] };
  }
  // From the box's right edge to the target's left edge (or the facing edges).
  const forward = x2 > x1;
  const sx = forward ? x1 + BOX_W / 2 : x1;
  const sy = forward ? y1 : y1 + (y2 > y1 ? BOX_H / 2 : -BOX_H / 2);
  const tx = forward ? x2 - BOX_W / 2 : x2;
  const ty = forward ? y2 : y2 + (y2 > y1 ? -BOX_H / 2 : BOX_H / 2);
  const bend = forward ? 0 : 40;
  const [cx, cy] = [(sx + tx) / 2 + bend, (sy + ty) / 2];
  const t = LABEL_AT[k % LABEL_AT.length];
  const at = (a, c, b) => (1 - t) * (1 - t) * a + 2 * (1 - t) * t * c + t * t * b;
  return { path: `M ${sx} ${sy} Q ${cx} ${cy} ${tx} ${ty}`, label: [at(sx, cx, tx), at(sy, cy, ty) - 4] };
}

/**
 * Draws `view` (a Playground's `automaton()`) into `container`, replacing what was there.
 *
 * @returns {{ highlight: (marks: {playground?: string | null, world?: string | null}) => void }}
 *   `highlight` marks the states whose formula is the playground's current one and the
 *   world's (by their text).
 */
export function drawAutomaton(container, view) {
  container.replaceChildren();
  if (!view || view.states.length === 0) return { highlight() {} };
  const width = MARGIN * 2 + (view.columns - 1) * COLUMN_W + BOX_W;
  const height = MARGIN * 2 + Math.max(view.rows - 1, 0) * ROW_H + BOX_H + 24;
  const svg = el('svg', { viewBox: `0 0 ${width} ${height}`, width, height, role: 'img', 'aria-label': 'Progression automaton' });
  const defs = el('defs');
  const marker = el('marker', { id: 'automaton-arrow', viewBox: '0 0 10 10', refX: 9, refY: 5, markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse' });
  marker.append(el('path', { d: 'M 0 0 L 10 5 L 0 10 z', class: 'arrow-head' }));
  defs.append(marker);
  svg.append(defs);

  // Each column's rows are centred vertically.
  const rowsIn = new Map();
  for (const s of view.states) rowsIn.set(s.column, (rowsIn.get(s.column) ?? 0) + 1);
  const centre = view.states.map((s) => {
    const offset = ((view.rows - rowsIn.get(s.column)) * ROW_H) / 2;
    return [MARGIN + s.column * COLUMN_W + BOX_W / 2, MARGIN + 20 + offset + s.row * ROW_H + BOX_H / 2];
  });

  const edges = el('g', { class: 'edges' });
  // The guards go over every edge (each with a white halo), under the boxes.
  const guards = el('g', { class: 'guards' });
  const leaving = new Map(); // state → how many of its edges have been drawn
  const placed = []; // the guards, {x, y, text, guard}, drawn once all are placed
  for (const e of view.edges) {
    const g = el('g', { class: 'edge', 'data-testid': 'automaton-edge' });
    const loop = e.from === e.to;
    // The k-th edge leaving a state (a loop aside) writes its guard at the k-th place along it.
    const k = leaving.get(e.from) ?? 0;
    if (!loop) leaving.set(e.from, k + 1);
    const { path, label } = edgeShape(centre[e.from], centre[e.to], loop, k);
    g.append(el('path', { d: path, class: 'edge-line', 'marker-end': 'url(#automaton-arrow)' }));
    placed.push({ x: label[0], y: label[1], text: cut(e.guard), guard: e.guard });
    edges.append(g);
  }
  const stateBoxes = centre.map(([cx, cy]) => ({ x0: cx - BOX_W / 2, x1: cx + BOX_W / 2, y0: cy - BOX_H / 2, y1: cy + BOX_H / 2 }));
  const drawn = placeGuards(placed, stateBoxes);
  for (const p of placed) {
    const text = el('text', { x: p.x, y: p.y, class: 'edge-guard', 'text-anchor': 'middle', 'data-testid': 'automaton-guard' }, p.text);
    text.append(el('title', {}, p.guard));
    guards.append(text);
  }
  svg.append(edges, guards);
  // A guard moved past the layout's edge widens the picture.
  const [minX, minY] = [Math.min(0, ...drawn.map((b) => b.x0)), Math.min(0, ...drawn.map((b) => b.y0))];
  const [maxX, maxY] = [Math.max(width, ...drawn.map((b) => b.x1)), Math.max(height, ...drawn.map((b) => b.y1))];
  svg.setAttribute('viewBox', `${minX} ${minY} ${maxX - minX} ${maxY - minY}`);
  svg.setAttribute('width', String(maxX - minX));
  svg.setAttribute('height', String(maxY - minY));

  const boxes = view.states.map((s, i) => {
    const [cx, cy] = centre[i];
    const g = el('g', {
      class: `state state-${s.status}${i === 0 ? ' state-start' : ''}`,
      'data-testid': 'automaton-state',
      'data-formula': s.formula,
    });
    g.append(el('rect', { x: cx - BOX_W / 2, y: cy - BOX_H / 2, width: BOX_W, height: BOX_H, rx: 8 }));
    if (s.status === 'true') {
      g.append(el('rect', { x: cx - BOX_W / 2 + 3, y: cy - BOX_H / 2 + 3, width: BOX_W - 6, height: BOX_H - 6, rx: 6, class: 'inner' }));
    }
    const text = el('text', { x: cx, y: cy + 4, 'text-anchor': 'middle' }, cut(s.formula));
    text.append(el('title', {}, s.formula));
    g.append(text);
    svg.append(g);
    return g;
  });
  // The start arrow.
  const [sx, sy] = centre[0];
  svg.append(el('path', { d: `M ${sx - BOX_W / 2 - 24} ${sy} L ${sx - BOX_W / 2} ${sy}`, class: 'edge-line', 'marker-end': 'url(#automaton-arrow)' }));
  container.append(svg);

  return {
    highlight({ playground = null, world = null }) {
      view.states.forEach((s, i) => {
        boxes[i].classList.toggle('now', s.formula === playground);
        boxes[i].classList.toggle('agent', s.formula === world);
      });
    },
  };
}
