// The training panel's form: the TrainConfig it describes — its fields, their config paths and
// its selects' options are crates/web's (`train_form_fields`), as are its defaults for the
// scenario (`train_form_defaults`; the page's own for the workers field) —, a loaded run's
// configuration put back into it, which of its fields a run in progress still takes, and its
// part of the page's link (`train.NAME` for the control `train-NAME`).

import { $ } from './dom.js';
import { defaultChoice, readNumber, shortestF32 } from './fields.js';

/**
 * A control of the form that sets a TrainConfig field, as crates/web describes it
 * (`train_form_fields`, crates/web/src/train_form.rs): its path in the config, what it takes
 * (a select's options are the config's values with their labels), whether it may stay empty
 * (the trainer then uses the scenario's default) and the one scenario it applies to.
 *
 * @typedef {{control: string, path: string[], value: {kind: 'whole' | 'real' | 'choice',
 *   options?: {value: string, label: string}[]}, optional: boolean, scenario: string | null}}
 *   FormField
 */

/** @type {FormField[]} The form's fields, crates/web's: set by describeTrainForm. */
let FIELDS = [];

/** The field of the control `id`, if it sets a config field. */
const fieldOf = (id) => FIELDS.find((f) => f.control === id);

/**
 * Takes the form's fields from crates/web and fills its selects with their options (the
 * scenario select is scenarios.js's). Called once, before the form is read or written.
 *
 * @param {any} api the wasm exports.
 */
export function describeTrainForm(api) {
  FIELDS = api.train_form_fields();
  for (const { control, value } of FIELDS) {
    if (value.kind !== 'choice') continue;
    $(control).replaceChildren(...value.options.map((o) => new Option(o.label, o.value)));
  }
}

/**
 * The CPU workers a pixel run gets unless the form says otherwise: one per core (the training
 * worker and its helpers, web/shard-worker.js), at most four. Each minibatch is split into as
 * many shards (`ppo.shards`). A `state` run gets one: its small products cost nearly as much
 * for half a minibatch as for a whole one, so a helper gained nothing there (measured:
 * docs/results/bench/page-workers-2026-12-21).
 */
const PIXEL_WORKERS = Math.max(1, Math.min(navigator.hardwareConcurrency || 1, 4));

/** Form fields a run in progress still takes: its step budget, and how often it is drawn. */
const CHANGEABLE = new Set(['train-total', 'train-draw-every']);

/** The field whose default is the page's own, not the config's (followWorkersDefault). */
const PAGE_DEFAULT = new Set(['train-workers']);

/** Whether the form control `id` applies to `scenario` (disabled, and not sent, elsewhere). */
const appliesTo = (id, scenario) => (fieldOf(id)?.scenario ?? scenario) === scenario;

/** The form's controls: its selects and fields. */
const formControls = () => [.../** @type {NodeListOf<HTMLSelectElement | HTMLInputElement>} */ (
  document.querySelectorAll('#train-form select, #train-form input'))];

/** The value at `path` in `config` (undefined where it has none). */
function valueAt(config, path) {
  let at = config;
  for (const key of path) at = at?.[key];
  return at;
}

/**
 * The TrainConfig the form describes; throws a message naming a field that does not hold a
 * non-negative number (a whole one where the config needs one). Upper bounds are the trainer's
 * to check: its error names the config field and its limit.
 *
 * @returns {import('./protocol.js').TrainConfig}
 */
export function configFromForm() {
  const scenario = $('train-scenario').value;
  /** @type {any} */
  const config = { scenario, ppo: {}, test: {} };
  for (const { control, path, value, optional } of FIELDS) {
    if (!appliesTo(control, scenario)) continue;
    const input = $(control);
    let read;
    if (value.kind === 'choice') {
      read = input.value;
    } else {
      // An empty optional field leaves the scenario's default to the trainer.
      if (optional && input.value.trim() === '' && !input.validity.badInput) continue;
      const number = readNumber(input, { whole: value.kind === 'whole', min: 0 });
      if (!number.ok) throw new Error(number.message);
      read = number.value;
    }
    let at = config;
    for (const key of path.slice(0, -1)) at = at[key] ??= {};
    at[path[path.length - 1]] = read;
  }
  return config;
}

/**
 * Puts a run's configuration back into the form (after loading a checkpoint).
 *
 * @param {import('./protocol.js').TrainConfig} config
 */
export function formFromConfig(config) {
  $('train-scenario').value = config.scenario;
  for (const { control, path, value } of FIELDS) {
    const at = valueAt(config, path);
    // A config without a choice's field has its default, the first option (the arm's σ head).
    if (value.kind === 'choice') $(control).value = at ?? value.options[0].value;
    else if (at !== undefined) $(control).value = String(at);
  }
}

/** The workers field's default for the chosen observation; its value follows while untouched. */
export function followWorkersDefault() {
  const field = $('train-workers');
  const untouched = field.value === field.defaultValue;
  field.defaultValue = String($('train-obs').value === 'pixels' ? PIXEL_WORKERS : 1);
  if (untouched) field.value = field.defaultValue;
}

/**
 * Makes the form's defaults those of a run of the chosen scenario, as crates/web describes it
 * (`api.train_form_defaults`): each field and select still at its old default takes the new
 * one, a value typed or chosen stays, and an optional field shows its default as placeholder.
 */
export function followScenarioDefaults(api) {
  const result = api.train_form_defaults($('train-scenario').value);
  if (!result.ok) throw new Error(result.error.message);
  const { config } = result;
  for (const { control, path, value: kind, optional } of FIELDS) {
    if (PAGE_DEFAULT.has(control)) continue;
    const value = valueAt(config, path);
    if (value === undefined) continue; // a field of another scenario
    const input = $(control);
    if (kind.kind === 'choice') {
      const untouched = input.value === defaultChoice(input);
      for (const option of input.options) option.defaultSelected = option.value === value;
      if (untouched) input.value = value;
    } else if (optional) {
      input.placeholder = `default: ${String(shortestF32(value))}`;
    } else {
      const untouched = input.value === input.defaultValue;
      input.defaultValue = String(value);
      if (untouched) input.value = input.defaultValue;
    }
  }
  followWorkersDefault();
}

/**
 * Enables the form's controls that apply: to the chosen scenario, and, once a run exists
 * (`haveRun`), only those a run still takes (its configuration is fixed; the step budget can
 * be raised, the drawing changed).
 */
export function enableForm(haveRun) {
  const scenario = $('train-scenario').value;
  for (const el of formControls()) {
    el.disabled = (haveRun && !CHANGEABLE.has(el.id)) || !appliesTo(el.id, scenario);
  }
}

/**
 * The form's part of the page's link: every control that is not at its default.
 *
 * @returns {[string, string][]}
 */
export function formLinkFields() {
  return formControls()
    .filter((el) => (el instanceof HTMLSelectElement
      ? el.value !== defaultChoice(el)
      : el.value !== el.defaultValue))
    .map((el) => [`train.${el.id.slice('train-'.length)}`, el.value]);
}

/**
 * Takes the form's fields of a link, deleting them from `fields`.
 *
 * @param {any} api the wasm exports (the scenario's defaults).
 * @param {Map<string, string>} fields
 * @returns {string[]} notes on what could not be used.
 */
export function applyFormLink(api, fields) {
  const notes = [];
  // The scenario first: the other fields' defaults follow it.
  const scenario = fields.get('train.scenario');
  if (scenario !== undefined && [...$('train-scenario').options].some((o) => o.value === scenario)) {
    $('train-scenario').value = scenario;
    followScenarioDefaults(api);
  }
  // The observation next: the workers field's default follows it.
  const obs = fields.get('train.obs');
  if (obs !== undefined && [...$('train-obs').options].some((o) => o.value === obs)) {
    $('train-obs').value = obs;
    followWorkersDefault();
  }
  for (const el of formControls()) {
    const key = `train.${el.id.slice('train-'.length)}`;
    const value = fields.get(key);
    if (value === undefined) continue;
    fields.delete(key);
    const note = el instanceof HTMLSelectElement ? takeChoice(el, key, value) : takeNumber(/** @type {HTMLInputElement} */ (el), key, value);
    if (note) notes.push(note);
  }
  return notes;
}

/** Sets the select `el` (its link field `key`) to `value`; a note when it is not an option. */
function takeChoice(el, key, value) {
  if ([...el.options].some((o) => o.value === value)) {
    el.value = value;
    return null;
  }
  return `${key} = ${JSON.stringify(value)} is not one of ${[...el.options].map((o) => o.value).join(', ')}`;
}

/** Sets the field `el` (its link field `key`) to `value`; a note, and no change, when it cannot hold it. */
function takeNumber(el, key, value) {
  const before = el.value;
  el.value = value;
  const field = fieldOf(el.id);
  const read = readNumber(el, { whole: field?.value.kind === 'whole', min: 0 });
  if (read.ok || (field?.optional && value.trim() === '')) return null;
  el.value = before;
  return `${key}: ${read.message}`;
}
