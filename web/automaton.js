// The progression automaton as an SVG graph: one box per state (a formula progression
// reaches), one arrow per edge labelled with its guard, laid out by crates/web/src/automaton.rs
// in columns. The playground's current formula and the world's are highlighted as they move.

import { svgElement as el } from './svg.js';

/** Layout sizes (px). */
const COLUMN_W = 300;
const ROW_H = 90;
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
  for (const e of view.edges) {
    const [x1, y1] = centre[e.from];
    const [x2, y2] = centre[e.to];
    const g = el('g', { class: 'edge', 'data-testid': 'automaton-edge' });
    let path;
    let label;
    if (e.from === e.to) {
      // A loop over the box's top edge.
      const top = y1 - BOX_H / 2;
      path = `M ${x1 - 18} ${top} C ${x1 - 30} ${top - 34}, ${x1 + 30} ${top - 34}, ${x1 + 18} ${top}`;
      label = [x1, top - 30];
    } else {
      // From the box's right edge to the target's left edge (or the facing edges).
      const forward = x2 > x1;
      const sx = forward ? x1 + BOX_W / 2 : x1;
      const sy = forward ? y1 : y1 + (y2 > y1 ? BOX_H / 2 : -BOX_H / 2);
      const tx = forward ? x2 - BOX_W / 2 : x2;
      const ty = forward ? y2 : y2 + (y2 > y1 ? -BOX_H / 2 : BOX_H / 2);
      const bend = forward ? 0 : 40;
      const [cx, cy] = [(sx + tx) / 2 + bend, (sy + ty) / 2];
      path = `M ${sx} ${sy} Q ${cx} ${cy} ${tx} ${ty}`;
      // The k-th edge leaving a state writes its guard at the k-th place along it.
      const k = leaving.get(e.from) ?? 0;
      leaving.set(e.from, k + 1);
      const t = LABEL_AT[k % LABEL_AT.length];
      const at = (a, c, b) => (1 - t) * (1 - t) * a + 2 * (1 - t) * t * c + t * t * b;
      label = [at(sx, cx, tx), at(sy, cy, ty) - 4];
    }
    g.append(el('path', { d: path, class: 'edge-line', 'marker-end': 'url(#automaton-arrow)' }));
    const text = el('text', { x: label[0], y: label[1], class: 'edge-guard', 'text-anchor': 'middle', 'data-testid': 'automaton-guard' }, cut(e.guard));
    text.append(el('title', {}, e.guard));
    guards.append(text);
    edges.append(g);
  }
  svg.append(edges, guards);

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
