// Reading numbers from the page's number fields, strictly: a field that is empty, that the
// browser could not read as a number (it sanitizes "1e309" or "NaN" to an empty value), that is
// not finite, or that is not a whole number where one is needed is an error naming the field —
// never a silent 0 or a truncated value (`parseInt("1e3")` is 1). And the numbers the page
// writes into fields: rounded, or an f32 as its shortest decimal.

/** The largest whole number a field may hold exactly (2^53 − 1). */
const MAX_WHOLE = Number.MAX_SAFE_INTEGER;

/** The field's label text (without a trailing colon), else its id. */
export function fieldName(input) {
  return (input.labels?.[0]?.textContent ?? input.id).trim().replace(/:$/, '');
}

/**
 * Reads `input`'s number.
 *
 * @param {HTMLInputElement} input a number field.
 * @param {{ whole?: boolean, min?: number, name?: string }} [options] `whole`: it must be an
 *   integer (at most 2^53 − 1); `min`: the least value allowed; `name`: how the message names
 *   the field (its label by default).
 * @returns {{ ok: true, value: number, message?: undefined }
 *   | { ok: false, value?: undefined, message: string }}
 */
export function readNumber(input, { whole = false, min = -Infinity, name = fieldName(input) } = {}) {
  const text = input.value.trim();
  if (input.validity?.badInput) return { ok: false, message: `${name}: what was typed is not a number` };
  if (text === '') return { ok: false, message: `${name}: the field is empty` };
  const value = Number(text);
  if (!Number.isFinite(value)) return { ok: false, message: `${name}: "${text}" is not a finite number` };
  if (whole && !(Number.isInteger(value) && Math.abs(value) <= MAX_WHOLE)) {
    return { ok: false, message: `${name}: "${text}" is not a whole number` };
  }
  if (value < min) return { ok: false, message: `${name}: ${text} is below ${min}` };
  return { ok: true, value };
}

/** The value a select shows when the page loads: its `selected` option's, else the first's. */
export function defaultChoice(select) {
  return ([...select.options].find((o) => o.defaultSelected) ?? select.options[0])?.value;
}

/** `x` rounded to `digits` decimals. */
export function roundTo(x, digits) {
  const f = 10 ** digits;
  return Math.round(x * f) / f;
}

/**
 * The shortest decimal that reads back as the same 32-bit float as `x` (specs and many config
 * fields are f32; serde gives JS its double: 0.01 arrives as 0.009999999776482582).
 */
export function shortestF32(x) {
  for (let digits = 1; digits < 9; digits += 1) {
    const y = Number(x.toPrecision(digits));
    if (Math.fround(y) === Math.fround(x)) return y;
  }
  return Number(x.toPrecision(9));
}
