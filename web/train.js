// The training panel: runs the TrainConfig the form describes (train-form.js) in the training
// worker (train-worker.js, spoken to in protocol.js's messages), follows the run in the live
// charts and the curriculum heatmap (train-charts.js), saves and loads checkpoint files
// (train-checkpoints.js), and hands each new policy to the world view as a `siams-policy`
// event (detail: the checkpoint's bytes). Until a run starts it follows the world view's
// scenario (`siams-scenario` events).

import { $ } from './dom.js';
import { announce, onPageEvent } from './events.js';
import { readNumber } from './fields.js';
import { guard } from './guard.js';
import { FROM_TRAINER, toTrainer } from './protocol.js';
import { TrainCharts, historyPoint } from './train-charts.js';
import { downloadCheckpoint, listenForCheckpointFiles } from './train-checkpoints.js';
import {
  applyFormLink, configFromForm, describeTrainForm, enableForm, followScenarioDefaults,
  followWorkersDefault, formFromConfig, formLinkFields,
} from './train-form.js';

/** @typedef {import('./protocol.js').FromTrainer} FromTrainer */

/**
 * Starts the training panel; `api` is crates/web's wasm exports (the form's fields and defaults).
 *
 * @returns {{linkFields(): [string, string][], applyLink(fields: Map<string, string>): string[]}}
 *   the form's part of the page's link.
 */
export function startTraining(api) {
  describeTrainForm(api);
  const panel = new TrainPanel(api);
  panel.listen();
  window.siamsTrain = panel.testHooks();
  $('train-obs').addEventListener('change', () => guard(followWorkersDefault));
  followScenarioDefaults(api);
  $('train-start').disabled = false;
  panel.render();
  return {
    linkFields: formLinkFields,
    applyLink(fields) {
      const notes = applyFormLink(api, fields);
      panel.renderButtons();
      return notes;
    },
  };
}

/**
 * Sends the training worker `worker` the message `message`, handing it the buffers in `transfer`.
 *
 * @param {Worker} worker
 * @param {import('./protocol.js').ToTrainer} message
 * @param {Transferable[]} [transfer]
 */
function post(worker, message, transfer = []) {
  worker.postMessage(message, transfer);
}

/** The training panel: the run, its worker, and what the panel shows of them. */
class TrainPanel {
  /** @param {any} api the wasm exports. */
  constructor(api) {
    this.api = api;
    /** Whether a checkpoint file is being read by a worker of its own. */
    this.loading = false;
    /** @type {number | undefined} For the browser tests: at most this many helpers (unset: the worker's limit). */
    this.maxHelpers = undefined;
    this.charts = new TrainCharts(
      () => ({ history: this.history, heatmap: this.heatmap }),
      api.success_colours(),
    );
    this.forgetRun();
  }

  /** Forgets the run (its worker is not ended here): the panel knows of none. */
  forgetRun() {
    /** @type {Worker | null} The run's training worker. */
    this.worker = null;
    /** @type {import('./protocol.js').SessionInfo | null} Where the run stands. */
    this.info = null;
    /** @type {import('./protocol.js').Heatmap} */
    this.heatmap = { tasks: [], tests: [] };
    this.running = false;
    /** @type {import('./train-charts.js').HistoryPoint[]} One point per update. */
    this.history = [];
    /** @type {import('./protocol.js').UpdateMetrics | null} The latest update's metrics. */
    this.lastMetrics = null;
    /** Whether a checkpoint asked for is to be downloaded. */
    this.pendingSave = false;
    /** @type {{count: number, reason: string | null}} The run's helper workers (train-worker.js). */
    this.helpers = { count: 0, reason: null };
  }

  // ---- what the panel shows ------------------------------------------------------------------

  /** Shows `message` in the panel's error box; none hides the box. */
  showError(message) {
    const box = $('train-error');
    box.textContent = message ?? '';
    box.hidden = !message;
  }

  /** Shows where the run stands, in words. */
  setStatus(text) {
    $('train-status').textContent = text;
  }

  /** Enables the buttons and the form's fields that apply now. */
  renderButtons() {
    const have = this.info !== null;
    // While a file loads, Start would go to the run it is about to replace.
    $('train-start').disabled = this.running || this.loading;
    $('train-load-button').disabled = this.loading;
    $('train-start').textContent = have ? 'Resume' : 'Start';
    $('train-pause').disabled = !this.running;
    $('train-reset').disabled = !have && !this.worker;
    $('train-save').disabled = !have;
    enableForm(have);
  }

  /** Shows the run's figures: updates, steps, level, test success, speed, backend, losses. */
  renderFacts() {
    const { info, helpers } = this;
    const last = this.history[this.history.length - 1];
    $('train-updates').textContent = String(info?.updates ?? 0);
    $('train-env-steps').textContent = (info?.env_steps ?? 0).toLocaleString('en');
    $('train-level').textContent = info ? `${info.level} of ${info.max_level}` : '–';
    const test = last?.testMean ?? null;
    $('train-test-success').textContent = test === null ? '–' : test.toFixed(3);
    $('train-sps').textContent = last ? Math.round(last.sps).toLocaleString('en') : '–';
    if (info) {
      const workers = helpers.count + 1;
      $('train-backend-label').textContent = info.backend.kind === 'cpu' && info.config.ppo.shards > 1
        ? `${info.backend.label} · ${workers} worker${workers === 1 ? '' : 's'}, ${info.config.ppo.shards} shards`
        : info.backend.label;
      $('train-backend-label').dataset.kind = info.backend.kind;
      const reasons = [info.backend.fallback_reason, helpers.reason && `no helper workers: ${helpers.reason}`];
      $('train-backend-reason').textContent = reasons.filter(Boolean).map((r) => `(${r})`).join(' ');
    }
    const m = this.lastMetrics;
    $('train-losses').textContent = m
      ? `policy ${m.policy_loss.toFixed(4)} · value ${m.value_loss.toFixed(4)} · entropy ${m.entropy.toFixed(3)} · KL ${m.approx_kl.toFixed(4)} · clip ${m.clip_frac.toFixed(3)} · EV ${m.explained_variance === null ? '–' : m.explained_variance.toFixed(3)}`
      : '–';
  }

  /**
   * Brings the panel's buttons and figures up to date, and has the charts drawn when message
   * `m` changes them (no message: always).
   *
   * @param {FromTrainer | null} [m]
   */
  render(m = null) {
    this.renderButtons();
    this.renderFacts();
    if (!m || TrainCharts.due(m)) this.charts.request();
  }

  // ---- the worker's messages -----------------------------------------------------------------

  /**
   * Takes a message of the run's worker, then brings the panel up to date.
   *
   * @param {FromTrainer} m
   */
  onMessage(m) {
    switch (m.type) {
      case FROM_TRAINER.READY:
        this.info = m.info;
        this.heatmap = m.heatmap;
        this.takeHelpers(m.helpers);
        this.setStatus(this.running ? 'training' : `ready (${this.info.updates} updates)`);
        break;
      case FROM_TRAINER.RUNNING:
        this.running = true;
        this.setStatus('training');
        break;
      case FROM_TRAINER.UPDATE:
        this.takeUpdate(m);
        break;
      case FROM_TRAINER.PAUSED:
        this.running = false;
        if (m.info) this.info = m.info;
        if (!$('train-status').textContent.startsWith('done')) this.setStatus(`paused (${this.info?.updates ?? 0} updates)`);
        break;
      case FROM_TRAINER.POLICY:
        announce('policy', m.bytes);
        break;
      case FROM_TRAINER.CHECKPOINT:
        this.takeCheckpoint(m.bytes);
        break;
      case FROM_TRAINER.PANIC:
        this.running = false;
        window.siamsReportPanic?.(m.message);
        break;
      case FROM_TRAINER.ERROR:
        this.takeError(m.message);
        break;
      default:
        break;
    }
    this.render(m);
  }

  /**
   * Takes an update: where the run stands, the heatmap's new columns, the charts' point.
   *
   * @param {import('./protocol.js').UpdateMessage} m
   */
  takeUpdate(m) {
    this.info = m.info;
    this.takeHelpers(m.helpers);
    // Only the heatmap's new columns travel with an update.
    this.heatmap.tests.push(...m.newTests);
    this.history.push(historyPoint(m.metrics));
    this.lastMetrics = m.metrics;
    if (m.done) this.setStatus(`done: the step budget of ${this.info.config.total_steps} is reached`);
  }

  /** Takes a message's `helpers` ({count, reason?}: the run's helper workers), if it has one. */
  takeHelpers(h) {
    if (h) this.helpers = { count: h.count, reason: h.reason ?? null };
  }

  /** Downloads a checkpoint that Save asked for. */
  takeCheckpoint(bytes) {
    if (!this.pendingSave) return;
    this.pendingSave = false;
    downloadCheckpoint(bytes, this.info);
    this.setStatus(this.running ? 'training (checkpoint saved)' : `saved (${this.info?.updates ?? 0} updates)`);
  }

  /** Shows the worker's error; a run that was never made leaves nothing running. */
  takeError(message) {
    this.showError(message);
    if (this.info) return;
    // The run was not created (the trainer refused its config): nothing is left running.
    this.worker?.terminate();
    this.worker = null;
    this.running = false;
    this.setStatus('idle');
  }

  /**
   * A new training worker; its messages go to `handler` until it is adopted.
   *
   * @param {(m: FromTrainer) => void} handler
   */
  newWorker(handler) {
    const w = new Worker(new URL('./train-worker.js', import.meta.url), { type: 'module' });
    w.onmessage = (event) => guard(() => handler(event.data));
    w.onerror = (event) => guard(() => {
      if (w !== this.worker) return;
      this.running = false;
      this.showError(`the training worker failed: ${event.message ?? 'unknown error'}`);
      this.render();
    });
    return w;
  }

  // ---- the buttons ---------------------------------------------------------------------------

  /** Starts a run of the form's config, or resumes the run (with the form's step budget). */
  start() {
    this.showError(null);
    if (this.info) {
      const total = readNumber($('train-total'), { whole: true, min: 1 });
      if (!total.ok) {
        this.showError(total.message);
        return;
      }
      if (total.value !== this.info.config.total_steps) post(this.worker, toTrainer.budget(total.value));
      post(this.worker, toTrainer.run());
    } else {
      // The form is read before a worker exists: a field the run cannot take starts nothing.
      let config;
      try {
        config = configFromForm();
      } catch (e) {
        this.showError(e.message);
        return;
      }
      this.setStatus('starting…');
      this.worker = this.newWorker((m) => this.onMessage(m));
      post(this.worker, toTrainer.create(config, $('train-backend').value, { run: true, maxHelpers: this.maxHelpers }));
    }
    this.running = true;
    this.render();
  }

  /** Pauses the run after the update in progress. */
  pause() {
    if (this.worker) post(this.worker, toTrainer.pause());
    this.setStatus('pausing after this update…');
  }

  /** Asks the worker for a checkpoint to download (after the update in progress). */
  save() {
    if (!this.worker) return;
    this.pendingSave = true;
    this.setStatus(this.running ? 'saving after this update…' : 'saving…');
    post(this.worker, toTrainer.save());
  }

  /** Ends the run and its worker: the panel starts over. */
  reset() {
    if (this.worker) this.worker.terminate();
    this.forgetRun();
    this.showError(null);
    this.setStatus('idle');
    $('train-backend-label').textContent = 'not started';
    $('train-backend-reason').textContent = '';
    this.render();
  }

  /**
   * Loads the checkpoint file `name` (its `bytes`) in a worker of its own: the current run is
   * replaced only once the file has read as a checkpoint, and stays as it was when it does not.
   */
  load(name, bytes) {
    this.showError(null);
    const before = $('train-status').textContent;
    this.setStatus(`loading ${name}…`);
    this.loading = true;
    this.renderButtons();
    const candidate = this.newWorker((m) => {
      if (m.type === FROM_TRAINER.READY || m.type === FROM_TRAINER.ERROR) this.loading = false;
      if (m.type === FROM_TRAINER.READY) {
        this.reset();
        this.worker = candidate;
        this.worker.onmessage = (e) => guard(() => this.onMessage(e.data));
        formFromConfig(m.info.config);
        this.onMessage(m);
      } else if (m.type === FROM_TRAINER.ERROR) {
        candidate.terminate();
        this.showError(`${name} did not load: ${m.message}`);
        this.setStatus(before);
        this.renderButtons();
      }
    });
    post(candidate, toTrainer.resume(bytes, $('train-backend').value, this.maxHelpers), [bytes.buffer]);
  }

  /** Binds the panel's buttons, the heatmap's readout and the scenario's defaults. */
  listen() {
    const { api } = this;
    $('train-start').addEventListener('click', () => guard(() => this.start()));
    $('train-pause').addEventListener('click', () => guard(() => this.pause()));
    $('train-reset').addEventListener('click', () => guard(() => this.reset()));
    $('train-save').addEventListener('click', () => guard(() => this.save()));
    listenForCheckpointFiles((name, bytes) => this.load(name, bytes), (message) => this.showError(message));
    this.charts.listenToHover();
    // Until a run exists, the panel trains for the scenario the world view shows.
    onPageEvent('scenario', (scenario) => guard(() => {
      if (!this.info) $('train-scenario').value = scenario;
      followScenarioDefaults(api);
      this.renderButtons();
    }));
    $('train-scenario').addEventListener('change', () => guard(() => {
      followScenarioDefaults(api);
      this.renderButtons();
    }));
  }

  /** For the browser tests and the curious: where the run stands, and the form's config. */
  testHooks() {
    return {
      state: () => ({
        running: this.running,
        loading: this.loading,
        updates: this.info?.updates ?? 0,
        updatesSeen: this.history.length,
        points: this.history.length,
        backend: this.info?.backend ?? null,
        level: this.info?.level ?? null,
        tests: this.heatmap.tests.length,
        config: this.info?.config ?? null,
        last: this.lastMetrics,
        /** Whether the charts wait to be drawn with what the latest messages brought. */
        chartsPending: this.charts.stale,
        /** The run's helper workers. */
        helpers: this.helpers.count,
      }),
      /** The TrainConfig the form describes now (what Start would send). */
      formConfig: () => configFromForm(),
      /** Runs started from now on get at most `n` helper workers (their shards computed in turn). */
      setMaxHelpers: (n) => {
        this.maxHelpers = n;
      },
    };
  }
}
