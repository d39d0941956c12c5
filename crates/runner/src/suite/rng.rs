//! Deterministic randomness and content hashes for suites: SplitMix64 (Steele, Lea and Flood,
//! "Fast splittable pseudorandom number generators", 2014) and 128-bit FNV-1a ids. Both are
//! fixed here so a seed gives the same cases and ids on every platform and Rust version.

/// SplitMix64 stream.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A stream from `seed`, decorrelated by `stream` (e.g. family index and case number).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut s = SplitMix64 {
            state: seed ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03),
        };
        s.next_u64();
        s
    }

    /// Next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A unit vector, uniform on the sphere.
    pub fn unit3(&mut self) -> nalgebra::Vector3<f64> {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        nalgebra::Vector3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

/// 128-bit FNV-1a of `bytes`, as 32 lowercase hex digits (a content id, not a security hash).
pub fn content_id(bytes: &[u8]) -> String {
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for b in bytes {
        h ^= u128::from(*b);
        h = h.wrapping_mul(PRIME);
    }
    format!("{h:032x}")
}
