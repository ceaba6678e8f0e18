// The world view's map: the world's state (crates/web's `WorldState`) drawn top-down — the
// floor and walls, the value overlay, every detectable area with its required heading, the
// landmarks, the trails, a second agent and the agent. world.js owns the state and the input.
// Its colours are crates/env's (`state.colours`, each area's, each landmark's) but for the map's
// own marks, which are the page's (colours.js).

import { cssColour } from './colours.js';

/** The labels' colour (web/style.css). */
const labelColour = () => cssColour('--map-label');

/** The outlines' colour of landmarks and the agent (web/style.css). */
const outlineColour = () => cssColour('--map-outline');

/** Every detectable area of `state` as text: equal exactly when no area moved or resized. */
export function areasKey(state) {
  return JSON.stringify(state.areas.map((a) => [a.proposition, a.centre, a.radius, a.heading_deg]));
}

/** A landmark this close to the floor's left or right edge (m) is on a side wall. */
const SIDE_WALL_M = 0.5;

/**
 * Where the world of `state` lies on the canvas `map`: its scale (canvas pixels per metre) and the
 * conversions between floor points and canvas pixels.
 */
export function mapTransform(map, state) {
  const [x0, y0, x1, y1] = state.bounds;
  const scale = Math.min(map.width / (x1 - x0), map.height / (y1 - y0));
  const ox = (map.width - scale * (x1 - x0)) / 2;
  const oy = (map.height - scale * (y1 - y0)) / 2;
  return {
    scale,
    toCanvas: (x, y) => [ox + (x - x0) * scale, map.height - oy - (y - y0) * scale],
    toWorld: (cx, cy) => [x0 + (cx - ox) / scale, y0 + (map.height - oy - cy) / scale],
  };
}

/**
 * Draws `state` on `map`: the floor and walls, the value overlay, every detectable area, the
 * landmarks, the trails, the second agent and the agent, `layers` drawing their own parts.
 */
export function drawWorldMap(map, state, { values, trails, rival }) {
  const g = map.getContext('2d');
  const t = mapTransform(map, state);
  const [x0, y0, x1, y1] = state.bounds;
  g.fillStyle = state.colours.background;
  g.fillRect(0, 0, map.width, map.height);
  const [fx, fy] = t.toCanvas(x0, y1);
  g.fillStyle = state.colours.floor;
  g.fillRect(fx, fy, (x1 - x0) * t.scale, (y1 - y0) * t.scale);
  values.draw(g, t.toCanvas, t.scale);
  if (state.colours.wall) {
    g.strokeStyle = state.colours.wall;
    g.lineWidth = 4;
    g.strokeRect(fx, fy, (x1 - x0) * t.scale, (y1 - y0) * t.scale);
  }
  for (const a of state.areas) drawArea(g, t, a, a.colour);
  for (const l of state.landmarks) drawLandmark(g, t, l, state);
  trails.draw(g, t.toCanvas, state.colours.agent);
  rival.draw(g, t.toCanvas, t.scale, state.colours.rival);
  drawAgent(g, t, state);
}

function drawArea(g, t, a, colour) {
  const [cx, cy] = t.toCanvas(a.centre[0], a.centre[1]);
  const r = a.radius * t.scale;
  g.save();
  g.beginPath();
  g.arc(cx, cy, r, 0, 2 * Math.PI);
  g.globalAlpha = a.holds ? 0.85 : 0.45;
  g.fillStyle = colour;
  g.fill();
  g.globalAlpha = 1;
  g.lineWidth = a.is_next ? 3 : 1.5;
  g.setLineDash(a.is_next ? [] : [5, 4]);
  g.strokeStyle = a.is_next ? cssColour('--map-next-outline') : colour;
  g.stroke();
  g.setLineDash([]);
  if (a.heading_deg !== null) {
    // The required heading: an arrow from the centre.
    const h = (a.heading_deg * Math.PI) / 180;
    const len = Math.min(r * 0.8, 40);
    const [ex, ey] = [cx + Math.cos(h) * len, cy - Math.sin(h) * len];
    g.strokeStyle = cssColour('--map-heading');
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(cx, cy);
    g.lineTo(ex, ey);
    g.stroke();
  }
  g.fillStyle = labelColour();
  g.font = '11px system-ui, sans-serif';
  g.textAlign = 'center';
  g.fillText(a.proposition, cx, cy + r + 12);
  g.restore();
}

function drawLandmark(g, t, l, state) {
  const [cx, cy] = t.toCanvas(l.centre[0], l.centre[1]);
  g.save();
  g.translate(cx, cy);
  g.rotate(-l.yaw);
  g.fillStyle = `rgb(${l.colour.join(',')})`;
  const w = Math.max(l.half_extents[0] * 2 * t.scale, 3);
  const h = Math.max(l.half_extents[1] * 2 * t.scale, 3);
  g.fillRect(-w / 2, -h / 2, w, h);
  g.strokeStyle = outlineColour();
  g.lineWidth = 1;
  g.strokeRect(-w / 2, -h / 2, w, h);
  g.restore();
  g.fillStyle = labelColour();
  g.font = 'bold 12px system-ui, sans-serif';
  g.textAlign = 'center';
  // A sign on a side wall (the letters) has its name drawn towards the middle of the floor.
  const [x0, , x1] = state.bounds;
  const onSideWall = Math.min(l.centre[0] - x0, x1 - l.centre[0]) < SIDE_WALL_M;
  const dx = onSideWall ? (l.centre[0] < (x0 + x1) / 2 ? 16 : -16) : 0;
  g.fillText(l.name, cx + dx, cy - 8);
}

function drawAgent(g, t, state) {
  const [cx, cy] = t.toCanvas(state.agent[0], state.agent[1]);
  g.save();
  if (state.env === 'nav') {
    g.beginPath();
    g.arc(cx, cy, state.agent_radius * t.scale, 0, 2 * Math.PI);
    g.fillStyle = state.colours.agent;
    g.fill();
    g.strokeStyle = outlineColour();
    g.stroke();
    const h = (state.heading_deg * Math.PI) / 180;
    g.beginPath();
    g.moveTo(cx, cy);
    g.lineTo(cx + Math.cos(h) * 0.7 * t.scale, cy - Math.sin(h) * 0.7 * t.scale);
    g.lineWidth = 3;
    g.stroke();
  } else {
    g.fillStyle = state.colours.agent;
    g.fillRect(cx - 5, cy - 5, 10, 10);
    g.strokeStyle = outlineColour();
    g.strokeRect(cx - 5, cy - 5, 10, 10);
    g.fillStyle = labelColour();
    g.font = '11px system-ui, sans-serif';
    g.fillText(`z ${state.agent[2].toFixed(2)} m`, cx + 8, cy + 4);
  }
  g.restore();
}
