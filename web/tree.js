// Draws a formula tree (`analysis.tree` from the wasm API) as SVG with a layered layout: one row
// per depth, each subtree placed as close to its left sibling as their contours allow, parents
// centred over their operands, edges from each operand up to its operator.

import { svgElement } from './svg.js';

/** Row height, horizontal gap between neighbours, padding around the drawing (px). */
const LAYER = 64;
const GAP = 14;
const PAD = 16;
/** Node height and the approximate width of one label character (13px monospace). */
const NODE_H = 28;
const CHAR_W = 7.9;

/** A new SVG element, appended to `parent` when one is given. */
function el(name, attrs = {}, parent = null) {
  const node = svgElement(name, attrs);
  if (parent) parent.appendChild(node);
  return node;
}

function nodeWidth(node) {
  const w = Math.ceil(node.label.length * CHAR_W) + 16;
  return node.kind === 'operator' ? Math.max(NODE_H, w) : Math.max(36, w);
}

/**
 * Lays out `node`'s subtree; sets `node._w` (width) and, on each child, `_dx` (its x relative
 * to the parent). Returns the subtree's contour: for each depth below the node, the [left,
 * right] extent relative to the node's centre.
 */
function layout(node) {
  node._w = nodeWidth(node);
  const own = [-node._w / 2, node._w / 2];
  const children = node.children || [];
  if (children.length === 0) return [own];
  const subs = children.map(layout);
  const offsets = [];
  let acc = [];
  subs.forEach((contour, i) => {
    let off = 0;
    if (i > 0) {
      off = -Infinity;
      const n = Math.min(acc.length, contour.length);
      for (let d = 0; d < n; d++) off = Math.max(off, acc[d][1] - contour[d][0] + GAP);
    }
    offsets.push(off);
    contour.forEach(([l, r], d) => {
      if (d < acc.length) {
        acc[d] = [Math.min(acc[d][0], l + off), Math.max(acc[d][1], r + off)];
      } else {
        acc.push([l + off, r + off]);
      }
    });
  });
  const centre = (offsets[0] + offsets[offsets.length - 1]) / 2;
  children.forEach((child, i) => {
    child._dx = offsets[i] - centre;
  });
  return [own, ...acc.map(([l, r]) => [l - centre, r - centre])];
}

/** Absolute positions in pre-order: [{node, x, y, parent}]. */
function place(root) {
  const out = [];
  const stack = [{ node: root, x: 0, depth: 0, parent: null }];
  while (stack.length) {
    const item = stack.pop();
    out.push(item);
    const children = item.node.children || [];
    for (let i = children.length - 1; i >= 0; i--) {
      stack.push({ node: children[i], x: item.x + children[i]._dx, depth: item.depth + 1, parent: item });
    }
  }
  return out;
}

/**
 * Replaces the contents of `container` with an SVG drawing of `tree`.
 *
 * @param {HTMLElement} container
 * @param {{label: string, title: string, kind: string, children: object[]}} tree
 * @param {string} description the formula, for the drawing's accessible name.
 */
export function renderTree(container, tree, description) {
  const contour = layout(tree);
  const items = place(tree);
  const left = Math.min(...contour.map(([l]) => l));
  const right = Math.max(...contour.map(([, r]) => r));
  const width = Math.ceil(right - left + 2 * PAD);
  const height = (contour.length - 1) * LAYER + NODE_H + 2 * PAD;
  const x0 = PAD - left;
  const y0 = PAD + NODE_H / 2;

  const svg = el('svg', {
    width,
    height,
    viewBox: `0 0 ${width} ${height}`,
    role: 'img',
    'aria-label': `Tree of the formula ${description.length > 200 ? `${description.slice(0, 200)}…` : description}`,
    'data-testid': 'tree-svg',
  });
  const defs = el('defs', {}, svg);
  const marker = el('marker', {
    id: 'tree-arrow',
    viewBox: '0 0 10 10',
    refX: 9,
    refY: 5,
    markerWidth: 7,
    markerHeight: 7,
    orient: 'auto-start-reverse',
  }, defs);
  el('path', { d: 'M 0 0 L 10 5 L 0 10 z', class: 'tree-arrow' }, marker);

  const edges = el('g', { class: 'tree-edges' }, svg);
  const nodes = el('g', { class: 'tree-nodes' }, svg);
  for (const { node, x, depth, parent } of items) {
    const cx = x0 + x;
    const cy = y0 + depth * LAYER;
    if (parent) {
      const px = x0 + parent.x;
      const py = y0 + parent.depth * LAYER;
      // From the operand's top edge to the operator's bottom edge: child → parent.
      el('line', {
        x1: cx, y1: cy - NODE_H / 2, x2: px, y2: py + NODE_H / 2 + 1,
        'marker-end': 'url(#tree-arrow)',
      }, edges);
    }
    const g = el('g', { class: `tree-node tree-${node.kind}`, 'data-testid': 'tree-node' }, nodes);
    el('title', {}, g).textContent = node.title || node.label;
    const w = node._w;
    if (node.kind === 'operator' && w <= NODE_H) {
      el('circle', { cx, cy, r: NODE_H / 2 }, g);
    } else {
      el('rect', {
        x: cx - w / 2, y: cy - NODE_H / 2, width: w, height: NODE_H,
        rx: node.kind === 'proposition' ? 6 : NODE_H / 2,
      }, g);
    }
    const text = el('text', { x: cx, y: cy, 'text-anchor': 'middle', 'dominant-baseline': 'central' }, g);
    text.textContent = node.label;
  }
  container.replaceChildren(svg);
  // A wide tree scrolls: start with its root in view.
  container.scrollLeft = Math.max(0, x0 - container.clientWidth / 2);
}
