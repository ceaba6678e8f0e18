//! Fuzzes the config reader with arbitrary bytes: whatever reads as a `TrainConfig` must
//! validate or be refused without a panic, and every config that validates must resolve its
//! defaults, build its policy's config and print back to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use siams_train::TrainConfig;

fuzz_target!(|data: &[u8]| {
    let Ok(config) = serde_json::from_slice::<TrainConfig>(data) else {
        return;
    };
    if config.validate().is_err() {
        return;
    }
    let resolved = config.clone().resolved();
    assert_eq!(resolved.step_budget(), config.step_budget());
    let _ = resolved.policy_config();
    let _ = resolved.test_tasks_per_level();
    let text = serde_json::to_string(&config).expect("a config prints");
    let again: TrainConfig = serde_json::from_str(&text).expect("a printed config reads");
    assert_eq!(again, config, "{text}");
});
