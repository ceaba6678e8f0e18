//! Fuzzes the policy reader (`read_policy`, which reads policy files and checkpoints alike)
//! and the agent built from it, with arbitrary bytes as they are and with their checksum made
//! right, so that mutations of a real policy file in the corpus reach the readers of its
//! config, origin, evaluations and weights. No input may panic; an agent that loads must act.
//!
//! Seed the corpus with the shipped agents: `cp ../../../web/policies/*.bin corpus/policy/`.
#![no_main]

mod seal;

use libfuzzer_sys::fuzz_target;
use siams_env::{Env, TaskEnv};
use siams_train::{Agent, now_or_never, read_policy};

fuzz_target!(|data: &[u8]| {
    for bytes in std::iter::once(data.to_vec()).chain(seal::sealed(data)) {
        let _ = read_policy(&bytes);
        if let Ok(mut agent) = Agent::from_bytes(&bytes, 0) {
            let config = agent.config().clone();
            let mut env = TaskEnv::new(config.scenario, config.obs).expect("its scenario builds");
            env.reset(0);
            let action = now_or_never(agent.act(&mut env)).expect("flex reads at once");
            action.expect("a loaded agent acts");
        }
    }
});
