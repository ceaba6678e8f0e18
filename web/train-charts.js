// The training panel's figures: the line charts of the run's updates (success, return, steps
// per second) and the curriculum heatmap (chart.js draws them, in the page's colours), drawn at
// most every `CHART_INTERVAL_MS` however fast updates arrive, and the heatmap's cell under the
// pointer in words.

import { drawHeatmap, drawLines, heatmapCell, heatmapNote } from './chart.js';
import { cssColour } from './colours.js';
import { $ } from './dom.js';
import { guard } from './guard.js';
import { FROM_TRAINER } from './protocol.js';

/** The charts are drawn at most this often (ms). */
const CHART_INTERVAL_MS = 250;

/**
 * One update of the run, as the charts plot it.
 *
 * @typedef {{update: number, success: number | null, ret: number | null, sps: number,
 *   test: number | null, testMean: number | null}} HistoryPoint
 */

/**
 * What the charts show: one point per update, and the heatmap.
 *
 * @typedef {{history: HistoryPoint[], heatmap: import('./protocol.js').Heatmap}} ChartData
 */

/**
 * The charts' point of an update's `metrics` (`test`: the test's success, on an update that
 * ran one).
 *
 * @param {import('./protocol.js').UpdateMetrics} metrics
 * @returns {HistoryPoint}
 */
export function historyPoint(metrics) {
  return {
    update: metrics.update,
    success: metrics.episode_success,
    ret: metrics.episode_return,
    sps: metrics.sps,
    test: metrics.tests ? metrics.test_success : null,
    testMean: metrics.test_success,
  };
}

/** The panel's charts and heatmap (see the module comment). */
export class TrainCharts {
  /**
   * @param {() => ChartData} data what the charts show now.
   * @param {{ramp: string[], untested: string}} heatColours Fig. 5's colours, crates/web's
   *   (`success_colours`): the CLI's figure and the panel colour a cell alike.
   */
  constructor(data, heatColours) {
    this.data = data;
    this.heatColours = heatColours;
    /** The animation frame that draws the charts, or null. */
    this.frame = null;
    /** Whether the charts miss something a message brought. */
    this.stale = false;
    /** When they were last drawn (performance.now()). */
    this.drawnAt = -Infinity;
    /** The timeout until they may be drawn again, or null. */
    this.timer = null;
  }

  /**
   * Whether the worker's message `m` brings the charts up to date: a run's start or pause, its
   * last update, and every n-th update the select asks for. Other messages do not change what
   * they show.
   *
   * @param {import('./protocol.js').FromTrainer} m
   */
  static due(m) {
    if (m.type === FROM_TRAINER.READY || m.type === FROM_TRAINER.PAUSED) return true;
    if (m.type !== FROM_TRAINER.UPDATE) return false;
    const every = Number($('train-draw-every').value) || 1;
    return m.done || m.metrics.update % every === 0;
  }

  /**
   * Draws the charts at the next animation frame, and at most every `CHART_INTERVAL_MS`:
   * however fast updates arrive, drawing them cannot fill the main thread (a click waited 30 s
   * on a `state` run of 25 updates a second, each drawn at once).
   */
  request() {
    this.stale = true;
    this.frame ??= requestAnimationFrame(() => guard(() => this.drawWhenDue()));
  }

  /** Draws the charts now when they are stale and their interval has passed, else later. */
  drawWhenDue() {
    this.frame = null;
    if (!this.stale || this.timer !== null) return;
    const wait = this.drawnAt + CHART_INTERVAL_MS - performance.now();
    if (wait > 0) {
      this.timer = setTimeout(() => {
        this.timer = null;
        this.request();
      }, wait);
      return;
    }
    this.stale = false;
    this.drawnAt = performance.now();
    this.draw();
  }

  /** Draws the line charts, the heatmap and the note on how its tests sample. */
  draw() {
    const { history, heatmap } = this.data();
    const pts = (key) => history.filter((h) => h[key] !== null).map((h) => [h.update, h[key]]);
    drawLines($('train-chart-success'), [
      { points: pts('success'), colour: cssColour('--chart-success') },
      { points: pts('test'), colour: cssColour('--chart-test'), dots: true },
    ], { yRange: [0, 1] });
    drawLines($('train-chart-return'), [{ points: pts('ret'), colour: cssColour('--chart-return') }]);
    drawLines($('train-chart-sps'), [{ points: pts('sps'), colour: cssColour('--chart-sps') }]);
    drawHeatmap($('train-heatmap'), heatmap, this.heatColours);
    const sample = heatmap.tasks_per_level;
    $('train-heat-sample').textContent = [
      sample ? `Each test runs a fresh sample of ${sample} tasks per level it covers, drawn from all of their tasks alike (the paper tests all; siams samples here to keep tests short).` : '',
      heatmapNote($('train-heatmap'), heatmap),
    ].filter(Boolean).join(' ');
  }

  /** Says which heatmap cell is under the pointer, and how it did, as the pointer moves. */
  listenToHover() {
    $('train-heatmap').addEventListener('mousemove', (event) => {
      const canvas = event.currentTarget;
      const r = canvas.getBoundingClientRect();
      const x = ((event.clientX - r.left) / r.width) * canvas.width;
      const y = ((event.clientY - r.top) / r.height) * canvas.height;
      $('train-heat-hover').textContent = cellText(heatmapCell(canvas, this.data().heatmap, x, y));
    });
  }
}

/** A heatmap cell (chart.js's `heatmapCell`) in words; none: empty. */
function cellText(cell) {
  if (!cell) return '';
  const rate = (s) => (s === null || s === undefined ? 'not tested' : s.toFixed(2));
  if (cell.tasks) {
    const tested = cell.tested ? `${rate(cell.success)} over the ${cell.tested} tested` : 'not tested';
    return `${cell.tasks.count} tasks of level ${cell.level} (${cell.tasks.first} … ${cell.tasks.last}), test at update ${cell.test.update}: ${tested}`;
  }
  return `${cell.task} (level ${cell.level}), test at update ${cell.test.update}: ${rate(cell.success)}`;
}
