// The page's state in its address: `#f=FORMULA&s=SCENARIO&seed=N&spec.PROP=v1,v2,…&…`, each
// value percent-encoded. app.js reads it on arrival and hands each part to its owner (the
// playground, the world view, the training panel), who says what it could not use; it writes
// it back as the state changes. A `#f=…` link of earlier versions is the same format.

/** How much of an unreadable part a note quotes (characters). */
const QUOTE_CHARS = 40;

const quote = (s) => JSON.stringify(s.length > QUOTE_CHARS ? `${s.slice(0, QUOTE_CHARS)}…` : s);

/**
 * The fields of a link's hash, and notes on the parts that could not be read.
 *
 * @returns {{ fields: Map<string, string>, notes: string[] }}
 */
export function readLink(hash) {
  const fields = new Map();
  const notes = [];
  const body = hash.startsWith('#') ? hash.slice(1) : hash;
  if (body === '') return { fields, notes };
  for (const part of body.split('&')) {
    if (part === '') continue;
    const at = part.indexOf('=');
    if (at <= 0) {
      notes.push(`${quote(part)} is not a field of a siams link (#f=FORMULA&s=SCENARIO&…)`);
      continue;
    }
    const key = decode(part.slice(0, at));
    const value = decode(part.slice(at + 1));
    if (key === null || value === null) {
      notes.push(`${quote(part)} is not valid percent-encoding`);
      continue;
    }
    fields.set(key, value);
  }
  return { fields, notes };
}

/** The hash holding `fields` (in their order; empty values left out). */
export function writeLink(fields) {
  const parts = [];
  for (const [key, value] of fields) {
    if (value === null || value === undefined || value === '') continue;
    parts.push(`${encodeURIComponent(key)}=${encodeURIComponent(value)}`);
  }
  return parts.length ? `#${parts.join('&')}` : '';
}

/** The note the page shows for a link's unusable parts, or null when there are none. */
export function linkNote(notes) {
  if (!notes.length) return null;
  return `Parts of this link were not used: ${notes.join('; ')}. The rest is restored.`;
}

function decode(s) {
  try {
    return decodeURIComponent(s);
  } catch {
    return null;
  }
}
