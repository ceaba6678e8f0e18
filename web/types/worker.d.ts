// What the page's workers (web/train-worker.js, web/shard-worker.js) add to a worker's global
// scope, and the part of WebGPU they use, for the type check of the page's JS.

/** Called by the Rust panic hook (crates/web) with the panic's message. */
declare var siamsReportPanic: (message: string) => void;

/** For the browser tests and the curious: the training worker's wasm memory in bytes. */
declare var siamsMemoryBytes: () => number;

interface WorkerNavigator {
  /** WebGPU's entry point (not in TypeScript's libraries), absent where WebGPU is. */
  readonly gpu?: any;
}
