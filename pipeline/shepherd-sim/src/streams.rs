//! Seeded random streams (docs/model.md §8): every draw comes from a `rand_chacha` stream whose seed
//! is derived from names, e.g. (experiment, stage, cell, episode), so a result depends on
//! the configuration and seed only — never on thread count or scheduling.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator every draw in this project uses.
pub type Stream = ChaCha8Rng;

/// The seed of the child stream `label` of `parent`: FNV-1a over the label, mixed with the
/// parent by SplitMix64's finaliser. Stable across platforms and versions of this crate.
pub fn derive_seed(parent: u64, label: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    splitmix64(splitmix64(parent) ^ h)
}

/// The seed of the `index`-th child of `parent` (episodes, scenarios).
pub fn derive_indexed(parent: u64, index: u64) -> u64 {
    splitmix64(splitmix64(parent) ^ splitmix64(index.wrapping_add(0x9e37_79b9_7f4a_7c15)))
}

/// A stream from a seed.
pub fn stream(seed: u64) -> Stream {
    ChaCha8Rng::seed_from_u64(seed)
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    const PINNED_PAPER: u64 = 2_581_714_703_415_796_599;
    const PINNED_INDEXED: u64 = 8_660_192_637_004_120_237;

    #[test]
    fn seeds_are_stable_and_distinct() {
        // Pinned: a change here silently changes every result of the project.
        assert_eq!(derive_seed(0, "paper"), PINNED_PAPER);
        assert_eq!(derive_indexed(1, 2), PINNED_INDEXED);
        assert_ne!(derive_seed(0, "paper"), derive_seed(0, "quick"));
        assert_ne!(derive_seed(1, "paper"), derive_seed(0, "paper"));
        assert_ne!(derive_indexed(7, 0), derive_indexed(7, 1));
        let a: f64 = stream(42).random();
        let b: f64 = stream(42).random();
        assert_eq!(a, b);
    }
}
