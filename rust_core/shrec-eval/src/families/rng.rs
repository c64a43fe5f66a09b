//! The seeded generator behind the benchmark families (SHREC paper section
//! 13.1; `spec/benchmark.md`, "Families").
//!
//! The suite must be reproducible from a seed on every platform and with
//! every crate version, so it cannot depend on an external random crate whose
//! algorithm may change. This is SplitMix64 (Steele, Lea and Flood, "Fast
//! splittable pseudorandom number generators", OOPSLA 2014), the generator
//! Java's `SplittableRandom` uses: a Weyl sequence with increment
//! `0x9E37_79B9_7F4A_7C15` passed through the 64-bit finalizer [`mix64`].
//! Only wrapping integer arithmetic is involved, so the output is bit-exact
//! everywhere.
//!
//! Streams: each family draws from its own stream, [`SplitMix64::stream`]
//! `(seed, tag)`, whose start state is `mix64(mix64(tag) ^ seed)`. For a fixed
//! tag the start state is a bijection of the seed (both steps are
//! bijections), so different seeds never share a stream. The tags are part of
//! the reproducibility contract and must never change.

/// One step of the SplitMix64 Weyl sequence.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 output finalizer (a bijection of `u64`; Stafford's "Mix13"
/// variant of the MurmurHash3 finalizer).
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The SplitMix64 generator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose first output is `mix64(state + GOLDEN_GAMMA)`.
    pub const fn new(state: u64) -> Self {
        Self { state }
    }

    /// The stream `tag` of `seed` (see the module documentation).
    pub const fn stream(seed: u64, tag: u64) -> Self {
        Self::new(mix64(mix64(tag) ^ seed))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix64(self.state)
    }

    /// A uniform integer in `lo..=hi`, without modulo bias: draws above the
    /// largest multiple of the range size are rejected and redrawn.
    pub fn int_in(&mut self, lo: i64, hi: i64) -> i64 {
        assert!(lo <= hi, "empty integer range {lo}..={hi}");
        // The span fits in u64 for every i64 pair; a span of 2^64 (the whole
        // i64 range) wraps to 0 and means "any value".
        let span = (hi.wrapping_sub(lo) as u64).wrapping_add(1);
        if span == 0 {
            return self.next_u64() as i64;
        }
        let zone = u64::MAX - (u64::MAX % span) - 1;
        loop {
            let x = self.next_u64();
            if x <= zone {
                return lo.wrapping_add((x % span) as i64);
            }
        }
    }

    /// A uniform double in `[0, 1)`: the top 53 bits scaled by 2^-53, exact.
    pub fn unit_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform double in `[lo, hi)`.
    pub fn f64_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit_f64()
    }

    /// An integer vector with coordinates uniform in `lo..=hi`, redrawn (all
    /// three coordinates) until `accept` holds.
    pub fn int_vector(&mut self, lo: i64, hi: i64, accept: impl Fn([i32; 3]) -> bool) -> [i32; 3] {
        loop {
            let v = [
                self.int_in(lo, hi) as i32,
                self.int_in(lo, hi) as i32,
                self.int_in(lo, hi) as i32,
            ];
            if accept(v) {
                return v;
            }
        }
    }

    /// A vector with coordinates uniform in `[-half, half)`.
    pub fn offset(&mut self, half: f64) -> [f64; 3] {
        [
            self.f64_in(-half, half),
            self.f64_in(-half, half),
            self.f64_in(-half, half),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_splitmix64_sequence() {
        // Reference outputs of SplitMix64 seeded with 1234567 (from the
        // published C implementation by Vigna).
        let mut g = SplitMix64::new(1_234_567);
        let expected: [u64; 5] = [
            6_457_827_717_110_365_317,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for e in expected {
            assert_eq!(g.next_u64(), e);
        }
    }

    #[test]
    fn integers_cover_the_range_uniformly() {
        let mut g = SplitMix64::stream(7, 1);
        let mut counts = [0usize; 11];
        for _ in 0..110_000 {
            let x = g.int_in(-5, 5);
            assert!((-5..=5).contains(&x));
            counts[(x + 5) as usize] += 1;
        }
        for c in counts {
            // 10_000 expected, standard deviation about 95.
            assert!((9_500..10_500).contains(&c), "{counts:?}");
        }
        assert_eq!(SplitMix64::new(0).int_in(3, 3), 3);
    }

    #[test]
    fn unit_doubles_stay_in_range() {
        let mut g = SplitMix64::new(99);
        for _ in 0..10_000 {
            let x = g.f64_in(-2.0, 2.0);
            assert!((-2.0..2.0).contains(&x));
        }
    }

    #[test]
    fn streams_differ_by_seed_and_tag() {
        let a = SplitMix64::stream(1, 1).next_u64();
        let b = SplitMix64::stream(2, 1).next_u64();
        let c = SplitMix64::stream(1, 2).next_u64();
        assert!(a != b && a != c && b != c);
        assert_eq!(a, SplitMix64::stream(1, 1).next_u64());
    }
}
