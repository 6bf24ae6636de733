//! Seeded randomness. Every random draw of a run comes from generators derived from one
//! seed and a path of tags (run, stream, episode...), so a run is fixed by its seed
//! whatever the thread that computes it, and two methods on the same run seed see the
//! same sequence of episode starts and goals (common random numbers).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Tags of the independent streams of one run.
pub mod stream {
    pub const POLICY: u64 = 1;
    pub const EPISODE: u64 = 2;
    pub const TEST: u64 = 3;
    pub const INIT: u64 = 4;
}

/// SplitMix64's finaliser: a bijective mix of 64 bits.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A generator for `seed` and a path of tags.
pub fn rng_for(seed: u64, tags: &[u64]) -> ChaCha8Rng {
    let mut h = mix(seed);
    for &t in tags {
        h = mix(h ^ mix(t));
    }
    ChaCha8Rng::seed_from_u64(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_and_repeat() {
        let a: u64 = rng_for(1, &[stream::POLICY]).random();
        let b: u64 = rng_for(1, &[stream::EPISODE]).random();
        let c: u64 = rng_for(1, &[stream::POLICY]).random();
        let d: u64 = rng_for(2, &[stream::POLICY]).random();
        assert_eq!(a, c);
        assert_ne!(a, b);
        assert_ne!(a, d);
    }
}
