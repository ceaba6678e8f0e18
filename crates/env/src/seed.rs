//! Seed streams: the seed of every episode of every environment of a batch, from one seed.

/// SplitMix64's output function: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of episode `episode` of environment `env` in a batch seeded with `base`: distinct
/// streams per environment, the same on every platform.
pub fn episode_seed(base: u64, env: u64, episode: u64) -> u64 {
    mix(mix(mix(base) ^ env) ^ episode)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_between_environments_and_episodes() {
        let mut seen = std::collections::BTreeSet::new();
        for env in 0..16 {
            for episode in 0..64 {
                assert!(seen.insert(episode_seed(7, env, episode)));
            }
        }
        assert_ne!(episode_seed(7, 0, 0), episode_seed(8, 0, 0));
        // Pinned: the stream is part of the determinism contract.
        assert_eq!(episode_seed(0, 0, 0), 2_558_736_989_570_252_433);
    }
}
