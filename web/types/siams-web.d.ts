// The wasm module's JS (dist/siams-web.js), which wasm-bindgen generates from crates/web at
// build time, declared loosely for the type check of the page's JS (tsconfig*.json at the
// repository root): the workers import it as `../siams-web.js`, which the type check finds
// here. Its values are crates/web's wasm-bindgen exports; their results are checked where
// the page's modules name them (web/protocol.js), not here.

/** Loads and instantiates the wasm module (`module_or_path`: the .wasm file's URL). */
export default function init(options?: { module_or_path?: URL | string }): Promise<unknown>;

/** A training run (crates/web/src/worker.rs). */
export const Training: any;

/** A helper worker's shard computer (crates/web/src/shards.rs). */
export const ShardHelper: any;

/** The wasm instance's memory in bytes. */
export function memory_bytes(): number;
