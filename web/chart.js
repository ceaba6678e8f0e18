// Small canvas charts for the training panel: line charts of per-update series and the
// curriculum heatmap (tasks × tests, as the paper's Fig. 5), in the page's colours (colours.js).

import { cssColour } from './colours.js';

/** The axes and their labels, and the heatmap's level labels (web/style.css). */
const axisColour = () => cssColour('--chart-axis');
const inkColour = () => cssColour('--chart-ink');

const PAD = { left: 44, right: 10, top: 12, bottom: 22 };

/** Rounds a number for an axis label. */
function label(v) {
  const a = Math.abs(v);
  if (a >= 1e6) return `${(v / 1e6).toFixed(1)}M`;
  if (a >= 1e3) return `${(v / 1e3).toFixed(1)}k`;
  if (a >= 10 || v === 0) return v.toFixed(0);
  return v.toFixed(2);
}

/**
 * The x and y extent of `series`' points: `[xmin, xmax, ymin, ymax]`, infinite when there are
 * none. Loops, not `Math.min(...xs)`: a spread of 10^5 arguments overflows the stack, and a long
 * run in the page has that many updates.
 */
function extent(series) {
  let [xmin, xmax, ymin, ymax] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const s of series) {
    for (const [x, y] of s.points) {
      if (x < xmin) xmin = x;
      if (x > xmax) xmax = x;
      if (y < ymin) ymin = y;
      if (y > ymax) ymax = y;
    }
  }
  return [xmin, xmax, ymin, ymax];
}

/**
 * The vertices that draw `points` (in canvas pixels, x increasing) as the same line as all of
 * them: per pixel column its first, lowest, highest and last point in their order (M4
 * aggregation), so a line costs at most four vertices per column however long the run.
 */
export function decimateLine(points, px, py) {
  const out = [];
  // The current pixel column, and the indices of its first, lowest, highest and last points.
  let column = null;
  let first = 0;
  let lo = 0;
  let hi = 0;
  let last = 0;
  let loY = 0;
  let hiY = 0;
  const flush = () => {
    if (column === null) return;
    const keep = [first, lo, hi, last].sort((i, j) => i - j);
    keep.forEach((i, k) => {
      if (k === 0 || i !== keep[k - 1]) out.push([px(points[i][0]), py(points[i][1])]);
    });
  };
  points.forEach(([x, y], i) => {
    const cy = py(y);
    const c = Math.floor(px(x));
    if (c !== column) {
      flush();
      column = c;
      first = i;
      lo = i;
      hi = i;
      loY = cy;
      hiY = cy;
    }
    last = i;
    if (cy < loY) {
      lo = i;
      loY = cy;
    }
    if (cy > hiY) {
      hi = i;
      hiY = cy;
    }
  });
  flush();
  return out;
}

/**
 * Draws series on `canvas`. `series` is a list of `{points: [[x, y], …], colour, dots}`, x
 * increasing; `yRange` fixes the y axis (`[0, 1]` for success), otherwise it follows the data.
 * Its cost grows with the canvas, not the points: lines are decimated per pixel column, and
 * dots that land on the same pixel are drawn once.
 */
export function drawLines(canvas, series, { yRange = null, xLabel = 'update' } = {}) {
  const g = canvas.getContext('2d');
  const { width, height } = canvas;
  g.clearRect(0, 0, width, height);
  const [xlo, xhi, ylo, yhi] = extent(series);
  let [ymin, ymax] = yRange ?? [ylo, yhi];
  if (!Number.isFinite(ymin) || !Number.isFinite(ymax)) [ymin, ymax] = [0, 1];
  if (ymax - ymin < 1e-9) [ymin, ymax] = [ymin - 0.5, ymax + 0.5];
  const empty = !Number.isFinite(xlo);
  const xmin = empty ? 0 : xlo;
  const xmax = empty ? 1 : Math.max(xmin + 1, xhi);
  const w = width - PAD.left - PAD.right;
  const h = height - PAD.top - PAD.bottom;
  const px = (x) => PAD.left + ((x - xmin) / (xmax - xmin)) * w;
  const py = (y) => PAD.top + (1 - (y - ymin) / (ymax - ymin)) * h;

  g.strokeStyle = axisColour();
  g.fillStyle = axisColour();
  g.lineWidth = 1;
  g.font = '11px system-ui, sans-serif';
  g.beginPath();
  g.moveTo(PAD.left, PAD.top);
  g.lineTo(PAD.left, PAD.top + h);
  g.lineTo(PAD.left + w, PAD.top + h);
  g.stroke();
  g.textAlign = 'right';
  g.textBaseline = 'middle';
  for (const y of [ymin, (ymin + ymax) / 2, ymax]) g.fillText(label(y), PAD.left - 4, py(y));
  g.textAlign = 'center';
  g.textBaseline = 'top';
  g.fillText(label(xmin), PAD.left, PAD.top + h + 4);
  g.fillText(`${label(xmax)} ${xLabel}`, PAD.left + w - 30, PAD.top + h + 4);

  for (const s of series) {
    g.strokeStyle = s.colour;
    g.fillStyle = s.colour;
    g.lineWidth = 1.5;
    if (s.dots) {
      const drawn = new Set();
      for (const [x, y] of s.points) {
        const [cx, cy] = [Math.round(px(x)), Math.round(py(y))];
        if (drawn.has(cx * 65536 + cy)) continue;
        drawn.add(cx * 65536 + cy);
        g.beginPath();
        g.arc(cx, cy, 3, 0, 2 * Math.PI);
        g.fill();
      }
    } else if (s.points.length) {
      g.beginPath();
      decimateLine(s.points, px, py).forEach(([x, y], i) => (i ? g.lineTo(x, y) : g.moveTo(x, y)));
      g.stroke();
    }
  }
  if (empty) {
    g.fillStyle = axisColour();
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    g.fillText('no data yet', PAD.left + w / 2, PAD.top + h / 2);
  }
}

/** The thinnest row a heatmap draws (px); more tasks than fit are drawn in bands. */
const MIN_ROW_H = 3;
/** The fewest bands a level gets in a banded heatmap, so its label has room. */
const LABEL_ROWS = 4;
/** The narrowest column (px); more tests than fit scroll: the latest are drawn. */
const MIN_CELL_W = 2;

/**
 * The heatmap's geometry on `canvas`: its rows are bands of tasks (one task each when all
 * fit; else each level split into as many bands as its share of the rows), its columns the
 * latest tests that fit.
 */
function heatLayout(canvas, heatmap) {
  const left = 56;
  const top = 4;
  const fitRows = Math.max(1, Math.floor((canvas.height - 24) / MIN_ROW_H));
  const bands = taskBands(heatmap.tasks, fitRows);
  const fitCols = Math.max(1, Math.floor((canvas.width - left - 8) / MIN_CELL_W));
  const firstTest = Math.max(0, heatmap.tests.length - fitCols);
  const cols = Math.max(1, heatmap.tests.length - firstTest);
  const cell = Math.max(MIN_CELL_W, Math.min(24, Math.floor((canvas.width - left - 8) / cols)));
  const rowH = Math.max(MIN_ROW_H, Math.min(18, Math.floor((canvas.height - 24) / Math.max(1, bands.length))));
  return { left, top, cell, rowH, bands, firstTest, cols };
}

/** Bands `[from, to)` of task rows, level by level, at most `fit` of them. */
function taskBands(tasks, fit) {
  if (tasks.length <= fit) return tasks.map((t, i) => ({ level: t.level, from: i, to: i + 1 }));
  const levels = [];
  tasks.forEach((t, i) => {
    if (!levels.length || levels[levels.length - 1].level !== t.level) levels.push({ level: t.level, from: i, to: i });
    levels[levels.length - 1].to = i + 1;
  });
  // Each level gets room for its label (LABEL_ROWS bands, or one per task when it has fewer);
  // the other bands go to the levels in proportion to their tasks.
  const least = levels.map((l) => Math.min(l.to - l.from, LABEL_ROWS));
  const spare = Math.max(0, fit - least.reduce((a, b) => a + b, 0));
  const bands = [];
  for (const [i, l] of levels.entries()) {
    const n = l.to - l.from;
    const k = Math.max(1, Math.min(n, least[i] + Math.floor((spare * (n - least[i])) / tasks.length)));
    for (let b = 0; b < k; b += 1) {
      bands.push({ level: l.level, from: l.from + Math.floor((b * n) / k), to: l.from + Math.floor(((b + 1) * n) / k) });
    }
  }
  return bands;
}

/** A band's mean success in `test` over its tested tasks, and how many were tested. */
function bandSuccess(test, band) {
  let sum = 0;
  let tested = 0;
  for (let r = band.from; r < band.to; r += 1) {
    const s = test.success[r];
    if (s !== null && s !== undefined) {
      sum += s;
      tested += 1;
    }
  }
  return { mean: tested ? sum / tested : null, tested };
}

/**
 * Draws the curriculum heatmap: `heatmap.tasks` (rows, with their level) × `heatmap.tests`
 * (columns, each with `success[row]`, null where untested), in `colours` (crates/web's
 * `success_colours`: the success rate on Fig. 5's ramp, and the untested grey); a band of tasks
 * shows the mean of its tested ones.
 *
 * @param {HTMLCanvasElement} canvas
 * @param {import('./protocol.js').Heatmap} heatmap
 * @param {{ramp: string[], untested: string}} colours
 */
export function drawHeatmap(canvas, heatmap, colours) {
  const g = canvas.getContext('2d');
  g.clearRect(0, 0, canvas.width, canvas.height);
  const L = heatLayout(canvas, heatmap);
  g.font = '11px system-ui, sans-serif';
  g.textBaseline = 'middle';
  g.textAlign = 'right';
  let level = null;
  L.bands.forEach((band, r) => {
    const y = L.top + r * L.rowH;
    if (band.level !== level) {
      level = band.level;
      g.fillStyle = inkColour();
      g.fillText(`level ${level}`, L.left - 6, y + L.rowH / 2);
      if (r > 0) {
        g.strokeStyle = axisColour();
        g.beginPath();
        g.moveTo(L.left - 50, y);
        g.lineTo(canvas.width, y);
        g.stroke();
      }
    }
  });
  heatmap.tests.slice(L.firstTest).forEach((test, c) => {
    L.bands.forEach((band, r) => {
      const { mean } = bandSuccess(test, band);
      g.fillStyle = mean === null
        ? colours.untested
        : colours.ramp[Math.round(Math.min(1, Math.max(0, mean)) * (colours.ramp.length - 1))];
      g.fillRect(L.left + c * L.cell, L.top + r * L.rowH, L.cell - 1, L.rowH - 1);
    });
  });
  if (!heatmap.tests.length) {
    g.fillStyle = axisColour();
    g.textAlign = 'left';
    g.fillText('no test yet', L.left + 4, L.top + 8);
  }
}

/**
 * What is under canvas pixel (x, y): `{task, level, test, success}` for a one-task row, or
 * `{tasks, level, test, success, tested}` for a band (`tasks`: its first and last task, and how
 * many), or null.
 */
export function heatmapCell(canvas, heatmap, x, y) {
  const L = heatLayout(canvas, heatmap);
  const c = Math.floor((x - L.left) / L.cell);
  const r = Math.floor((y - L.top) / L.rowH);
  if (c < 0 || r < 0 || r >= L.bands.length || c >= L.cols || L.firstTest + c >= heatmap.tests.length) return null;
  const test = heatmap.tests[L.firstTest + c];
  const band = L.bands[r];
  if (band.to - band.from === 1) return { ...heatmap.tasks[band.from], test, success: test.success[band.from] };
  const { mean, tested } = bandSuccess(test, band);
  return {
    level: band.level,
    tasks: { first: heatmap.tasks[band.from].task, last: heatmap.tasks[band.to - 1].task, count: band.to - band.from },
    test,
    success: mean,
    tested,
  };
}

/** How the heatmap is drawn, in words: bands and scrolling (empty when every cell shows). */
export function heatmapNote(canvas, heatmap) {
  const L = heatLayout(canvas, heatmap);
  const parts = [];
  if (L.bands.length < heatmap.tasks.length) parts.push(`${heatmap.tasks.length} tasks in ${L.bands.length} bands (a band shows the mean of its tested tasks)`);
  if (L.firstTest > 0) parts.push(`the latest ${L.cols} of ${heatmap.tests.length} tests`);
  return parts.length ? `Drawn: ${parts.join('; ')}.` : '';
}
