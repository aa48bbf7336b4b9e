//! Four interleaved xoshiro256++ generators (Blackman and Vigna 2021, "Scrambled linear
//! pseudorandom number generators", ACM TOMS 47(4)), stepped together so that a bulk fill runs as
//! 4-wide vector code: a fill's whole groups of four are one step of the four lanes, in lane order.
//! Single words (and a fill's last words) are handed out from a buffer of the four lanes' next
//! outputs, in lane order; every output is used once.

use crate::physics::simd::multiversion;

/// Four xoshiro256++ states, word-major: `s[w][lane]`.
#[derive(Debug, Clone)]
pub struct Xoshiro4 {
    s: [[u64; 4]; 4],
    /// Outputs drawn and not yet handed out by [`Xoshiro4::next_u64`]: `buffer[used..]`.
    buffer: [u64; 4],
    used: usize,
}

/// Advances the four lanes one step and returns their outputs.
#[inline(always)]
fn step(s: &mut [[u64; 4]; 4]) -> [u64; 4] {
    let mut out = [0; 4];
    for l in 0..4 {
        out[l] = s[0][l].wrapping_add(s[3][l]).rotate_left(23).wrapping_add(s[0][l]);
        let t = s[1][l] << 17;
        s[2][l] ^= s[0][l];
        s[3][l] ^= s[1][l];
        s[1][l] ^= s[2][l];
        s[0][l] ^= s[3][l];
        s[2][l] ^= t;
        s[3][l] = s[3][l].rotate_left(45);
    }
    out
}

multiversion! {
    /// Fills whole groups of four words.
    fn fill_groups / fill_portable, fill_avx2, fill_avx512(s: &mut [[u64; 4]; 4], out: &mut [u64]) {
        let mut state = *s;
        for group in out.chunks_exact_mut(4) {
            group.copy_from_slice(&step(&mut state));
        }
        *s = state;
    }
}

impl Xoshiro4 {
    /// The four lanes seeded with 32 bytes each (little-endian words); a lane's all-zero state,
    /// which xoshiro cannot leave, is replaced by a fixed nonzero one.
    pub fn from_seed(seed: [u8; 128]) -> Xoshiro4 {
        let mut s = [[0u64; 4]; 4];
        for (k, chunk) in seed.chunks_exact(8).enumerate() {
            s[k % 4][k / 4] = u64::from_le_bytes(chunk.try_into().expect("8 bytes"));
        }
        for l in 0..4 {
            if (0..4).all(|w| s[w][l] == 0) {
                s[0][l] = 0x9e37_79b9_7f4a_7c15;
            }
        }
        Xoshiro4 { s, buffer: [0; 4], used: 4 }
    }

    /// The next word.
    pub fn next_u64(&mut self) -> u64 {
        if self.used == 4 {
            self.buffer = step(&mut self.s);
            self.used = 0;
        }
        self.used += 1;
        self.buffer[self.used - 1]
    }

    /// Fills `out`: whole groups of four from the lanes stepped together, the rest one by one.
    pub fn fill(&mut self, out: &mut [u64]) {
        let (groups, rest) = out.split_at_mut(out.len() / 4 * 4);
        fill_groups(&mut self.s, groups);
        for w in rest {
            *w = self.next_u64();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane is the reference xoshiro256++: from the state (1, 2, 3, 4) its first outputs are
    /// those of the authors' C code, and a bulk fill interleaves the lanes.
    #[test]
    fn each_lane_is_xoshiro256plusplus() {
        let mut seed = [0u8; 128];
        for (k, chunk) in seed.chunks_exact_mut(8).enumerate() {
            // Every lane gets the state (1, 2, 3, 4).
            chunk.copy_from_slice(&((k % 4) as u64 + 1).to_le_bytes());
        }
        let mut g = Xoshiro4::from_seed(seed);
        let want = [41943041u64, 58720359, 3588806011781223, 3591011842654386];
        let mut words = [0u64; 16];
        g.fill(&mut words);
        for (k, &w) in words.iter().enumerate() {
            assert_eq!(w, want[k / 4], "word {k}");
        }
        assert_eq!(g.next_u64(), 9228616714210784205);
    }

    /// Single words and fills mixed use every lane's outputs once, in order: a word steps the
    /// lanes and hands out lane 0's output, a fill of six takes the next step's four and then
    /// lanes 1 and 2 of the buffered step.
    #[test]
    fn words_and_fills_use_every_output_once() {
        use rand::{Rng, SeedableRng};
        let seed: [u8; 128] = std::array::from_fn(|k| (k * 29 + 3) as u8);
        let mut lanes: Vec<rand::rngs::Xoshiro256PlusPlus> = (0..4)
            .map(|l| {
                let bytes: [u8; 32] = seed[32 * l..32 * l + 32].try_into().unwrap();
                rand::rngs::Xoshiro256PlusPlus::from_seed(bytes)
            })
            .collect();
        let first: Vec<u64> = lanes.iter_mut().map(|r| r.next_u64()).collect();
        let second: Vec<u64> = lanes.iter_mut().map(|r| r.next_u64()).collect();
        let mut g = Xoshiro4::from_seed(seed);
        assert_eq!(g.next_u64(), first[0]);
        let mut words = [0u64; 6];
        g.fill(&mut words);
        assert_eq!(words, [second[0], second[1], second[2], second[3], first[1], first[2]]);
        assert_eq!(g.next_u64(), first[3]);
    }

    /// Each wide version of the bulk fill this CPU runs gives the portable fill's words.
    #[test]
    fn every_vector_width_the_cpu_runs_fills_as_the_portable_code() {
        let seed: [u8; 128] = std::array::from_fn(|k| (k * 53 + 1) as u8);
        type Fill<'a> = &'a dyn Fn(&mut [[u64; 4]; 4], &mut [u64]);
        let fill = |f: Fill| {
            let mut s = Xoshiro4::from_seed(seed).s;
            let mut out = [0u64; 64];
            f(&mut s, &mut out);
            (s, out)
        };
        let portable = fill(&|s, o| fill_portable(s, o));
        #[cfg(target_arch = "x86_64")]
        {
            let (avx2, avx512) = crate::physics::simd::wide_support();
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                assert_eq!(fill(&|s, o| unsafe { fill_avx2(s, o) }), portable, "AVX2");
            }
            if avx512 {
                // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                assert_eq!(fill(&|s, o| unsafe { fill_avx512(s, o) }), portable, "AVX-512");
            }
        }
        assert_eq!(fill(&|s, o| fill_groups(s, o)), portable, "the dispatched fill");
    }

    /// A lane seeded with 32 bytes gives what rand's xoshiro256++ gives from the same bytes.
    #[test]
    fn a_lane_agrees_with_rand() {
        use rand::{Rng, SeedableRng};
        let seed: [u8; 128] = std::array::from_fn(|k| (k * 91 + 5) as u8);
        let mut g = Xoshiro4::from_seed(seed);
        let mut words = [0u64; 40];
        g.fill(&mut words);
        for lane in 0..4 {
            let bytes: [u8; 32] = seed[32 * lane..32 * lane + 32].try_into().unwrap();
            let mut r = rand::rngs::Xoshiro256PlusPlus::from_seed(bytes);
            for k in 0..10 {
                assert_eq!(words[4 * k + lane], r.next_u64(), "lane {lane}, output {k}");
            }
        }
    }
}
