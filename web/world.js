// The world view: the navigation room or the arm task of crates/env, played by keyboard, with
// detectable areas to drag and spec fields to edit. All logic is in the wasm `WorldView`
// (crates/web/src/world.rs); this module puts the view's parts together, draws its state after
// each change and binds its controls. The parts: the shared state (world-session.js), the map
// (world-map.js) with the agent's trails (trails.js), the policy's value map
// (value-overlay.js) and a second agent beside the first (rival.js); the spec table
// (spec-table.js), the trace grid (trace-grid.js) and the status words (world-status.js); the
// input on the map (world-input.js); the agent's policy — the scenario's shipped one
// (agents.js), run on arrival, or the training panel's latest (`siams-policy` events) — chosen
// by world-agents.js and driven by world-driver.js; the arm's 3D view (world-arm.js); and the
// view's part of the page's link (world-link.js). It announces a change of scenario as
// `siams-scenario`, the policy that drives the agent as `siams-agent` (world-agents.js), and
// each state as `siams-world` and `siams-link`.

import { $ } from './dom.js';
import { downloadFile } from './download.js';
import { announce, onPageEvent } from './events.js';
import { readNumber, roundTo } from './fields.js';
import { guard } from './guard.js';
import { Rival } from './rival.js';
import { renderSpecTable } from './spec-table.js';
import { drawTrace } from './trace-grid.js';
import { Trails } from './trails.js';
import { ValueOverlay } from './value-overlay.js';
import { PolicyChoice } from './world-agents.js';
import { ArmViewSlot } from './world-arm.js';
import { PolicyDriver } from './world-driver.js';
import { listenToKeys, listenToMap } from './world-input.js';
import { WorldLink, specFile } from './world-link.js';
import { drawWorldMap, mapTransform } from './world-map.js';
import { MAX_SEED, WorldSession } from './world-session.js';
import { renderStatus, traceNote } from './world-status.js';

/**
 * Starts the world view. `api` is the wasm exports; the playground announces each valid
 * formula with a `siams-formula` event on `window` (detail: the formula's text).
 *
 * @returns {{linkFields(): [string, string][], applyLink(fields: Map<string, string>): string[],
 *   commandLines(): string}} the view's part of the page's link, and its command lines.
 */
export function startWorld(api) {
  const card = new WorldCard(api);
  card.listen();
  window.siamsWorld = card.testHooks();
  card.start();
  const { link } = card;
  return {
    linkFields: () => link.fields(),
    applyLink: (fields) => link.apply(fields),
    commandLines: () => link.commandLines(),
  };
}

/** The world view's card: its parts, how they draw together, and its controls. */
class WorldCard {
  /** @param {any} api the wasm exports. */
  constructor(api) {
    this.map = $('world-map');
    this.camera = $('world-camera');
    this.session = new WorldSession(api, $('world-scenario').value);
    const { session } = this;
    /** The camera's frame at its own size, drawn scaled into the camera canvas. */
    this.frame = document.createElement('canvas');
    [this.frame.width, this.frame.height] = session.state.camera_size;
    this.trails = new Trails(); // the agent's path now and before the last change
    this.rival = new Rival(api); // a second agent on the same map, when one is chosen
    this.values = new ValueOverlay({
      compute: (cells) => guard(() => session.world.value_map(cells)),
      redraw: () => this.drawMap(),
      note: (text) => {
        $('world-value-note').textContent = text;
        $('world-value-note').hidden = !text;
      },
    });
    this.driver = new PolicyDriver(session, this.rival);
    this.agents = new PolicyChoice(session, this.rival, this.driver);
    this.arm = new ArmViewSlot(session);
    this.link = new WorldLink(this);
    session.render = () => this.render();
  }

  // ---- drawing -----------------------------------------------------------------------------

  /** Draws the state after a change: map, camera, trace, status and specs; announces it. */
  render() {
    const { state } = this.session;
    announce('world', { formula: state.formula, status: state.status });
    announce('link');
    this.trails.observe(state);
    guard(() => this.rival.sync(state));
    $('world-rival-status').textContent = this.rival.describe();
    this.values.update(state, this.session.policy);
    this.drawMap();
    this.drawCamera();
    drawTrace($('world-trace'), state.trace);
    $('world-trace-note').textContent = traceNote(state.trace);
    renderStatus(state);
    $('world-paper-ranges').checked = state.paper_ranges;
    $('arm-view-figure').hidden = state.env !== 'arm';
    $('world-keys').textContent = state.key_help;
    this.renderSpecs();
    this.arm.redraw();
  }

  /** Draws the map (see world-map.js). */
  drawMap() {
    drawWorldMap(this.map, this.session.state, { values: this.values, trails: this.trails, rival: this.rival });
    this.map.dataset.trails = String(this.trails.count());
  }

  /** Draws what the agent's camera sees. */
  drawCamera() {
    const pixels = guard(() => this.session.world.camera_rgba());
    if (!pixels) return;
    const [width, height] = this.session.state.camera_size;
    this.frame.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(pixels), width, height), 0, 0);
    const g = this.camera.getContext('2d');
    g.imageSmoothingEnabled = false;
    g.drawImage(this.frame, 0, 0, this.camera.width, this.camera.height);
  }

  /** Shows every spec's values; `force` overwrites the focused field too (after an edit). */
  renderSpecs(force = false) {
    renderSpecTable($('world-specs-body'), this.session.state, force, (proposition, tr) => this.editSpec(proposition, tr));
  }

  /** Sets the spec of `proposition` from the fields of its table row `tr`. */
  editSpec(proposition, tr) {
    const { session } = this;
    const spec = { kind: tr.dataset.kind };
    for (const input of tr.querySelectorAll('input')) {
      const field = input.dataset.field;
      const read = readNumber(input, { name: `${proposition}'s ${field}` });
      if (!read.ok) {
        const now = session.state.areas.find((a) => a.proposition === proposition)?.spec[field];
        session.showError(`${read.message}; it stays ${roundTo(now, 3)}`);
        this.renderSpecs(true);
        return;
      }
      spec[field] = read.value;
    }
    session.apply(session.world.set_spec(proposition, spec));
    // A refused value goes back to the spec in force.
    this.renderSpecs(true);
  }

  // ---- the task and the scenario -------------------------------------------------------------

  /** Shows `scenario`'s world (a fresh one, at its default specs, when `fresh`). */
  useScenario(scenario, { fresh = false } = {}) {
    if (scenario === this.session.state.scenario && !fresh) return;
    if (!this.session.replace(scenario)) return;
    $('world-scenario').value = scenario;
    this.arm.ensure();
    this.agents.attach();
    announce('scenario', scenario);
  }

  /** Has the world follow the formula `source`, in another scenario when only that one has its propositions. */
  setTask(source) {
    const { session } = this;
    session.task = source;
    const note = $('world-task-note');
    let result = session.world.set_formula(source);
    if (!result.ok) {
      const other = session.api.WorldView.scenario_for(source, session.state.scenario);
      if (other && other !== session.state.scenario) {
        this.useScenario(other);
        result = session.world.set_formula(source);
      }
    }
    if (result.ok) {
      note.hidden = true;
      session.apply(result);
    } else {
      note.textContent = `The world keeps its task: ${result.error.message}`;
      note.hidden = false;
      this.render();
    }
  }

  /** Takes the seed field's value, or says why not and puts the seed in force back. */
  changeSeed() {
    const { session } = this;
    const seedInput = $('world-seed');
    const read = readNumber(seedInput, { whole: true, min: 0 });
    if (!read.ok || read.value > MAX_SEED) {
      session.showError(read.ok ? `Seed: ${read.value} is above ${MAX_SEED}` : read.message);
      seedInput.value = String(session.seed);
      return;
    }
    session.seed = read.value;
    session.reset();
  }

  // ---- the controls --------------------------------------------------------------------------

  /** Binds the card's controls, the map and keys, and the page's events. */
  listen() {
    const { session, driver, agents } = this;
    listenToMap(this.map, session);
    listenToKeys($('world'), session, () => driver.stop());
    const on = (id, type, handler) => $(id).addEventListener(type, (event) => guard(() => handler(event)));
    on('world-scenario', 'change', () => {
      this.useScenario($('world-scenario').value);
      if (session.task !== null) this.setTask(session.task);
      else this.render();
    });
    on('world-reset', 'click', () => session.reset());
    on('world-seed', 'change', () => this.changeSeed());
    on('world-autopilot', 'click', () => session.apply(session.world.autopilot()));
    on('world-value-map', 'change', (event) => {
      this.values.setEnabled(event.target.checked, session.state, session.policy);
      this.drawMap();
    });
    on('world-trails-clear', 'click', () => {
      this.trails.clear();
      this.rival.clearTrails();
      this.drawMap();
    });
    on('world-paper-ranges', 'change', (event) => session.apply(session.world.set_paper_ranges(event.target.checked)));
    on('world-rival', 'change', () => agents.attachRival());
    on('world-policy-source', 'change', () => agents.attach());
    on('world-policy-run', 'click', () => driver.toggle());
    on('world-policy-step', 'click', () => driver.step());
    on('world-policy-greedy', 'change', (event) => agents.setGreedy(event.target.checked));
    on('world-specs-download', 'click', () => {
      const file = `${JSON.stringify(specFile(session.state), null, 2)}\n`;
      downloadFile(file, `siams-specs-${session.state.scenario}.json`, 'application/json');
    });
    onPageEvent('formula', (formula) => guard(() => this.setTask(formula)));
    onPageEvent('policy', (bytes) => guard(() => agents.takePanelPolicy(bytes)));
  }

  /** For the browser tests and the curious: the state, the camera's checksum and more. */
  testHooks() {
    const { session, trails, values, rival } = this;
    return {
      state: () => session.state,
      cameraChecksum: () => session.world.camera_checksum(),
      toCanvas: (x, y) => mapTransform(this.map, session.state).toCanvas(x, y),
      /** The map's trails: the path now and the earlier ones, as `[x, y]` floor points. */
      trails: () => ({ current: trails.current, earlier: trails.earlier }),
      /** The value overlay's map now (null while off or not computed yet). */
      valueMap: () => values.map,
      /** The second agent's state and trails, or null when none runs. */
      rival: () => (rival.active() ? { state: rival.state, trails: { current: rival.trails.current, earlier: rival.trails.earlier }, policy: rival.info } : null),
      /** The proposition whose sphere is under CSS pixel (x, y) of the 3D view, or null. */
      pickArm: (x, y) => this.arm.pick(x, y),
      /** The policy driving the agent ({method, obs, scenario}), or null. */
      policy: () => session.policy,
      policyRunning: () => this.driver.running(),
    };
  }

  /** Shows the first episode, and fetches the shipped agent of the scenario shown. */
  start() {
    const { session } = this;
    $('world-seed').value = String(session.seed);
    session.state = session.world.reset(session.seed).state;
    this.render();
    // After the playground's first formula has picked the scenario (app.js sets it right after
    // this returns), so only the agent of the scenario shown is fetched.
    setTimeout(() => guard(() => {
      if (this.agents.attaching !== session.state.scenario) this.agents.attach();
    }), 0);
  }
}
