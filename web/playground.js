// The LTL playground: the formula field and its presets (crates/web's: formulas from the paper,
// and one in LTL2Action's prefix form), the formula parsed as you type — formula-analysis.js
// shows what it is, or where it does not parse — and progressed step by step
// (progression.js). Each valid formula is announced as a `siams-formula` event, which the
// world view (world.js) takes as its task.

import { $ } from './dom.js';
import { announce } from './events.js';
import { showAnalysis, showParseError } from './formula-analysis.js';
import { guard } from './guard.js';
import { Progression } from './progression.js';

/** How long typing must pause before the formula is parsed again (ms). */
const DEBOUNCE_MS = 60;

/**
 * Starts the playground; `api` is the wasm exports, and `onChange()` runs after each formula
 * the field is parsed with (the page writes its address then).
 *
 * @param {any} api
 * @param {{onChange: () => void}} options
 * @returns {{formula(): string, show(text?: string): void, enable(): void}} the field's
 *   formula; `show` puts a formula (none: the first preset) in the field and parses it now,
 *   and `enable` lets the person type.
 */
export function startPlayground(api, { onChange }) {
  const input = $('formula');
  const preset = $('preset');
  const progression = new Progression(api);
  let timer = 0; // the pending parse while typing

  /** @type {[string, string][]} The presets: [label, formula]. */
  const presets = guard(() => api.presets(), []).map(({ label, formula }) => [label, formula]);
  for (const [label, formula] of presets) {
    const option = document.createElement('option');
    option.value = formula;
    option.textContent = label;
    preset.appendChild(option);
  }

  /** Marks the analysis as that of an earlier formula (the field's does not parse). */
  function setStale(stale) {
    $('stale-note').hidden = !stale;
    $('analysis').classList.toggle('stale', stale);
  }

  /** Parses the field's formula and shows it; a new valid one is progressed and announced. */
  function update() {
    clearTimeout(timer);
    const source = input.value;
    if (source.trim() === '') {
      $('parse-error').hidden = true;
      input.removeAttribute('aria-invalid');
      setStale(progression.formula !== null);
      return;
    }
    const a = guard(() => api.analyze(source));
    if (!a) return;
    if (!a.ok) {
      showParseError(source, a.error);
      input.setAttribute('aria-invalid', 'true');
      setStale(progression.formula !== null);
      return;
    }
    $('parse-error').hidden = true;
    input.removeAttribute('aria-invalid');
    setStale(false);
    showAnalysis(a);
    if (a.formula !== progression.formula && progression.set(source)) {
      announce('formula', source);
    }
    preset.value = presets.some(([, f]) => f === source) ? source : '';
    onChange();
  }

  input.addEventListener('input', () => {
    // The note on the link that set the formula up goes once the formula is edited.
    $('link-note').hidden = true;
    clearTimeout(timer);
    timer = setTimeout(() => guard(update), DEBOUNCE_MS);
  });
  preset.addEventListener('change', () => {
    if (!preset.value) return;
    input.value = preset.value;
    guard(update);
  });
  progression.listen();

  return {
    formula: () => input.value,
    show(text) {
      input.value = text ?? presets[0][1];
      update();
    },
    enable() {
      input.disabled = false;
      preset.disabled = false;
    },
  };
}
