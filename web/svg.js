// Building SVG elements, for the drawings made of them (the formula tree, the automaton).

const SVG = 'http://www.w3.org/2000/svg';

/**
 * A new SVG element `name` with `attrs` (values written as strings) and, if given, `text` as
 * its content.
 *
 * @returns {SVGElement}
 */
export function svgElement(name, attrs = {}, text = null) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  if (text !== null) node.textContent = text;
  return node;
}
