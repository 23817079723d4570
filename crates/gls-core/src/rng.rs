//! splitmix64 (Steele, Lea & Flood 2014; the generator of Java's `SplittableRandom`): a tiny
//! fixed-seed PRNG, so that generated content (demo objects, test clouds, the nested
//! subsets of registration) is identical on every platform and needs no dependency.

/// The splitmix64 generator: `next_u64` adds the golden-ratio increment to the state and
/// returns [`mix64`] of it.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The current state: `SplitMix64::new(g.state())` replays `g` from here.
    pub fn state(&self) -> u64 {
        self.state
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix64(self.state)
    }

    /// Uniform in [0, 1), 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The splitmix64 output function (a bijective 64-bit mixer), usable as a hash of an index:
/// `mix64(i + 0x9E37_79B9_7F4A_7C15)` is the first output of `SplitMix64::new(i)`.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn splitmix64_reference_values() {
        // First outputs for seed 1234567 (reference implementation by S. Vigna).
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
        let x = SplitMix64::new(9).next_f64();
        assert!((0.0..1.0).contains(&x));
    }
}
