// The playground's analysis of a formula (crates/web's `analyze`): its canonical and prefix
// forms, whether it is co-safe and why, its size, depth and propositions, and its tree
// (tree.js); or, for a text that does not parse, the error with its place highlighted.

import { $ } from './dom.js';
import { renderTree } from './tree.js';

/** Sets the text of the element `id`. */
function text(id, value) {
  $(id).textContent = value;
}

/** Shows the analysis `a` of a formula that parsed. */
export function showAnalysis(a) {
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

/** Shows the parse error `error` of `source`: its message, column and place. */
export function showParseError(source, error) {
  const box = $('parse-error');
  const where = error.start_utf16 === error.end_utf16
    ? `at column ${error.column}`
    : `at column ${error.column} (characters ${error.start_utf16 + 1}–${error.end_utf16})`;
  text('error-message', `${error.message} ${where}`);
  renderEcho(source, error.start_utf16, error.end_utf16);
  box.hidden = false;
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

/** How many nodes the tree `t` has. */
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
