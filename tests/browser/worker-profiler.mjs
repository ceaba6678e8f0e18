// Samples the CPU of the page's dedicated worker (where training runs) through the DevTools
// protocol, for `bench-page.mjs --profile`. Playwright's CDP sessions reach pages only, so
// this speaks the protocol itself over the browser's debugging WebSocket (Node 20 needs
// `--experimental-websocket`), attaching to the page and from there to its worker.

/**
 * Connects to the browser listening on `port` (`--remote-debugging-port`) and attaches to
 * the dedicated worker of the page whose address starts with `pageUrl`.
 *
 * @param {number} port the browser's debugging port.
 * @param {string} pageUrl the page's address.
 * @returns {Promise<{ start: () => Promise<void>, stop: () => Promise<object>, close: () => void }>}
 *   `stop` resolves to the DevTools `Profiler.Profile` of what ran since `start`.
 */
export async function attachWorkerProfiler(port, pageUrl) {
  const version = await (await fetch(`http://127.0.0.1:${port}/json/version`)).json();
  const ws = new WebSocket(version.webSocketDebuggerUrl);
  await new Promise((resolve, reject) => {
    ws.onopen = resolve;
    ws.onerror = () => reject(new Error(`no DevTools WebSocket on port ${port}`));
  });
  let nextId = 0;
  const pending = new Map();
  const listeners = [];
  ws.onmessage = (event) => {
    const message = JSON.parse(event.data);
    const waiting = pending.get(message.id);
    if (waiting) {
      pending.delete(message.id);
      if (message.error) waiting.reject(new Error(`${waiting.method}: ${message.error.message}`));
      else waiting.resolve(message.result);
    } else {
      for (const listener of listeners) listener(message);
    }
  };
  const send = (method, params = {}, sessionId = undefined) => new Promise((resolve, reject) => {
    nextId += 1;
    pending.set(nextId, { resolve, reject, method });
    ws.send(JSON.stringify({ id: nextId, method, params, sessionId }));
  });

  const { targetInfos } = await send('Target.getTargets');
  const pageTarget = targetInfos.find((t) => t.type === 'page' && t.url.startsWith(pageUrl));
  if (!pageTarget) throw new Error(`no page at ${pageUrl} among the browser's targets`);
  const { sessionId: pageSession } = await send(
    'Target.attachToTarget', { targetId: pageTarget.targetId, flatten: true });
  const workerSession = new Promise((resolve) => {
    listeners.push((m) => {
      if (m.method === 'Target.attachedToTarget' && m.params.targetInfo.type === 'worker') {
        resolve(m.params.sessionId);
      }
    });
  });
  await send('Target.setAutoAttach',
    { autoAttach: true, waitForDebuggerOnStart: false, flatten: true }, pageSession);
  const worker = await workerSession;
  return {
    async start() {
      await send('Profiler.enable', {}, worker);
      await send('Profiler.setSamplingInterval', { interval: 500 }, worker);
      await send('Profiler.start', {}, worker);
    },
    async stop() {
      return (await send('Profiler.stop', {}, worker)).profile;
    },
    close() {
      ws.close();
    },
  };
}

/**
 * A profile's self time by function, heaviest first: `[{ name, share }]` for the `top`
 * functions, where `share` is the fraction of all samples that were inside that function.
 *
 * @param {object} profile a DevTools `Profiler.Profile`.
 * @param {number} top how many functions to list.
 * @returns {{ samples: number, functions: { name: string, share: number }[] }}
 */
export function selfTime(profile, top) {
  const hits = new Map();
  let total = 0;
  for (const node of profile.nodes) {
    const frame = node.callFrame;
    const name = frame.functionName || `(anonymous ${frame.url}:${frame.lineNumber})`;
    hits.set(name, (hits.get(name) || 0) + node.hitCount);
    total += node.hitCount;
  }
  const functions = [...hits.entries()]
    .sort((a, b) => b[1] - a[1])
    .slice(0, top)
    .map(([name, count]) => ({ name, share: Number((count / total).toFixed(4)) }));
  return { samples: total, functions };
}
