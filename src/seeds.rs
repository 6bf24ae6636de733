//! Seeded randomness, at the bottom of the house. Every random draw of a run comes from
//! generators derived from one seed and a path of tags (stream, episode, route...), so a
//! run is fixed by its seed whatever the thread that computes it, and two methods on
//! the same run seed see the same sequence of episode starts and goals (common random
//! numbers).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator of every stream: the environment (sensor noise, recoveries) and the
/// agents (softmax picks, greedy ties) draw from it, passed in per call.
pub type SimRng = ChaCha8Rng;

/// Tags of the independent streams. Each stream's path starts with one of these.
pub mod stream {
    /// A learning run: sensor noise, recoveries and the agent's picks, in step order.
    pub const POLICY: u64 = 1;
    /// The start and goal of learning episode k: path `[EPISODE, k]`.
    pub const EPISODE: u64 = 2;
    /// A greedy test route: path `[TEST, arena index, route index]`.
    pub const TEST: u64 = 3;
    /// A method's start (the shuffled control permutes worths with it).
    pub const INIT: u64 = 4;
    /// The scripted supervisor of `sfsl demo`: path `[SUPERVISOR, DRIVE]`.
    pub const SUPERVISOR: u64 = 0x5e_ed;
    /// The one drive a `sfsl demo` seed makes (the second tag of the supervisor's path).
    pub const DRIVE: u64 = 1;
    /// The workbench's teleop: the first start and goal, goals after it, sensor noise.
    pub const TELEOP: u64 = 0x7e1e_0b0b;
    /// `sfsl bench`'s simulation-alone loop: random commands and sensor noise.
    pub const BENCH: u64 = 77;
    /// `sfsl calibrate`'s optimiser (the seed of each CMA-ES start).
    pub const CALIBRATE: u64 = 0xca11;
}

/// SplitMix64's finaliser: a bijective mix of 64 bits.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A generator for `seed` and a path of tags.
pub fn rng_for(seed: u64, tags: &[u64]) -> SimRng {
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

    #[test]
    fn stream_tags_are_distinct() {
        use stream::*;
        let tags = [POLICY, EPISODE, TEST, INIT, SUPERVISOR, TELEOP, BENCH];
        for (i, a) in tags.iter().enumerate() {
            assert!(tags[i + 1..].iter().all(|b| b != a), "tag {a} is used twice");
        }
    }
}
