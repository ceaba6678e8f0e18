// The colours the page's canvases draw with: CSS custom properties of web/style.css, read here,
// so each colour is written once, in the stylesheet, beside the colours of the page's text.

/** The values read so far: the stylesheet does not change while the page runs. */
const read = new Map();

/**
 * The colour the CSS custom property `name` (e.g. `--muted`) holds on the page's root element.
 *
 * @param {string} name
 * @returns {string}
 */
export function cssColour(name) {
  let value = read.get(name);
  if (value === undefined) {
    value = getComputedStyle(document.documentElement).getPropertyValue(name).trim();
    // Not kept while empty: before the stylesheet applies there is nothing to keep.
    if (value) read.set(name, value);
  }
  return value;
}
