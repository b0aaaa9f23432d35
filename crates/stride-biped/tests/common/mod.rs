//! Helpers shared by the robustness suites of `stride-biped`.

// Each test binary compiles this module on its own and uses only some of it.
#![allow(dead_code)]

/// SplitMix64 (Steele, Lea and Flood 2014): a small, well-mixed deterministic generator.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 random bits).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = self.unit();
        lo + (hi - lo) * unit
    }

    /// `v` scaled by a factor uniform in `[1 - rel, 1 + rel)`.
    pub fn scale(&mut self, v: f64, rel: f64) -> f64 {
        v * self.uniform(1.0 - rel, 1.0 + rel)
    }

    /// Log-uniform in `[lo, hi)`.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (self.uniform(lo.ln(), hi.ln())).exp()
    }
}
