//! Fuzzes the checkpoint reader with arbitrary bytes, twice per input: as they are (magic,
//! version, lengths, checksum), and with their checksum made right, so that mutations of a
//! real checkpoint in the corpus reach the readers of its config, state, weights and
//! optimizer sections. No input may panic; whatever loads must write a checkpoint that loads.
//!
//! Seed the corpus with real checkpoints, e.g. `cp runs/…/checkpoint.bin corpus/checkpoint/`.
#![no_main]

mod seal;

use libfuzzer_sys::fuzz_target;
use siams_train::Trainer;

fuzz_target!(|data: &[u8]| {
    let _ = Trainer::from_checkpoint(data);
    if let Some(sealed) = seal::sealed(data)
        && let Ok(trainer) = Trainer::from_checkpoint(&sealed)
    {
        let bytes = trainer.checkpoint_blocking().expect("a loaded trainer writes");
        Trainer::from_checkpoint(&bytes).expect("what it wrote loads");
    }
});
