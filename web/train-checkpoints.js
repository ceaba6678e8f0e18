// The training panel's checkpoint files: the run's checkpoint saved under a name that says
// which run it is, and the file a person picks to load, read as bytes.

import { $ } from './dom.js';
import { downloadFile } from './download.js';
import { guard } from './guard.js';

/**
 * Offers the checkpoint `bytes` of the run `info` as a download named after the run.
 *
 * @param {Uint8Array} bytes
 * @param {import('./protocol.js').SessionInfo | null} info
 */
export function downloadCheckpoint(bytes, info) {
  const c = info?.config;
  const name = c ? `siams-${c.scenario}-${c.method}-${c.obs}-update${info.updates}.bin` : 'siams.bin';
  downloadFile(bytes, name, 'application/octet-stream');
}

/**
 * Has the Load button open the file picker, and hands each file picked to `onFile(name,
 * bytes)`; `onError(message)` says why one could not be read.
 *
 * @param {(name: string, bytes: Uint8Array) => void} onFile
 * @param {(message: string) => void} onError
 */
export function listenForCheckpointFiles(onFile, onError) {
  $('train-load-button').addEventListener('click', () => $('train-load').click());
  $('train-load').addEventListener('change', (event) => guard(() => {
    const file = event.target.files?.[0];
    event.target.value = '';
    if (!file) return;
    file.arrayBuffer().then(
      (buffer) => guard(() => onFile(file.name, new Uint8Array(buffer))),
      (e) => onError(`${file.name} could not be read: ${e.message}`),
    );
  }));
}
