//! Fuzzes the checkpoint reader with arbitrary bytes, twice per input: as they are (magic,
//! version, lengths, checksum), and with their checksum made right, so that mutations of a
//! real checkpoint in the corpus reach the readers of its config, state, weights and
//! optimizer sections. No input may panic; whatever loads must write a checkpoint that loads.
//!
//! Seed the corpus with real checkpoints, e.g. `cp runs/…/checkpoint.bin corpus/checkpoint/`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use siams_train::Trainer;

/// Magic (8 bytes), version (4), payload length (8), then the payload's checksum (8).
const CHECKSUM_AT: usize = 20;
const HEADER_LEN: usize = 28;

/// The checkpoint format's checksum: FNV-1a, 64 bits, over the payload.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fuzz_target!(|data: &[u8]| {
    let _ = Trainer::from_checkpoint(data);
    if data.len() < HEADER_LEN {
        return;
    }
    let mut sealed = data.to_vec();
    let sum = fnv1a(&sealed[HEADER_LEN..]);
    sealed[CHECKSUM_AT..HEADER_LEN].copy_from_slice(&sum.to_le_bytes());
    if let Ok(trainer) = Trainer::from_checkpoint(&sealed) {
        let bytes = trainer.checkpoint_blocking().expect("a loaded trainer writes");
        Trainer::from_checkpoint(&bytes).expect("what it wrote loads");
    }
});
