// Small canvas charts for the training panel: line charts of per-update series and the
// curriculum heatmap (tasks × tests, as the paper's Fig. 4). No dependencies.

const AXIS = '#8a93a1';
const INK = '#1f2733';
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
 * Draws series on `canvas`. `series` is a list of `{points: [[x, y], …], colour, dots}`;
 * `yRange` fixes the y axis (`[0, 1]` for success), otherwise it follows the data.
 */
export function drawLines(canvas, series, { yRange = null, xLabel = 'update' } = {}) {
  const g = canvas.getContext('2d');
  const { width, height } = canvas;
  g.clearRect(0, 0, width, height);
  const all = series.flatMap((s) => s.points);
  let [ymin, ymax] = yRange ?? [Math.min(...all.map((p) => p[1])), Math.max(...all.map((p) => p[1]))];
  if (!Number.isFinite(ymin) || !Number.isFinite(ymax)) [ymin, ymax] = [0, 1];
  if (ymax - ymin < 1e-9) [ymin, ymax] = [ymin - 0.5, ymax + 0.5];
  const xs = all.map((p) => p[0]);
  const xmin = xs.length ? Math.min(...xs) : 0;
  const xmax = xs.length ? Math.max(xmin + 1, ...xs) : 1;
  const w = width - PAD.left - PAD.right;
  const h = height - PAD.top - PAD.bottom;
  const px = (x) => PAD.left + ((x - xmin) / (xmax - xmin)) * w;
  const py = (y) => PAD.top + (1 - (y - ymin) / (ymax - ymin)) * h;

  g.strokeStyle = AXIS;
  g.fillStyle = AXIS;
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
      for (const [x, y] of s.points) {
        g.beginPath();
        g.arc(px(x), py(y), 3, 0, 2 * Math.PI);
        g.fill();
      }
    } else if (s.points.length) {
      g.beginPath();
      s.points.forEach(([x, y], i) => (i ? g.lineTo(px(x), py(y)) : g.moveTo(px(x), py(y))));
      g.stroke();
    }
  }
  if (!all.length) {
    g.fillStyle = AXIS;
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    g.fillText('no data yet', PAD.left + w / 2, PAD.top + h / 2);
  }
}

/** The heatmap's geometry for `heatmap` on a canvas `width` wide. */
function heatLayout(canvas, heatmap) {
  const rows = heatmap.tasks.length;
  const cols = Math.max(1, heatmap.tests.length);
  const left = 56;
  const cell = Math.max(2, Math.min(24, Math.floor((canvas.width - left - 8) / cols)));
  const rowH = Math.max(3, Math.min(18, Math.floor((canvas.height - 24) / Math.max(1, rows))));
  return { left, top: 4, cell, rowH, rows, cols };
}

/**
 * Draws the curriculum heatmap: `heatmap.tasks` (rows, with their level) × `heatmap.tests`
 * (columns, each with `success[row]`, null where untested). Brightness is the success rate.
 */
export function drawHeatmap(canvas, heatmap) {
  const g = canvas.getContext('2d');
  g.clearRect(0, 0, canvas.width, canvas.height);
  const L = heatLayout(canvas, heatmap);
  g.font = '11px system-ui, sans-serif';
  g.textBaseline = 'middle';
  g.textAlign = 'right';
  let level = null;
  heatmap.tasks.forEach((t, r) => {
    const y = L.top + r * L.rowH;
    if (t.level !== level) {
      level = t.level;
      g.fillStyle = INK;
      g.fillText(`level ${level}`, L.left - 6, y + L.rowH / 2);
      if (r > 0) {
        g.strokeStyle = AXIS;
        g.beginPath();
        g.moveTo(L.left - 50, y);
        g.lineTo(canvas.width, y);
        g.stroke();
      }
    }
  });
  heatmap.tests.forEach((test, c) => {
    test.success.forEach((s, r) => {
      if (s === null || s === undefined) {
        g.fillStyle = '#e6e8ec';
      } else {
        const v = Math.round(20 + 235 * s);
        g.fillStyle = `rgb(${v}, ${v}, ${Math.min(255, v + 20)})`;
      }
      g.fillRect(L.left + c * L.cell, L.top + r * L.rowH, L.cell - 1, L.rowH - 1);
    });
  });
  if (!heatmap.tests.length) {
    g.fillStyle = AXIS;
    g.textAlign = 'left';
    g.fillText('no test yet', L.left + 4, L.top + 8);
  }
}

/** The `{task, level, test, success}` under canvas pixel (x, y), or null. */
export function heatmapCell(canvas, heatmap, x, y) {
  const L = heatLayout(canvas, heatmap);
  const c = Math.floor((x - L.left) / L.cell);
  const r = Math.floor((y - L.top) / L.rowH);
  if (c < 0 || r < 0 || r >= L.rows || c >= heatmap.tests.length) return null;
  const test = heatmap.tests[c];
  return { ...heatmap.tasks[r], test, success: test.success[r] };
}
