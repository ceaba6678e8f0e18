// What the page's scripts add to `window`, for the type check of the page's JS (tsconfig.json
// at the repository root): the wasm exports Trunk publishes, the error banner's entry points,
// and the hooks the browser tests (tests/browser/) and the curious read.

interface Window {
  /** The wasm module's exports (crates/web), published by Trunk; typed loosely. */
  wasmBindings?: any;
  /** Shows a Rust panic's message in the page's banner (web/panic.js). */
  siamsReportPanic: (message: string) => void;
  /** Shows a throw from a call into the wasm module in the banner (web/panic.js). */
  siamsReportError: (error: any) => void;
  /** Set false (by a test) before the page loads: the shipped agent does not start on arrival. */
  siamsAutoplay?: boolean;
  /** Whether the page has started (app.js). */
  siamsReady?: boolean;
  /** When the page became ready, in ms since navigation (app.js). */
  siamsReadyAt?: number;
  /** The world view's state and drawing, for the tests (world.js). */
  siamsWorld?: Record<string, (...args: any[]) => any>;
  /** The training panel's state, for the tests (train.js). */
  siamsTrain?: Record<string, (...args: any[]) => any>;
  /** The Fig. 6 card's figure and view, for the tests (embedding.js). */
  siamsEmbedding?: Record<string, (...args: any[]) => any>;
}
