// The LTL playground: binds the page's controls to the wasm API of crates/web (`analyze`,
// `Playground`), which Trunk publishes as `window.wasmBindings`. Each valid formula is also
// announced as a `siams-formula` event, which the world view (world.js) takes as its task; the
// world announces where its formula stands as `siams-world` events, which the automaton
// (automaton.js) highlights; the training panel (train.js) runs in a worker and announces each
// policy as `siams-policy`.

import { drawAutomaton } from './automaton.js';
import { startEmbedding } from './embedding.js';
import { guard } from './guard.js';
import { startClassroom } from './classroom.js';
import { renderLessons } from './lessons.js';
import { linkNote, readLink, writeLink } from './link.js';
import { renderTree } from './tree.js';
import { startTraining } from './train.js';
import { startWorld } from './world.js';


/** How often the address follows the page's state at most (ms). */
const LINK_MS = 250;

/** How long typing must pause before the formula is parsed again (ms). */
const DEBOUNCE_MS = 60;

const STATUS_TEXT = {
  true: 'true: the task is accomplished',
  false: 'false: the task can no longer be accomplished',
  pending: 'pending',
};

const $ = (id) => document.getElementById(id);

/** Resolves with the wasm exports once Trunk has initialised the module. */
function bindings() {
  return new Promise((resolve) => {
    if (window.wasmBindings && window.wasmBindings.analyze) {
      resolve(window.wasmBindings);
      return;
    }
    addEventListener('TrunkApplicationStarted', () => resolve(window.wasmBindings), { once: true });
  });
}

function text(id, value) {
  $(id).textContent = value;
}

/** Renders `source` with `[start, end)` (UTF-16 offsets) in a <mark>. */
function renderEcho(source, start, end) {
  const echo = $('error-echo');
  const mark = document.createElement('mark');
  mark.dataset.testid = 'error-highlight';
  if (start === end) {
    // Nothing to wrap (the error is at the end, say): mark the spot.
    mark.className = 'spot';
    mark.textContent = ' ';
    mark.title = 'here';
  } else {
    mark.textContent = source.slice(start, end);
  }
  echo.replaceChildren(source.slice(0, start), mark, source.slice(end));
}

function start(api) {
  const input = $('formula');
  const preset = $('preset');
  const playground = new api.Playground();
  let progressed = null; // the canonical text of the playground's formula
  let timer = 0;
  let automaton = drawAutomaton($('automaton'), null); // the drawn automaton of `progressed`
  let worldFormula = null; // the world's formula now (its `siams-world` events)
  let linkTimer = 0; // a pending write of the link

  // The presets come from crates/web (presentation.rs): formulas from the paper, and one in
  // LTL2Action's prefix form.
  const PRESETS = guard(() => api.presets(), []).map(({ label, formula }) => [label, formula]);
  for (const [label, formula] of PRESETS) {
    const option = document.createElement('option');
    option.value = formula;
    option.textContent = label;
    preset.appendChild(option);
  }

  function showAnalysis(a) {
    text('canonical', a.formula);
    text('prefix', a.prefix ?? `(too large to print: ${a.size} nodes)`);
    const verdict = $('co-safe');
    verdict.textContent = a.co_safe ? 'yes' : 'no';
    verdict.className = `verdict ${a.co_safe ? 'verdict-yes' : 'verdict-no'}`;
    text('co-safe-reason', a.co_safe_reason);
    text('size', `${a.size} node${a.size === 1 ? '' : 's'}`);
    text('depth', `(depth ${a.depth})`);
    text('propositions', a.propositions.length ? a.propositions.join(', ') : 'none');
    renderTree($('tree'), a.tree, a.formula);
    const note = $('tree-note');
    note.hidden = !a.tree_truncated;
    note.textContent = a.tree_truncated
      ? `The tree has ${a.size} nodes: ${countNodes(a.tree)} are drawn, and each … stands for the nodes left out.`
      : '';
  }

  function showError(source, error) {
    const box = $('parse-error');
    const where = error.start_utf16 === error.end_utf16
      ? `at column ${error.column}`
      : `at column ${error.column} (characters ${error.start_utf16 + 1}–${error.end_utf16})`;
    text('error-message', `${error.message} ${where}`);
    renderEcho(source, error.start_utf16, error.end_utf16);
    box.hidden = false;
  }

  function setStale(stale) {
    $('stale-note').hidden = !stale;
    $('analysis').classList.toggle('stale', stale);
  }

  function update() {
    clearTimeout(timer);
    const source = input.value;
    if (source.trim() === '') {
      $('parse-error').hidden = true;
      input.removeAttribute('aria-invalid');
      setStale(progressed !== null);
      return;
    }
    const a = guard(() => api.analyze(source));
    if (!a) return;
    if (!a.ok) {
      showError(source, a.error);
      input.setAttribute('aria-invalid', 'true');
      setStale(progressed !== null);
      return;
    }
    $('parse-error').hidden = true;
    input.removeAttribute('aria-invalid');
    setStale(false);
    showAnalysis(a);
    if (a.formula !== progressed) {
      const set = guard(() => playground.set_formula(source));
      if (set && set.ok) {
        progressed = set.formula;
        renderAutomaton();
        renderProgress();
        dispatchEvent(new CustomEvent('siams-formula', { detail: source }));
      }
    }
    preset.value = PRESETS.some(([, f]) => f === source) ? source : '';
    saveLink();
  }

  /** Writes the page's state into its address, at most every LINK_MS. */
  function saveLink() {
    if (linkTimer) return;
    linkTimer = setTimeout(() => guard(() => {
      linkTimer = 0;
      writeAddress();
    }), LINK_MS);
  }

  /** Puts the page's state into its address now. */
  function writeAddress() {
    const fields = [
      ['f', input.value],
      ...(world?.linkFields() ?? []),
      ...(training?.linkFields() ?? []),
      ...(classroom?.linkFields() ?? []),
    ];
    history.replaceState(null, '', writeLink(fields) || location.pathname);
  }

  function renderProgress() {
    text('progress-start', progressed ?? '');
    const box = $('prop-checkboxes');
    for (const old of box.querySelectorAll('label')) old.remove();
    const props = guard(() => playground.propositions(), []);
    props.forEach((name, i) => {
      const label = document.createElement('label');
      label.className = 'prop';
      const check = document.createElement('input');
      check.type = 'checkbox';
      check.value = name;
      check.id = `prop-${i}`;
      check.dataset.testid = 'prop-toggle';
      check.dataset.prop = name;
      label.append(check, ` ${name}`);
      box.appendChild(label);
    });
    $('no-props').hidden = props.length > 0;
    $('step-error').hidden = true;
    renderNow();
  }

  function renderAutomaton() {
    const view = guard(() => playground.automaton());
    automaton = drawAutomaton($('automaton'), view);
    const note = $('automaton-note');
    note.textContent = view?.note ?? '';
    note.hidden = !view?.note;
  }

  /** Marks the playground's current state and the world's in the automaton. */
  function highlightAutomaton() {
    const now = guard(() => playground.current());
    automaton.highlight({ playground: now?.ok ? now.formula : null, world: worldFormula });
  }

  function renderNow() {
    const now = guard(() => playground.current());
    if (!now || !now.ok) return;
    highlightAutomaton();
    text('progress-formula', now.formula);
    const status = $('progress-status');
    status.textContent = STATUS_TEXT[now.status] ?? now.status;
    status.className = `status status-${now.status}`;
    status.dataset.status = now.status;
    $('step').disabled = now.status !== 'pending';
    const body = $('history-body');
    const rows = (guard(() => playground.history(), []) || []).map((h) => {
      const tr = document.createElement('tr');
      tr.dataset.testid = 'history-row';
      tr.className = `row-${h.status}`;
      const cells = [String(h.step), h.true_props.length ? h.true_props.join(', ') : '∅', h.formula, h.status];
      cells.forEach((c, i) => {
        const td = document.createElement('td');
        if (i === 2) {
          const code = document.createElement('code');
          code.textContent = c;
          td.appendChild(code);
        } else {
          td.textContent = c;
        }
        tr.appendChild(td);
      });
      return tr;
    });
    body.replaceChildren(...rows);
  }

  function step() {
    const checked = [...$('prop-checkboxes').querySelectorAll('input:checked')].map((c) => c.value);
    const r = guard(() => playground.step(checked));
    if (!r) return;
    const error = $('step-error');
    if (!r.ok) {
      error.textContent = r.error.message;
      error.hidden = false;
      return;
    }
    error.hidden = true;
    for (const c of $('prop-checkboxes').querySelectorAll('input:checked')) c.checked = false;
    renderNow();
  }

  input.addEventListener('input', () => {
    $('link-note').hidden = true;
    clearTimeout(timer);
    timer = setTimeout(() => guard(update), DEBOUNCE_MS);
  });
  preset.addEventListener('change', () => {
    if (!preset.value) return;
    input.value = preset.value;
    guard(update);
  });
  $('step').addEventListener('click', () => guard(step));
  $('reset').addEventListener('click', () => guard(() => {
    playground.reset();
    $('step-error').hidden = true;
    renderNow();
  }));

  addEventListener('siams-world', (event) => guard(() => {
    if (event.detail.formula === worldFormula) return;
    worldFormula = event.detail.formula;
    highlightAutomaton();
  }));
  // Before the world view, which announces its first policy (siams-agent) to it.
  guard(() => startEmbedding(api));
  const world = guard(() => startWorld(api));
  const training = guard(() => startTraining(api));
  const classroom = guard(() => startClassroom({ onChange: saveLink }));
  /**
   * Sets the page up from a link's hash: the formula first (it picks the world), then the
   * world's and the form's fields; a note names what could not be used.
   */
  function openLink(hash) {
    const link = readLink(hash);
    input.value = link.fields.get('f') ?? PRESETS[0][1];
    link.fields.delete('f');
    update();
    const notes = [
      ...link.notes,
      ...(guard(() => world?.applyLink(link.fields)) ?? []),
      ...(guard(() => training?.applyLink(link.fields)) ?? []),
      ...(guard(() => classroom?.applyLink(link.fields)) ?? []),
      ...[...link.fields.keys()].map((k) => `${JSON.stringify(k)} is not a field of a siams link`),
    ];
    const note = linkNote(notes);
    $('link-note').textContent = note ?? '';
    $('link-note').hidden = !note;
  }

  input.disabled = false;
  preset.disabled = false;
  openLink(location.hash);
  // A lesson's link (or one pasted into the address bar) sets the page up without a reload.
  // The event's own address, not `location.hash`: the page's pending write of its state into
  // the address (saveLink) may run between the navigation and this event, and would undo it.
  addEventListener('hashchange', (event) => guard(() => openLink(new URL(event.newURL).hash)));
  renderLessons($('lessons'), (lesson) => guard(() => classroom?.openLesson(lesson)));
  addEventListener('siams-link', saveLink);
  for (const id of ['world', 'train']) $(id).addEventListener('change', saveLink);
  /** Shows `text` (to copy by hand where the clipboard is not allowed) and copies it. */
  function share(text, what) {
    const out = $('share-text');
    out.value = text;
    out.hidden = false;
    out.rows = text.split('\n').length;
    navigator.clipboard?.writeText(text).then(
      () => text === out.value && ($('share-status').textContent = `${what} copied.`),
      () => ($('share-status').textContent = `The browser did not allow copying: select the ${what.toLowerCase()} above.`),
    );
  }
  $('copy-link').addEventListener('click', () => guard(() => {
    clearTimeout(linkTimer);
    linkTimer = 0;
    writeAddress();
    share(location.href, 'Link');
  }));
  $('copy-command').addEventListener('click', () => guard(() => share(world.commandLines(), 'Command')));
  $('loading').hidden = true;
  // For the browser tests and the curious: when the page became ready, in ms since navigation.
  window.siamsReadyAt = performance.now();
  window.siamsReady = true;
}

function countNodes(t) {
  let n = 0;
  const stack = [t];
  while (stack.length) {
    const x = stack.pop();
    n += 1;
    stack.push(...(x.children || []));
  }
  return n;
}

bindings().then((api) => guard(() => start(api)));
