// The world view: the navigation room or the arm task of crates/env, played by keyboard, with
// detectable areas to drag and spec fields to edit. All logic is in the wasm `WorldView`
// (crates/web/src/world.rs); this module draws its state and forwards the person's input. It
// draws the agent's trails (trails.js), the policy's value map (value-overlay.js) and a second
// agent beside the first (rival.js), drives the agent with the shipped policy of the scenario (agents.js) — running it on arrival
// — or with the training panel's latest (`siams-policy` events), and announces a change of
// scenario as `siams-scenario` and the policy that drives the agent as `siams-agent`.

import { describePolicy, shippedPolicy } from './agents.js';
import { downloadFile } from './download.js';
import { defaultChoice, readNumber, roundTo } from './fields.js';
import { drawTrace } from './trace-grid.js';
import { guard } from './guard.js';
import { Rival } from './rival.js';
import { renderSpecTable } from './spec-table.js';
import { Trails } from './trails.js';
import { ValueOverlay } from './value-overlay.js';
import { drawWorldMap, mapTransform } from './world-map.js';

const $ = (id) => document.getElementById(id);

/** The running policy's speeds: a step every `ms`, or (`null`) as many as a frame holds. */
const POLICY_SPEEDS = {
  slow: { ms: 500 },
  normal: { ms: 100 },
  fast: { ms: 20 },
  max: { ms: null },
};

/** How often the running policy's loop looks at the clock (ms). */
const TICK_MS = 16;

/** How long one frame of the fastest speed steps before it draws (ms). */
const FRAME_BUDGET_MS = 12;

/** The largest episode seed the seed field takes (its `max`). */
const MAX_SEED = 0xffffffff;

const STATUS_TEXT = {
  pending: 'pending',
  true: 'accomplished',
  false: 'violated',
};

/**
 * Starts the world view. `api` is the wasm exports; the playground announces each valid
 * formula with a `siams-formula` event on `window` (detail: the formula's text).
 */
export function startWorld(api) {
  const map = $('world-map');
  const camera = $('world-camera');
  const scenarioSelect = $('world-scenario');
  const seedInput = $('world-seed');
  let world = new api.WorldView(scenarioSelect.value);
  let state = world.state().state;
  let task = null; // the formula text the world was last asked to follow
  let drag = null; // {proposition, rim} while a disc is being dragged
  let arm = null; // the 3D view, once attached
  let armPending = null;
  let panelBytes = null; // the latest checkpoint from the training panel
  let panelSeen = false; // whether the panel has sent a policy yet (the first one takes over)
  let policyInfo = null; // what the view's policy is ({method, obs, scenario, …}), if it fits
  // Whether the next policy to attach is to start running: on arrival (unless a test turns
  // it off), and after a link that says `run=1`.
  let runWhenAttached = window.siamsAutoplay !== false;
  let attaching = null; // the scenario whose shipped agent was last asked for
  let lastPolicyStep = 0; // when the running policy last stepped (performance.now())
  let policyTimer = null; // the Run-policy loop, while running
  let seed = 1; // the episode seed in force (the seed field's last valid value)
  const trails = new Trails(); // the agent's path now and before the last change
  const rival = new Rival(api); // a second agent on the same map, when one is chosen
  let policySerial = 0; // counts the policies attached, so the value map knows a new one
  const values = new ValueOverlay({
    compute: (cells) => guard(() => world.value_map(cells)),
    redraw: () => drawMap(),
    note: (text) => {
      $('world-value-note').textContent = text;
      $('world-value-note').hidden = !text;
    },
  });

  const frame = document.createElement('canvas');
  [frame.width, frame.height] = state.camera_size;

  function showError(message) {
    const box = $('world-error');
    box.textContent = message ?? '';
    box.hidden = !message;
  }

  /** Applies a `{ok, state}` / `{ok, error}` result; returns whether it was ok. */
  function apply(result) {
    if (!result) return false;
    if (!result.ok) {
      showError(result.error.message);
      render();
      return false;
    }
    showError(null);
    state = result.state;
    render();
    return true;
  }

  // ---- the map -------------------------------------------------------------------------

  /** The map's floor transform now (see world-map.js). */
  const transform = () => mapTransform(map, state);

  function drawMap() {
    drawWorldMap(map, state, { values, trails, rival });
    map.dataset.trails = String(trails.count());
  }

  function drawCamera() {
    const pixels = guard(() => world.camera_rgba());
    if (!pixels) return;
    frame.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(pixels), ...state.camera_size), 0, 0);
    const g = camera.getContext('2d');
    g.imageSmoothingEnabled = false;
    g.drawImage(frame, 0, 0, camera.width, camera.height);
  }

  // ---- status and spec fields -------------------------------------------------------------

  function renderStatus() {
    $('world-task').textContent = state.task;
    $('world-formula').textContent = state.formula;
    const status = $('world-status');
    status.textContent = STATUS_TEXT[state.status] ?? state.status;
    status.className = `status status-${state.status}`;
    status.dataset.status = state.status;
    $('world-steps').textContent = `${state.steps} / ${state.max_steps}`;
    $('world-reward').textContent = state.reward === null ? '–' : state.reward.toFixed(2);
    $('world-return').textContent = state.episode_return.toFixed(2);
    $('world-symbols').textContent = state.symbols.length ? state.symbols.join(', ') : '∅';
    $('world-next').textContent = state.next ?? 'none';
    const outcome = $('world-outcome');
    outcome.hidden = !state.done;
    if (state.done) {
      const how = state.status === 'true'
        ? `Success: the task is accomplished in ${state.steps} steps`
        : state.status === 'false'
          ? `The task was violated after ${state.steps} steps`
          : `Time is up after ${state.steps} steps`;
      outcome.textContent = `${how} (return ${state.episode_return.toFixed(2)}). Press Reset to play again.`;
      outcome.className = `banner ${state.status === 'true' ? 'banner-success' : 'banner-error'}`;
      outcome.dataset.status = state.status;
    }
    $('world-paper-ranges').checked = state.paper_ranges;
    $('arm-view-figure').hidden = state.env !== 'arm';
    $('world-keys').textContent = state.key_help;
  }

  /** Shows every spec's values; `force` overwrites the focused field too (after an edit). */
  function renderSpecs(force = false) {
    renderSpecTable($('world-specs-body'), state, force, editSpec);
  }

  function editSpec(proposition, tr) {
    const spec = { kind: tr.dataset.kind };
    for (const input of tr.querySelectorAll('input')) {
      const field = input.dataset.field;
      const read = readNumber(input, { name: `${proposition}'s ${field}` });
      if (!read.ok) {
        const now = state.areas.find((a) => a.proposition === proposition)?.spec[field];
        showError(`${read.message}; it stays ${roundTo(now, 3)}`);
        renderSpecs(true);
        return;
      }
      spec[field] = read.value;
    }
    apply(world.set_spec(proposition, spec));
    // A refused value goes back to the spec in force.
    renderSpecs(true);
  }

  function render() {
    dispatchEvent(new CustomEvent('siams-world', { detail: { formula: state.formula, status: state.status } }));
    dispatchEvent(new CustomEvent('siams-link'));
    trails.observe(state);
    guard(() => rival.sync(state));
    $('world-rival-status').textContent = rival.describe(STATUS_TEXT);
    values.update(state, policyInfo);
    drawMap();
    drawCamera();
    drawTrace($('world-trace'), state.trace);
    const left = state.trace.rows_left_out;
    $('world-trace-note').textContent = `${state.trace.steps} steps${state.trace.first_step ? `, the latest ${state.trace.steps - state.trace.first_step} shown` : ''}${left ? `; ${left} smaller subformula${left === 1 ? '' : 's'} left out` : ''}.`;
    renderStatus();
    renderSpecs();
    if (arm) guard(() => arm.redraw());
  }

  // ---- the task, the scenario and the 3D view --------------------------------------------------

  /** Shows `scenario`'s world (a fresh one, at its default specs, when `fresh`). */
  function useScenario(scenario, { fresh = false } = {}) {
    if (scenario === state.scenario && !fresh) return;
    const next = guard(() => new api.WorldView(scenario));
    if (!next) return;
    world.free();
    world = next;
    scenarioSelect.value = scenario;
    state = world.reset(seed).state;
    ensureArmView();
    attachPolicy();
    dispatchEvent(new CustomEvent('siams-scenario', { detail: scenario }));
  }

  // ---- the policy ------------------------------------------------------------------------

  /** The policy source the select shows: `shipped` or `panel`. */
  const policySource = () => $('world-policy-source').value;

  function showPolicy(label, about = '') {
    $('world-policy').textContent = label;
    $('world-policy-about').textContent = about;
  }

  /** Gives the second agent the chosen source's policy (none, the shipped one, the panel's). */
  function attachRival() {
    const source = $('world-rival').value;
    const scenario = state.scenario;
    // Nothing to change: no redraw (an extra one as the page starts, with the arm's WebGPU
    // view coming up, made headless SwiftShader drop the training worker's WebGPU device).
    if (source === 'none' && rival.bytes === null) return;
    if (source === 'none') rival.setPolicy(null, '');
    else if (source === 'panel') rival.setPolicy(panelBytes, 'from the training panel');
    else {
      rival.setPolicy(null, '');
      shippedPolicy(scenario, 'rivals').then(
        (bytes) => guard(() => {
          if ($('world-rival').value !== 'shipped' || state.scenario !== scenario) return;
          if (bytes) rival.setPolicy(bytes, 'shipped');
          $('world-rival-note').textContent = bytes ? '' : `No second agent is shipped for ${scenario}.`;
          render();
        }),
        (err) => guard(() => { $('world-rival-note').textContent = `The second agent did not load: ${err.message}`; }),
      );
    }
    $('world-rival-note').textContent = source === 'panel' && !panelBytes
      ? 'None from the panel yet: train one below.' : '';
    render();
  }

  /** Gives the current view the chosen source's policy; shows what it is, or why not. */
  function attachPolicy() {
    attachRival();
    if (policySource() === 'panel') {
      if (panelBytes) usePolicy(panelBytes, 'from the training panel');
      else noPolicy('none from the panel yet: train one below, or load a checkpoint');
      return;
    }
    const scenario = state.scenario;
    attaching = scenario;
    noPolicy('loading the shipped agent…');
    shippedPolicy(scenario).then(
      (bytes) => guard(() => {
        // The scenario or the source may have changed while the file came.
        if (policySource() !== 'shipped' || state.scenario !== scenario) return;
        if (!bytes) {
          noPolicy(`no agent is shipped for ${scenario}: train one below`);
          return;
        }
        usePolicy(bytes, 'shipped');
        if (policyInfo && runWhenAttached) {
          runWhenAttached = false;
          if (policyTimer === null) runPolicy();
        }
      }),
      (err) => guard(() => noPolicy(`the shipped agent did not load: ${err.message}`)),
    );
  }

  function usePolicy(bytes, origin) {
    const result = world.set_policy(bytes, seed);
    policyInfo = result.ok ? { ...result, serial: (policySerial += 1) } : null;
    if (result.ok) {
      const { label, about } = describePolicy(result, origin);
      showPolicy(label, about);
      announceAgent({ bytes, label: `${label} (${result.scenario})` });
    } else {
      showPolicy(`does not fit this world: ${result.error.message}`);
      announceAgent(null);
    }
    world.set_policy_greedy($('world-policy-greedy').checked);
    rival.setGreedy($('world-policy-greedy').checked);
    if (!policyInfo) stopPolicy();
    renderPolicyButtons();
  }

  /** Tells the page (the Fig. 6 card) which policy drives the agent: `{bytes, label}` or null. */
  function announceAgent(agent) {
    dispatchEvent(new CustomEvent('siams-agent', { detail: agent }));
  }

  function noPolicy(label) {
    policyInfo = null;
    announceAgent(null);
    showPolicy(label);
    stopPolicy();
  }

  function renderPolicyButtons() {
    $('world-policy-run').disabled = !policyInfo;
    $('world-policy-step').disabled = !policyInfo || policyTimer !== null;
    $('world-policy-run').textContent = policyTimer === null ? 'Run policy' : 'Stop policy';
  }

  /**
   * One step of the view's policy and of the second agent's, each while its episode runs:
   * the view's result (`current` unchanged when only the second agent moved).
   */
  function stepBoth(current) {
    rival.step();
    return current.done ? { ok: true, state: current } : world.policy_step();
  }

  /** Whether the episode is over for the view's agent and the second one. */
  const bothDone = (current) => current.done && rival.done();

  /** One policy step; at the episode's end, a fresh episode after a pause while running. */
  function policyStep() {
    if (bothDone(state)) {
      if (policyTimer !== null) apply(world.reset(seed));
      return;
    }
    apply(stepBoth(state));
  }

  function stopPolicy() {
    if (policyTimer !== null) clearInterval(policyTimer);
    policyTimer = null;
    renderPolicyButtons();
  }

  /**
   * Runs the policy at the speed the select says (dragging an area meanwhile changes what it
   * aims for): a step every `ms`, or at `max` as many steps as fit in a frame's budget with
   * one drawing per frame. At an episode's end the outcome shows for a second, then a fresh
   * episode starts.
   */
  function runPolicy() {
    if (policyTimer !== null) {
      stopPolicy();
      return;
    }
    let endedAt = null;
    const tick = () => guard(() => {
      if (bothDone(state)) {
        endedAt ??= performance.now();
        if (performance.now() - endedAt < 1000) return;
        endedAt = null;
        apply(world.reset(seed));
        return;
      }
      const speed = POLICY_SPEEDS[$('world-policy-speed').value] ?? POLICY_SPEEDS.normal;
      if (speed.ms !== null && performance.now() - lastPolicyStep < speed.ms) return;
      lastPolicyStep = performance.now();
      if (speed.ms !== null) {
        apply(stepBoth(state));
        return;
      }
      // As fast as possible: steps without drawing until the frame's budget is spent.
      let last = { ok: true, state };
      const until = performance.now() + FRAME_BUDGET_MS;
      do {
        last = stepBoth(last.state);
      } while (last.ok && !bothDone(last.state) && performance.now() < until);
      apply(last);
    });
    policyTimer = setInterval(tick, TICK_MS);
    renderPolicyButtons();
  }

  function setTask(source) {
    task = source;
    const note = $('world-task-note');
    let result = world.set_formula(source);
    if (!result.ok) {
      const other = api.WorldView.scenario_for(source, state.scenario);
      if (other && other !== state.scenario) {
        useScenario(other);
        result = world.set_formula(source);
      }
    }
    if (result.ok) {
      note.hidden = true;
      apply(result);
    } else {
      note.textContent = `The world keeps its task: ${result.error.message}`;
      note.hidden = false;
      render();
    }
  }

  function ensureArmView() {
    if (state.env !== 'arm' || arm || armPending) return;
    const canvas = $('arm-view');
    const label = $('arm-view-backend');
    label.textContent = 'starting…';
    // Loaded on demand, so the rest of the page works even where the 3D view cannot.
    armPending = import('./view3d.js')
      .then(({ attachArmView }) => attachArmView(canvas, api, () => world, (proposition, spec) => {
        guard(() => apply(world.set_spec(proposition, { kind: 'cone', ...spec })));
      }))
      .then((view) => {
        arm = view;
        label.textContent = view.backend;
        canvas.dataset.backend = view.backend;
        guard(() => arm.redraw());
      })
      .catch((err) => {
        label.textContent = `unavailable: ${err?.message ?? err}`;
        canvas.dataset.backend = 'none';
      });
  }

  /** Takes the seed field's value, or says why not and puts the seed in force back. */
  function changeSeed() {
    const read = readNumber(seedInput, { whole: true, min: 0 });
    if (!read.ok || read.value > MAX_SEED) {
      showError(read.ok ? `Seed: ${read.value} is above ${MAX_SEED}` : read.message);
      seedInput.value = String(seed);
      return;
    }
    seed = read.value;
    apply(world.reset(seed));
  }

  // ---- input ------------------------------------------------------------------------

  function floorPoint(event) {
    const rect = map.getBoundingClientRect();
    const cx = ((event.clientX - rect.left) / rect.width) * map.width;
    const cy = ((event.clientY - rect.top) / rect.height) * map.height;
    return transform().toWorld(cx, cy);
  }

  map.addEventListener('pointerdown', (event) => guard(() => {
    map.focus();
    const [x, y] = floorPoint(event);
    const grabbed = world.grab(x, y);
    if (!grabbed) return;
    drag = grabbed;
    map.setPointerCapture(event.pointerId);
    map.classList.add('dragging');
    event.preventDefault();
  }));
  map.addEventListener('pointermove', (event) => guard(() => {
    if (!drag) {
      const [x, y] = floorPoint(event);
      map.style.cursor = world.grab(x, y) ? 'grab' : 'default';
      return;
    }
    const [x, y] = floorPoint(event);
    apply(drag.rim ? world.drag_rim(drag.proposition, x, y) : world.drag_area(drag.proposition, x, y));
  }));
  const endDrag = () => {
    drag = null;
    map.classList.remove('dragging');
  };
  map.addEventListener('pointerup', endDrag);
  map.addEventListener('pointercancel', endDrag);

  $('world').addEventListener('keydown', (event) => guard(() => {
    if (event.target instanceof HTMLInputElement || event.target instanceof HTMLSelectElement) return;
    if (event.altKey || event.ctrlKey || event.metaKey || !world.handles_key(event.key)) return;
    event.preventDefault();
    // Driving by hand takes the agent over from the policy.
    stopPolicy();
    apply(world.key(event.key));
  }));

  scenarioSelect.addEventListener('change', () => guard(() => {
    useScenario(scenarioSelect.value);
    if (task !== null) setTask(task);
    else render();
  }));
  $('world-reset').addEventListener('click', () => guard(() => apply(world.reset(seed))));
  seedInput.addEventListener('change', () => guard(changeSeed));
  $('world-autopilot').addEventListener('click', () => guard(() => apply(world.autopilot())));
  $('world-value-map').addEventListener('change', (event) => guard(() => {
    values.setEnabled(event.target.checked, state, policyInfo);
    drawMap();
  }));
  $('world-trails-clear').addEventListener('click', () => guard(() => {
    trails.clear();
    rival.clearTrails();
    drawMap();
  }));
  $('world-paper-ranges').addEventListener('change', (event) => guard(() => {
    apply(world.set_paper_ranges(event.target.checked));
  }));
  addEventListener('siams-formula', (event) => guard(() => setTask(event.detail)));
  addEventListener('siams-policy', (event) => guard(() => {
    panelBytes = event.detail;
    // The panel's first policy takes over the agent; afterwards the select decides.
    if (!panelSeen) $('world-policy-source').value = 'panel';
    panelSeen = true;
    if (policySource() === 'panel') attachPolicy();
    else if ($('world-rival').value === 'panel') attachRival();
  }));
  $('world-rival').addEventListener('change', () => guard(attachRival));
  $('world-policy-source').addEventListener('change', () => guard(attachPolicy));
  $('world-policy-run').addEventListener('click', () => guard(runPolicy));
  $('world-policy-step').addEventListener('click', () => guard(policyStep));
  $('world-policy-greedy').addEventListener('change', (event) => guard(() => {
    world.set_policy_greedy(event.target.checked);
    rival.setGreedy(event.target.checked);
  }));

  // For the browser tests and the curious: the state and the camera's checksum.
  window.siamsWorld = {
    state: () => state,
    cameraChecksum: () => world.camera_checksum(),
    toCanvas: (x, y) => transform().toCanvas(x, y),
    /** The map's trails: the path now and the earlier ones, as `[x, y]` floor points. */
    trails: () => ({ current: trails.current, earlier: trails.earlier }),
    /** The value overlay's map now (null while off or not computed yet). */
    valueMap: () => values.map,
    /** The second agent's state and trails, or null when none runs. */
    rival: () => (rival.active() ? { state: rival.state, trails: { current: rival.trails.current, earlier: rival.trails.earlier }, policy: rival.info } : null),
    /** The proposition whose sphere is under CSS pixel (x, y) of the 3D view, or null. */
    pickArm: (x, y) => (arm ? arm.view.pick(world, x, y) ?? null : null),
    /** The policy driving the agent ({method, obs, scenario}), or null. */
    policy: () => policyInfo,
    policyRunning: () => policyTimer !== null,
  };
  seedInput.value = String(seed);
  state = world.reset(seed).state;
  render();
  // After the playground's first formula has picked the scenario (app.js sets it right after
  // this returns), so only the agent of the scenario shown is fetched.
  setTimeout(() => guard(() => {
    if (attaching !== state.scenario) attachPolicy();
  }), 0);

  // ---- the link ------------------------------------------------------------------------

  /** The world's part of the page's link (see link.js): scenario, seed, agent and specs. */
  function linkFields() {
    const fields = [['s', state.scenario], ['seed', String(seed)]];
    if (policySource() !== 'shipped') fields.push(['agent', policySource()]);
    if ($('world-rival').value !== 'none') fields.push(['beside', $('world-rival').value]);
    if ($('world-policy-speed').value !== 'normal') fields.push(['speed', $('world-policy-speed').value]);
    if ($('world-policy-greedy').checked) fields.push(['greedy', '1']);
    if (policyTimer !== null) fields.push(['run', '1']);
    for (const a of state.areas) {
      const values = a.fields.map(({ name }) => String(shortestF32(a.spec[name])));
      fields.push([`spec.${a.proposition}`, values.join(',')]);
    }
    return fields;
  }

  /**
   * Puts what a link of the world can name back at the page's defaults (the seed, the agent's
   * source, speed and greedy choice): a link leaves out what was at its default when it was
   * made, so a lesson's link after another lesson starts from those. (Whether the agent runs
   * stays the page's own choice on arrival.)
   */
  function resetLinkFields() {
    seed = Number(seedInput.defaultValue);
    seedInput.value = seedInput.defaultValue;
    for (const id of ['world-policy-source', 'world-policy-speed', 'world-rival']) $(id).value = defaultChoice($(id));
    $('world-policy-greedy').checked = $('world-policy-greedy').defaultChecked;
  }

  /** Takes the world's fields of a link (deleting them from `fields`); notes what it could not. */
  function applyLink(fields) {
    const notes = [];
    const take = (key) => {
      const value = fields.get(key);
      fields.delete(key);
      return value;
    };
    // A link with a scenario sets the world up afresh: what the link does not say is at its
    // default, as it was when the link was made.
    const scenario = take('s');
    if (scenario !== undefined) {
      if (![...scenarioSelect.options].some((o) => o.value === scenario)) {
        notes.push(`s = ${JSON.stringify(scenario)} is not a scenario (nav1, nav2, arm)`);
      } else {
        stopPolicy();
        resetLinkFields();
        useScenario(scenario, { fresh: true });
        if (task !== null) setTask(task);
        if (state.scenario !== scenario) notes.push(`s = ${scenario} does not have the formula's propositions`);
      }
    }
    const run = take('run');
    if (run !== undefined) runWhenAttached = run === '1';
    const seedText = take('seed');
    if (seedText !== undefined) {
      const n = Number(seedText);
      if (seedText.trim() !== '' && Number.isInteger(n) && n >= 0 && n <= MAX_SEED) {
        seed = n;
        seedInput.value = String(n);
        apply(world.reset(seed));
      } else {
        notes.push(`seed = ${JSON.stringify(seedText)} is not a whole number in [0, ${MAX_SEED}]`);
      }
    }
    for (const [key, options] of [['agent', 'world-policy-source'], ['speed', 'world-policy-speed'], ['beside', 'world-rival']]) {
      const value = take(key);
      if (value === undefined) continue;
      const select = $(options);
      if ([...select.options].some((o) => o.value === value)) select.value = value;
      else notes.push(`${key} = ${JSON.stringify(value)} is not one of ${[...select.options].map((o) => o.value).join(', ')}`);
    }
    const greedy = take('greedy');
    if (greedy !== undefined) {
      $('world-policy-greedy').checked = greedy === '1';
      world.set_policy_greedy(greedy === '1');
      rival.setGreedy(greedy === '1');
    }
    for (const key of [...fields.keys()].filter((k) => k.startsWith('spec.'))) {
      const text = take(key);
      const proposition = key.slice('spec.'.length);
      const area = state.areas.find((a) => a.proposition === proposition);
      if (!area) {
        notes.push(`${key}: ${proposition} is not a proposition of ${state.scenario}`);
        continue;
      }
      const names = area.fields.map(({ name }) => name);
      const values = text.split(',').map((v) => (v.trim() === '' ? NaN : Number(v)));
      if (values.length !== names.length) {
        notes.push(`${key} = ${text}: a ${area.spec.kind} spec has ${names.length} values (${names.join(', ')})`);
        continue;
      }
      const spec = { kind: area.spec.kind };
      names.forEach((name, i) => { spec[name] = values[i]; });
      const result = world.set_spec(proposition, spec);
      if (result.ok) apply(result);
      else notes.push(`${key} = ${text}: ${result.error.message}`);
    }
    attachPolicy();
    renderSpecs(true);
    return notes;
  }

  /**
   * The command lines that run this world natively: `siams eval` of the shipped agent on the
   * task with every spec fixed as the page shows it, and `siams env render` of the top view.
   */
  function commandLines() {
    const specs = linkFields()
      .filter(([key]) => key.startsWith('spec.'))
      .map(([key, values]) => `--spec ${key.slice('spec.'.length)}=${values}`)
      .join(' ');
    const taskText = shellQuote(state.task);
    return [
      `siams eval --checkpoint web/policies/${state.scenario}.bin --tasks ${taskText} ${specs} --episodes 100 --seed ${seed}`,
      `siams env render --scenario ${state.scenario} --seed ${seed} --formula ${taskText} ${specs} --view top --out world.png`,
    ].join('\n');
  }

  /** The specs as the CLI's `--specs FILE` reads them: `{scenario, specs: {PROP: spec}}`. */
  function specFile() {
    const specs = Object.fromEntries(state.areas.map((a) => [a.proposition, a.spec]));
    return { scenario: state.scenario, specs };
  }

  $('world-specs-download').addEventListener('click', () => guard(() => {
    downloadFile(`${JSON.stringify(specFile(), null, 2)}\n`, `siams-specs-${state.scenario}.json`, 'application/json');
  }));

  return { linkFields, applyLink, commandLines };
}

/** The shortest decimal that reads back as the same 32-bit float as `x` (specs are f32). */
function shortestF32(x) {
  for (let digits = 1; digits < 9; digits += 1) {
    const y = Number(x.toPrecision(digits));
    if (Math.fround(y) === Math.fround(x)) return y;
  }
  return Number(x.toPrecision(9));
}

/** `s` quoted for a POSIX shell. */
function shellQuote(s) {
  return `'${s.replaceAll("'", "'\\''")}'`;
}
