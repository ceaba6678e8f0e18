// The Fig. 6 card's figure: the embeddings' 3-D points (crates/web's `Embedding` figure) drawn
// in a canvas you can rotate — drag, or the arrow keys — each coloured by its next symbol or by
// its spec (the select), with the legend beside it and the point under the pointer read out.
// Its colours are the page's (colours.js) but for the points', which are crates/web's.

import { cssColour } from './colours.js';
import { $ } from './dom.js';
import { guard } from './guard.js';

/** The view a figure opens at, in radians (the CLI figure's yaw and pitch). */
const START_VIEW = { yaw: 0.75, pitch: 0.45 };

/** Radians of rotation per CSS pixel dragged, and per arrow key press. */
const DRAG_RATE = 0.01;
const KEY_STEP = 0.1;

/** A point's radius in CSS pixels, and how near the pointer must be to read it out. */
const POINT_RADIUS = 2.5;
const HOVER_RADIUS = 6;

/** @type {Record<string, [number, number]>} The rotations of the arrow keys: [yaw, pitch]. */
const TURNS = { ArrowLeft: [-KEY_STEP, 0], ArrowRight: [KEY_STEP, 0], ArrowUp: [0, -KEY_STEP], ArrowDown: [0, KEY_STEP] };

/** The colour of a point with no spec colour (a reach symbol has no θ or d). */
const noSpecColour = () => cssColour('--embed-no-spec');

/** What the points are coloured by: `symbol` or `spec` (the select). */
const colourBy = () => $('embed-colour').value;

/** The rotatable figure (see the module comment). */
export class EmbeddingPlot {
  /** @param {HTMLCanvasElement} canvas */
  constructor(canvas) {
    this.canvas = canvas;
    /** The figure shown (`Embedding.figure()`'s result), or null. */
    this.figure = null;
    /** The view's rotation: yaw about the vertical axis, then pitch (radians). */
    this.view = { ...START_VIEW };
    /** The index of the point under the pointer, or -1. */
    this.hover = -1;
    /** @type {[number, number, number][]} [index, x, y] of each point drawn, back to front (CSS pixels). */
    this.drawn = [];
    /** The figure's farthest point from the origin (every view fits it). */
    this.reach = 1;
    /** The pointer position a rotation started from, while dragging. */
    this.dragging = null;
  }

  /** Shows `figure` from the opening view, with its legend. */
  show(figure) {
    this.figure = figure;
    // A loop, not Math.max(...points): a spread of 10^5 arguments overflows the stack.
    this.reach = 1e-6;
    for (const p of figure.points) this.reach = Math.max(this.reach, Math.hypot(...p.xyz));
    this.view = { ...START_VIEW };
    this.hover = -1;
    this.renderLegend();
    this.draw();
  }

  /** Where point `i` of the figure is drawn, in CSS pixels from the canvas's corner, or null. */
  screenPoint(i) {
    const at = this.drawn.find(([j]) => j === i);
    return at ? { x: at[1], y: at[2] } : null;
  }

  /** Rotates a point by the view (yaw about the vertical axis, then pitch): [x, y, depth]. */
  rotate([x, y, z]) {
    const { yaw, pitch } = this.view;
    const [cy, sy, cp, sp] = [Math.cos(yaw), Math.sin(yaw), Math.cos(pitch), Math.sin(pitch)];
    const x1 = cy * x + sy * z;
    const z1 = -sy * x + cy * z;
    return [x1, cp * y - sp * z1, sp * y + cp * z1];
  }

  /** The canvas transform: the same scale on every axis, the farthest point inside. */
  layout() {
    const { canvas } = this;
    const ratio = window.devicePixelRatio || 1;
    const width = canvas.clientWidth || canvas.width;
    const height = Math.round(width * 0.75);
    if (canvas.width !== Math.round(width * ratio)) {
      canvas.width = Math.round(width * ratio);
      canvas.height = Math.round(height * ratio);
    }
    const scale = (0.45 * Math.min(width, height)) / this.reach;
    return { ratio, width, height, scale };
  }

  /** Draws the figure (or, before there is one, says how to make it). */
  draw() {
    const { canvas, figure } = this;
    const g = canvas.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, canvas.width, canvas.height);
    if (!figure) {
      g.fillStyle = cssColour('--muted');
      g.font = '14px system-ui, sans-serif';
      g.textAlign = 'center';
      g.fillText('Collect episodes to draw the figure here.', canvas.width / 2, canvas.height / 2);
      g.textAlign = 'start';
      return;
    }
    const { ratio, width, height, scale } = this.layout();
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    const toCanvas = ([x, y]) => [width / 2 + x * scale, height / 2 - y * scale];
    this.drawAxes(g, toCanvas);
    this.drawPoints(g, toCanvas);
  }

  /** Draws the axes of the three components, from the mean (the origin of the projection). */
  drawAxes(g, toCanvas) {
    g.lineWidth = 1;
    g.font = '12px system-ui, sans-serif';
    for (let axis = 0; axis < 3; axis += 1) {
      /** @type {[number, number, number]} */
      const end = [0, 0, 0];
      end[axis] = this.reach;
      const [ex, ey] = toCanvas(this.rotate(end));
      const [ox, oy] = toCanvas([0, 0]);
      g.strokeStyle = cssColour('--embed-axis');
      g.beginPath();
      g.moveTo(ox, oy);
      g.lineTo(ex, ey);
      g.stroke();
      g.fillStyle = cssColour('--muted');
      g.fillText(`PC${axis + 1}`, ex + 3, ey - 3);
    }
  }

  /** Draws the points back to front, the one under the pointer larger and ringed. */
  drawPoints(g, toCanvas) {
    const { figure, hover } = this;
    const byDepth = figure.points
      .map((p, i) => ({ i, at: this.rotate(p.xyz) }))
      .sort((a, b) => a.at[2] - b.at[2]);
    const bySpec = colourBy() === 'spec';
    for (const { i, at } of byDepth) {
      const p = figure.points[i];
      const [cx, cy] = toCanvas(at);
      g.fillStyle = bySpec ? p.spec_colour ?? noSpecColour() : p.symbol_colour;
      g.beginPath();
      g.arc(cx, cy, i === hover ? POINT_RADIUS * 2 : POINT_RADIUS, 0, 2 * Math.PI);
      g.fill();
      if (i === hover) {
        g.strokeStyle = cssColour('--ink');
        g.stroke();
      }
    }
    this.drawn = byDepth.map(({ i, at }) => [i, ...toCanvas(at)]);
  }

  /** Lists what the colours mean: the spec ramp, or each next symbol's colour and count. */
  renderLegend() {
    const list = $('embed-legend');
    list.replaceChildren();
    if (!this.figure) return;
    if (colourBy() === 'spec') {
      const item = document.createElement('li');
      item.innerHTML = '<span class="swatch spec-ramp"></span> a letter\'s or cone\'s spec: θ as hue '
        + '(red at its lowest, violet at its highest), d as brightness (dark near, bright far); '
        + '<span class="swatch" style="background:var(--embed-no-spec)"></span> a box to reach (no θ or d)';
      list.append(item);
      return;
    }
    for (const entry of this.figure.legend) {
      const item = document.createElement('li');
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = entry.colour;
      item.append(swatch, ` next ${entry.symbol} (${entry.points.toLocaleString('en')})`);
      list.append(item);
    }
  }

  /** Reads out the point under the pointer of `event` (the nearest of those drawn on top). */
  readOut(event) {
    if (!this.figure) return;
    const box = this.canvas.getBoundingClientRect();
    const [x, y] = [event.clientX - box.left, event.clientY - box.top];
    let best = -1;
    let bestDistance = HOVER_RADIUS;
    // Front to back: the nearest of the points drawn on top.
    for (let k = this.drawn.length - 1; k >= 0; k -= 1) {
      const [i, cx, cy] = this.drawn[k];
      const distance = Math.hypot(cx - x, cy - y);
      if (distance < bestDistance) [best, bestDistance] = [i, distance];
    }
    if (best !== this.hover) {
      this.hover = best;
      $('embed-readout').textContent = best < 0 ? '' : this.figure.points[best].label;
      this.draw();
    }
  }

  /** Turns the view; the pitch stays within a quarter turn either way. */
  rotateBy(yaw, pitch) {
    this.view = {
      yaw: this.view.yaw + yaw,
      pitch: Math.max(-Math.PI / 2, Math.min(Math.PI / 2, this.view.pitch + pitch)),
    };
    this.draw();
  }

  /** Binds the canvas (drag and keys rotate, the pointer reads out), the colour select and resizing. */
  listen() {
    const { canvas } = this;
    canvas.addEventListener('pointerdown', (event) => guard(() => {
      if (!this.figure) return;
      this.dragging = { x: event.clientX, y: event.clientY };
      canvas.setPointerCapture(event.pointerId);
    }));
    canvas.addEventListener('pointermove', (event) => guard(() => {
      const { dragging } = this;
      if (!dragging) {
        this.readOut(event);
        return;
      }
      this.rotateBy((event.clientX - dragging.x) * DRAG_RATE, (event.clientY - dragging.y) * DRAG_RATE);
      this.dragging = { x: event.clientX, y: event.clientY };
    }));
    const endDrag = () => {
      this.dragging = null;
    };
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('keydown', (event) => guard(() => {
      if (!this.figure || !TURNS[event.key]) return;
      event.preventDefault();
      this.rotateBy(...TURNS[event.key]);
    }));
    $('embed-colour').addEventListener('change', () => guard(() => {
      this.renderLegend();
      this.draw();
    }));
    addEventListener('resize', () => guard(() => this.draw()));
  }
}
