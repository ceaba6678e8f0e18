// The training workers' messages, each kind defined once: what the page (train.js) sends the
// training worker (train-worker.js) and what it answers, and what the training worker and its
// helper workers (shard-worker.js) send each other. Every kind is a constant here and every
// message has a constructor, so no side writes a kind's string or a message's shape itself.
//
//   page → training worker:   create | resume | run | pause | save | budget
//   training worker → page:   ready | running | paused | update | policy | checkpoint | error | panic
//   training worker → helper: config | compute
//   helper → training worker: ready | error | done | failed | panic
//
// The types of what the trainer reports (SessionInfo, Heatmap, UpdateMetrics) follow crates/web
// (src/train.rs, src/worker.rs) and crates/train's UpdateMetrics as serde writes them.

// ---- what the trainer reports ------------------------------------------------------------

/**
 * A run's configuration: crates/train's `TrainConfig` as JSON. The page names the fields it
 * reads or writes; the trainer checks the whole.
 *
 * @typedef {object} TrainConfig
 * @property {string} scenario `nav1`, `nav2` or `arm`.
 * @property {string} method
 * @property {string} curriculum
 * @property {string} obs `state` or `pixels`.
 * @property {string} [gaussian_std] the arm's choice only.
 * @property {number} [seed]
 * @property {number} [total_steps] the step budget.
 * @property {Record<string, any>} ppo PPO's settings (`shards`: how many parts a minibatch is
 *   split into).
 * @property {Record<string, any>} test the tests' settings.
 */

/**
 * The backend a run trains on.
 *
 * @typedef {object} Backend
 * @property {string} kind `webgpu` or `cpu`.
 * @property {string} label what the panel shows, e.g. "CPU (burn flex)".
 * @property {string | null} fallback_reason why the CPU when WebGPU was asked for.
 */

/**
 * Where a run stands.
 *
 * @typedef {object} SessionInfo
 * @property {TrainConfig} config
 * @property {Backend} backend
 * @property {number} updates updates done.
 * @property {number} env_steps environment steps done.
 * @property {number} level the curriculum level.
 * @property {number} max_level the scenario's highest level.
 */

/**
 * One test, a column of the curriculum heatmap.
 *
 * @typedef {object} HeatTest
 * @property {number} update updates done when it ran.
 * @property {number} [env_steps]
 * @property {number} [level] the level it tested.
 * @property {(number | null)[]} success per task row, null where not tested.
 */

/**
 * The paper's Fig. 5: every curriculum task (rows, level by level) × every test (columns).
 *
 * @typedef {object} Heatmap
 * @property {{task: string, level: number}[]} tasks
 * @property {HeatTest[]} tests
 * @property {number | null} [tasks_per_level] how many tasks per level a test samples (null:
 *   all).
 */

/**
 * One update's metrics (CleanRL's names; only those the page reads are named).
 *
 * @typedef {object} UpdateMetrics
 * @property {number} update updates done, this one included.
 * @property {number | null} episode_success
 * @property {number | null} episode_return
 * @property {number} sps environment steps per second.
 * @property {number | null} test_success the latest test's mean success.
 * @property {object[]} [tests] every tested task's result, on updates that ran a test.
 * @property {number} policy_loss
 * @property {number} value_loss
 * @property {number} entropy
 * @property {number} approx_kl
 * @property {number} clip_frac
 * @property {number | null} explained_variance
 */

/**
 * A run's helper workers: how many, and why none when some were wanted.
 *
 * @typedef {{count: number, reason?: string}} Helpers
 */

// ---- the kinds -----------------------------------------------------------------------------

/** The kinds both workers send: ready, an error, a Rust panic. */
const READY = 'ready';
const ERROR = 'error';
const PANIC = 'panic';

/** The kinds of message the page sends the training worker. */
export const TO_TRAINER = Object.freeze({
  CREATE: 'create',
  RESUME: 'resume',
  RUN: 'run',
  PAUSE: 'pause',
  SAVE: 'save',
  BUDGET: 'budget',
});

/** The kinds of message the training worker sends the page. */
export const FROM_TRAINER = Object.freeze({
  READY,
  RUNNING: 'running',
  PAUSED: 'paused',
  UPDATE: 'update',
  POLICY: 'policy',
  CHECKPOINT: 'checkpoint',
  ERROR,
  PANIC,
});

/** The kinds of message the training worker sends a helper. */
export const TO_HELPER = Object.freeze({
  CONFIG: 'config',
  COMPUTE: 'compute',
});

/** The kinds of message a helper sends the training worker. */
export const FROM_HELPER = Object.freeze({
  READY,
  ERROR,
  DONE: 'done',
  FAILED: 'failed',
  PANIC,
});

// ---- the messages --------------------------------------------------------------------------

/**
 * A new run: `run` starts training once it is made; `maxHelpers` caps its helper workers.
 *
 * @typedef {{type: typeof TO_TRAINER.CREATE, config: TrainConfig, backend: string,
 *   run?: boolean, maxHelpers?: number}} CreateMessage
 */
/**
 * A run resumed from a checkpoint file's bytes.
 *
 * @typedef {{type: typeof TO_TRAINER.RESUME, bytes: Uint8Array, backend: string,
 *   maxHelpers?: number}} ResumeMessage
 */
/** @typedef {{type: typeof TO_TRAINER.RUN}} RunMessage Start (or resume) training. */
/** @typedef {{type: typeof TO_TRAINER.PAUSE}} PauseMessage Pause after this update. */
/** @typedef {{type: typeof TO_TRAINER.SAVE}} SaveMessage Send a checkpoint (after this update). */
/** @typedef {{type: typeof TO_TRAINER.BUDGET, total: number}} BudgetMessage A new step budget. */
/**
 * What the page sends the training worker.
 *
 * @typedef {CreateMessage | ResumeMessage | RunMessage | PauseMessage | SaveMessage
 *   | BudgetMessage} ToTrainer
 */

/**
 * A new or loaded run, or one whose budget changed: `helpers` comes with a new or loaded run.
 *
 * @typedef {{type: typeof FROM_TRAINER.READY, info: SessionInfo, heatmap: Heatmap,
 *   helpers?: Helpers}} ReadyMessage
 */
/** @typedef {{type: typeof FROM_TRAINER.RUNNING}} RunningMessage Training has started. */
/**
 * Training stopped (paused, done, or failed: then `info` is null).
 *
 * @typedef {{type: typeof FROM_TRAINER.PAUSED, info: SessionInfo | null}} PausedMessage
 */
/**
 * One update: `newTests` are the heatmap's new columns; `helpers` comes when a helper failed
 * (`{count: 0, reason}`).
 *
 * @typedef {{type: typeof FROM_TRAINER.UPDATE, metrics: UpdateMetrics, done: boolean,
 *   info: SessionInfo, newTests: HeatTest[], helpers?: Helpers}} UpdateMessage
 */
/** @typedef {{type: typeof FROM_TRAINER.POLICY, bytes: Uint8Array}} PolicyMessage The latest policy, for the world view. */
/** @typedef {{type: typeof FROM_TRAINER.CHECKPOINT, bytes: Uint8Array}} CheckpointMessage A checkpoint asked for with save. */
/** @typedef {{type: typeof ERROR, message: string}} ErrorMessage What went wrong (either worker). */
/** @typedef {{type: typeof PANIC, message: string}} PanicMessage A Rust panic's message (either worker). */
/**
 * What the training worker sends the page.
 *
 * @typedef {ReadyMessage | RunningMessage | PausedMessage | UpdateMessage | PolicyMessage
 *   | CheckpointMessage | ErrorMessage | PanicMessage} FromTrainer
 */

/** @typedef {{type: typeof TO_HELPER.CONFIG, config: string}} ConfigMessage The run's TrainConfig as JSON. */
/** @typedef {{type: typeof TO_HELPER.COMPUTE, id: number, bytes: Uint8Array}} ComputeMessage A shard's request. */
/** @typedef {ConfigMessage | ComputeMessage} ToHelper What the training worker sends a helper. */

/** @typedef {{type: typeof FROM_HELPER.READY}} HelperReadyMessage The helper has built its policy. */
/** @typedef {{type: typeof FROM_HELPER.DONE, id: number, bytes: Uint8Array}} DoneMessage A shard's gradient. */
/** @typedef {{type: typeof FROM_HELPER.FAILED, id: number, message: string}} FailedMessage Why a shard failed. */
/**
 * What a helper sends the training worker.
 *
 * @typedef {HelperReadyMessage | ErrorMessage | DoneMessage | FailedMessage | PanicMessage}
 *   FromHelper
 */

// ---- the constructors ----------------------------------------------------------------------

/**
 * An error message, from either worker.
 *
 * @param {string} message
 * @returns {ErrorMessage}
 */
const errorMessage = (message) => ({ type: ERROR, message });

/**
 * A Rust panic's message, from either worker.
 *
 * @param {string} message
 * @returns {PanicMessage}
 */
const panicMessage = (message) => ({ type: PANIC, message });

/** The messages the page sends the training worker (see the typedefs above). */
export const toTrainer = {
  /**
   * @param {TrainConfig} config
   * @param {string} backend `auto`, `webgpu` or `cpu`.
   * @param {{run?: boolean, maxHelpers?: number}} options
   * @returns {CreateMessage}
   */
  create: (config, backend, { run, maxHelpers }) => ({ type: TO_TRAINER.CREATE, config, backend, run, maxHelpers }),
  /**
   * @param {Uint8Array} bytes a checkpoint file.
   * @param {string} backend
   * @param {number} [maxHelpers]
   * @returns {ResumeMessage}
   */
  resume: (bytes, backend, maxHelpers) => ({ type: TO_TRAINER.RESUME, bytes, backend, maxHelpers }),
  /** @returns {RunMessage} */
  run: () => ({ type: TO_TRAINER.RUN }),
  /** @returns {PauseMessage} */
  pause: () => ({ type: TO_TRAINER.PAUSE }),
  /** @returns {SaveMessage} */
  save: () => ({ type: TO_TRAINER.SAVE }),
  /**
   * @param {number} total the new step budget.
   * @returns {BudgetMessage}
   */
  budget: (total) => ({ type: TO_TRAINER.BUDGET, total }),
};

/** The messages the training worker sends the page (see the typedefs above). */
export const fromTrainer = {
  /**
   * @param {SessionInfo} info
   * @param {Heatmap} heatmap
   * @param {Helpers} [helpers]
   * @returns {ReadyMessage}
   */
  ready: (info, heatmap, helpers) => ({ type: FROM_TRAINER.READY, info, heatmap, helpers }),
  /** @returns {RunningMessage} */
  running: () => ({ type: FROM_TRAINER.RUNNING }),
  /**
   * @param {SessionInfo | null} info
   * @returns {PausedMessage}
   */
  paused: (info) => ({ type: FROM_TRAINER.PAUSED, info }),
  /**
   * @param {{metrics: UpdateMetrics, done: boolean, info: SessionInfo, newTests: HeatTest[],
   *   helpers?: Helpers}} update
   * @returns {UpdateMessage}
   */
  update: ({ metrics, done, info, newTests, helpers }) => ({ type: FROM_TRAINER.UPDATE, metrics, done, info, newTests, helpers }),
  /**
   * @param {Uint8Array} bytes
   * @returns {PolicyMessage}
   */
  policy: (bytes) => ({ type: FROM_TRAINER.POLICY, bytes }),
  /**
   * @param {Uint8Array} bytes
   * @returns {CheckpointMessage}
   */
  checkpoint: (bytes) => ({ type: FROM_TRAINER.CHECKPOINT, bytes }),
  error: errorMessage,
  panic: panicMessage,
};

/** The messages the training worker sends a helper (see the typedefs above). */
export const toHelper = {
  /**
   * @param {string} config the run's TrainConfig as JSON.
   * @returns {ConfigMessage}
   */
  config: (config) => ({ type: TO_HELPER.CONFIG, config }),
  /**
   * @param {number} id the request's number, which its answer carries.
   * @param {Uint8Array} bytes
   * @returns {ComputeMessage}
   */
  compute: (id, bytes) => ({ type: TO_HELPER.COMPUTE, id, bytes }),
};

/** The messages a helper sends the training worker (see the typedefs above). */
export const fromHelper = {
  /** @returns {HelperReadyMessage} */
  ready: () => ({ type: FROM_HELPER.READY }),
  /**
   * @param {number} id
   * @param {Uint8Array} bytes
   * @returns {DoneMessage}
   */
  done: (id, bytes) => ({ type: FROM_HELPER.DONE, id, bytes }),
  /**
   * @param {number} id
   * @param {string} message
   * @returns {FailedMessage}
   */
  failed: (id, message) => ({ type: FROM_HELPER.FAILED, id, message }),
  error: errorMessage,
  panic: panicMessage,
};
