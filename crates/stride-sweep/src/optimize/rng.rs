//! A small seeded generator for the start points of the search: SplitMix64 (G. L. Steele,
//! D. Lea and C. H. Flood, *Fast splittable pseudorandom number generators*, OOPSLA 2014;
//! the constants of S. Vigna's reference `splitmix64.c`). Deterministic on every platform,
//! so a seed names one set of start points.

/// The increment of the generator's state (the odd integer closest to `2^64 / phi`).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64: a 64-bit state advanced by the odd constant `0x9E3779B97F4A7C15` and mixed
/// on output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The generator of stream `k` of `seed`: seeded with the `k`-th output (from 0) of the
    /// generator of `seed`, so the streams of one seed start at unrelated states.
    pub fn stream(seed: u64, k: usize) -> SplitMix64 {
        let mut root = SplitMix64::new(seed);
        let mut state = root.next_u64();
        for _ in 0..k {
            state = root.next_u64();
        }
        SplitMix64::new(state)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in `[0, 1)`: the top 53 bits of [`SplitMix64::next_u64`].
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_outputs_are_those_of_the_reference_generator() {
        // splitmix64.c seeded with 1234567: its first three outputs.
        let mut g = SplitMix64::new(1_234_567);
        assert_eq!(g.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(g.next_u64(), 3_203_168_211_198_807_973);
        assert_eq!(g.next_u64(), 9_817_491_932_198_370_423);
    }

    #[test]
    fn uniform_draws_fill_the_unit_interval() {
        let mut g = SplitMix64::stream(7, 3);
        let draws: Vec<f64> = (0..10_000).map(|_| g.next_f64()).collect();
        assert!(draws.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        // The standard error of the mean of 10000 uniform draws is 0.0029.
        assert!((mean - 0.5).abs() < 0.015, "mean {mean}");
        assert_ne!(SplitMix64::stream(7, 3), SplitMix64::stream(7, 4));
    }
}
