//! Standard normal draws in batches, by the ziggurat method with 256 layers (Marsaglia and Tsang
//! 2000, "The ziggurat method for generating random variables", J. Stat. Softw. 5(8)), the
//! variant rand_distr draws one at a time: one 64-bit word gives the layer (8 bits) and a signed
//! uniform (52 bits).
//!
//! A batch is drawn in three passes so that the common case runs without a data-dependent branch:
//! the words of every slot (vector code), then each slot's first candidate x = u·X[i] (accepted
//! when |x| < X[i+1], 98.5% of slots) with the list of slots that were not, then, in slot order,
//! the rejection step of those (the wedge test or the tail, with fresh draws, looping as the method
//! does). Each slot is therefore an independent draw of the ziggurat's law, exactly N(0, 1) up to
//! the tables' rounding; only the order in which the generator's words are used differs from
//! drawing slot by slot.

use std::sync::OnceLock;

use crate::physics::xoshiro4::Xoshiro4;

/// Layers of the ziggurat.
const LAYERS: usize = 256;
/// The right edge of the base layer (Marsaglia and Tsang 2000, for 256 layers).
const R: f64 = 3.654_152_885_361_009;
/// The area of each layer, tail included for the base one (Marsaglia and Tsang 2000).
const V: f64 = 4.928_673_233_99e-3;

/// The unnormalized density e^(−x²/2).
fn density(x: f64) -> f64 {
    (-0.5 * x * x).exp()
}

/// The layers' right edges X[0..=256] (X[0] = V / f(R), the base layer's width as a rectangle,
/// X[1] = R, X[256] = 0) and the density at them, F[i] = f(X[i]).
struct Tables {
    x: [f64; LAYERS + 1],
    f: [f64; LAYERS + 1],
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut x = [0.0; LAYERS + 1];
        x[0] = V / density(R);
        x[1] = R;
        for i in 1..LAYERS - 1 {
            // Layer i has area V: x[i] (f(x[i+1]) − f(x[i])) = V.
            x[i + 1] = (-2.0 * (V / x[i] + density(x[i])).ln()).sqrt();
        }
        x[LAYERS] = 0.0;
        Tables { x, f: x.map(density) }
    })
}

/// A 64-bit word's top 52 bits as a uniform in [−1, 1).
fn signed_uniform(bits: u64) -> f64 {
    f64::from_bits((1024u64 << 52) | (bits >> 12)) - 3.0
}

/// A 64-bit word's top 53 bits k as a uniform (k + ½) 2⁻⁵³, in (0, 1) but for the largest k,
/// which rounds to 1 (probability 2⁻⁵³, where the tail then gives R itself: a discretization of the
/// uniform at its own resolution, not a change of law).
fn open_uniform(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A word's layer i (its low 8 bits), its candidate x = u·X[i], and whether x lies outside the
/// layer's core (|x| ≥ X[i+1]).
#[inline(always)]
fn candidate(x: &[f64; LAYERS + 1], w: u64) -> (usize, f64, bool) {
    let i = w as usize & 0xff;
    let c = signed_uniform(w) * x[i];
    (i, c, c.abs() >= x[i + 1])
}

/// Each slot's first [`candidate`], and the slots whose candidate lies outside its layer's core,
/// in slot order; `outside` is as long as `out`. On CPUs with AVX-512F (and POPCNT) sixteen slots
/// at a time ([`candidates_avx512`]), elsewhere one by one: the same bits.
fn candidates(x: &[f64; LAYERS + 1], words: &[u64], out: &mut [f64], outside: &mut [u32]) -> usize {
    assert!(out.len() <= u32::MAX as usize, "a batch of {} draws", out.len());
    assert!(words.len() == out.len() && outside.len() == out.len());
    #[cfg(target_arch = "x86_64")]
    if vector_candidates() {
        // SAFETY: the CPU supports AVX-512F and POPCNT, and the lengths are those asserted.
        return unsafe { candidates_avx512(x, words, out, outside) };
    }
    candidates_from(x, words, out, outside, 0, 0)
}

/// Whether this CPU runs [`candidates_avx512`].
#[cfg(target_arch = "x86_64")]
fn vector_candidates() -> bool {
    crate::physics::simd::wide_support().1 && std::arch::is_x86_feature_detected!("popcnt")
}

/// [`candidates`] one slot at a time from slot `first` on, `count` slots already listed: a
/// branch-free compaction (every slot's index is written, and the count advances only past those
/// outside).
fn candidates_from(
    x: &[f64; LAYERS + 1],
    words: &[u64],
    out: &mut [f64],
    outside: &mut [u32],
    first: usize,
    mut count: usize,
) -> usize {
    for (k, (o, &w)) in out.iter_mut().zip(words).enumerate().skip(first) {
        let (_, c, out_of_core) = candidate(x, w);
        *o = c;
        outside[count] = k as u32;
        count += usize::from(out_of_core);
    }
    count
}

/// [`candidates`] sixteen slots at a time ([`half_avx512`] eight of them), the list a compress of
/// the slots' indices, stored whole: sixteen indices from where the list has reached, which is at
/// most the first slot of the sixteen.
///
/// # Safety
/// The CPU must support AVX-512F and POPCNT; `words` and `outside` as long as `out`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,popcnt")]
unsafe fn candidates_avx512(
    x: &[f64; LAYERS + 1],
    words: &[u64],
    out: &mut [f64],
    outside: &mut [u32],
) -> usize {
    use std::arch::x86_64::*;
    let lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    let (mut k, mut count) = (0, 0);
    while k + 16 <= out.len() {
        let mask = u16::from(half_avx512(x, &words[k..k + 8], &mut out[k..k + 8]))
            | u16::from(half_avx512(x, &words[k + 8..k + 16], &mut out[k + 8..k + 16])) << 8;
        let index = _mm512_add_epi32(_mm512_set1_epi32(k as u32 as i32), lanes);
        // SAFETY: count <= k and k + 16 <= out.len() = outside.len().
        unsafe {
            let list = outside.as_mut_ptr().add(count).cast();
            _mm512_storeu_si512(list, _mm512_maskz_compress_epi32(mask, index));
        }
        count += mask.count_ones() as usize;
        k += 16;
    }
    candidates_from(x, words, out, outside, k, count)
}

/// Eight slots' [`candidate`]s into `out`, and the mask of those outside their core, each lane's
/// arithmetic `candidate`'s operation for operation. A slot's two table entries X[i], X[i+1] are
/// one 16-byte load, and the eight pairs are shuffled into two vectors: AVX-512 gathers, two per
/// eight slots, measured no faster than the scalar loop on the AMD EPYC this was tuned on.
/// `words` and `out` have eight slots.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn half_avx512(x: &[f64; LAYERS + 1], words: &[u64], out: &mut [f64]) -> u8 {
    use std::arch::x86_64::*;
    assert!(words.len() == 8 && out.len() == 8);
    // SAFETY: a slot's layer i is at most 255, so X[i] and X[i + 1] are in the table.
    let pair = |k: usize| unsafe { _mm_loadu_pd(x.as_ptr().add((words[k] & 0xff) as usize)) };
    let quad = |k| _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(pair(k)), pair(k + 1));
    let octet = |k| _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(quad(k)), quad(k + 2));
    let (lo, hi) = (octet(0), octet(4));
    let edge = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), hi);
    let core = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), hi);
    // SAFETY: eight words and eight slots of `out` (asserted).
    let w = unsafe { _mm512_loadu_si512(words.as_ptr().cast()) };
    let bits = _mm512_or_si512(_mm512_set1_epi64(1024 << 52), _mm512_srli_epi64::<12>(w));
    let u = _mm512_sub_pd(_mm512_castsi512_pd(bits), _mm512_set1_pd(3.0));
    let c = _mm512_mul_pd(u, edge);
    // SAFETY: as above.
    unsafe { _mm512_storeu_pd(out.as_mut_ptr(), c) };
    _mm512_cmp_pd_mask::<_CMP_GE_OQ>(_mm512_abs_pd(c), core)
}

/// The rest of the ziggurat step for a candidate `x` of layer `i` that lies outside the layer's
/// core: the wedge test, or the tail beyond R for the base layer, then new draws until one is
/// accepted.
fn reject(t: &Tables, rng: &mut Xoshiro4, mut i: usize, mut x: f64) -> f64 {
    loop {
        if i == 0 {
            // Marsaglia (1964): beyond R, x = R − ln(U1)/R, accepted when −2 ln U2 ≥ (ln U1 / R)².
            let tail = loop {
                let a = open_uniform(rng.next_u64()).ln() / R;
                let b = open_uniform(rng.next_u64()).ln();
                if -2.0 * b >= a * a {
                    break R - a;
                }
            };
            return if x < 0.0 { -tail } else { tail };
        }
        let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        if t.f[i + 1] + (t.f[i] - t.f[i + 1]) * u < density(x) {
            return x;
        }
        let out_of_core;
        (i, x, out_of_core) = candidate(&t.x, rng.next_u64());
        if !out_of_core {
            return x;
        }
    }
}

/// Scratch space of [`fill`].
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    words: Vec<u64>,
    outside: Vec<u32>,
}

/// Fills `out` with independent standard normal draws from `rng`.
pub fn fill(rng: &mut Xoshiro4, out: &mut [f64], scratch: &mut Scratch) {
    let t = tables();
    let Scratch { words, outside } = scratch;
    words.resize(out.len(), 0);
    outside.resize(out.len(), 0);
    rng.fill(words);
    let count = candidates(&t.x, words, out, outside);
    for &k in &outside[..count] {
        let k = k as usize;
        out[k] = reject(t, rng, words[k] as usize & 0xff, out[k]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each layer has area V, the base layer included (R f(R) plus the tail beyond R, √(π/2)
    /// erfc(R/√2) = 3.2339576466e-4), and the top layer closes at x = 0.
    #[test]
    fn the_layers_have_equal_areas() {
        let t = tables();
        let base = R * density(R) + 3.233_957_646_6e-4;
        assert!((base / V - 1.0).abs() < 1e-9, "base layer: area {base:e} against {V:e}");
        for i in 1..LAYERS - 1 {
            let area = t.x[i] * (t.f[i + 1] - t.f[i]);
            assert!((area / V - 1.0).abs() < 1e-9, "layer {i}: area {area:e} against {V:e}");
        }
        let top = t.x[LAYERS - 1] * (1.0 - t.f[LAYERS - 1]);
        assert!((top / V - 1.0).abs() < 1e-6, "top layer: area {top:e} against {V:e}");
    }

    /// The listed slots are those a scan of every slot finds, in slot order: a batch is its
    /// slots' first candidates with the rejection step of those outside their core, in slot
    /// order, from the words that follow.
    #[test]
    fn a_batch_is_each_slots_candidate_then_the_rejections_in_slot_order() {
        let seed: [u8; 128] = std::array::from_fn(|k| (k * 71 + 9) as u8);
        let (mut rng, mut reference) = (Xoshiro4::from_seed(seed), Xoshiro4::from_seed(seed));
        let (mut out, mut scratch) = (vec![0.0; 1001], Scratch::default());
        fill(&mut rng, &mut out, &mut scratch);
        let t = tables();
        let mut words = vec![0u64; out.len()];
        reference.fill(&mut words);
        let mut want: Vec<(usize, f64, bool)> = words.iter().map(|&w| candidate(&t.x, w)).collect();
        let rejected = want.iter().filter(|w| w.2).count();
        assert!(rejected > 5, "{rejected} slots outside their core");
        for (i, c, _) in want.iter_mut().filter(|w| w.2) {
            *c = reject(t, &mut reference, *i, *c);
        }
        assert_eq!(out, want.iter().map(|w| w.1).collect::<Vec<_>>());
        assert_eq!(rng.next_u64(), reference.next_u64(), "the words used");
    }

    /// The sixteen-slot version gives the one-by-one version's candidates, bit for bit, and its
    /// list, at lengths around its step, with words at the edges of the layers' cores: u = 0 in
    /// the top layer (x = 0 = X[256], outside), all bits clear and all set, the base layer.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_vector_candidates_are_the_scalar_ones() {
        if !vector_candidates() {
            eprintln!("skipped: this CPU does not run the AVX-512 candidates");
            return;
        }
        let t = tables();
        let mut rng = Xoshiro4::from_seed(std::array::from_fn(|k| (k * 53 + 5) as u8));
        let edges = [(1u64 << 63) | 255, (1 << 63) | 0x100, 0, u64::MAX, 1 << 63, (1 << 62) | 1];
        for n in [0, 1, 15, 16, 17, 31, 32, 250, 1001] {
            let mut words = vec![0u64; n];
            rng.fill(&mut words);
            for (w, &e) in words.iter_mut().step_by(7).zip(edges.iter().cycle()) {
                *w = e;
            }
            let run = |vector: bool| {
                let (mut out, mut outside) = (vec![0.0; n], vec![0u32; n]);
                let count = if vector {
                    // SAFETY: the CPU supports AVX-512F and POPCNT; the lengths are those required.
                    unsafe { candidates_avx512(&t.x, &words, &mut out, &mut outside) }
                } else {
                    candidates_from(&t.x, &words, &mut out, &mut outside, 0, 0)
                };
                (out.iter().map(|c| c.to_bits()).collect::<Vec<_>>(), outside[..count].to_vec())
            };
            let scalar = run(false);
            assert!(n < 1000 || scalar.1.len() > 5, "{} slots outside their core", scalar.1.len());
            assert_eq!(run(true), scalar, "{n} slots");
        }
    }

    /// The draws' distribution function matches Φ at its deciles and in both tails, and the
    /// moments are those of N(0, 1), within a few standard errors of 4 million draws.
    #[test]
    fn the_draws_are_standard_normal() {
        let mut rng = Xoshiro4::from_seed(std::array::from_fn(|k| (k * 37 + 11) as u8));
        let (mut out, mut scratch) = (vec![0.0; 1000], Scratch::default());
        let n = 4_000_000;
        let cuts = [-4.0, -3.0, -2.0, -1.2816, -0.5244, 0.0, 0.5244, 1.2816, 2.0, 3.0, 4.0];
        let phi =
            [3.167e-5, 1.350e-3, 2.275e-2, 0.1, 0.3, 0.5, 0.7, 0.9, 0.97725, 0.99865, 0.99996833];
        let mut below = [0u64; 11];
        let (mut m2, mut m4) = (0.0, 0.0);
        for _ in 0..n / out.len() {
            fill(&mut rng, &mut out, &mut scratch);
            for &z in &out {
                for (b, &c) in below.iter_mut().zip(&cuts) {
                    *b += u64::from(z < c);
                }
                m2 += z * z;
                m4 += z.powi(4);
            }
        }
        let n = n as f64;
        for ((&b, &p), &c) in below.iter().zip(&phi).zip(&cuts) {
            let se = (p * (1.0 - p) / n).sqrt();
            let got = b as f64 / n;
            assert!(
                (got - p).abs() < 5.0 * se + 1e-5 * p,
                "P(z < {c}) = {got:.6} against {p:.6} ± {se:.1e}"
            );
        }
        assert!((m2 / n - 1.0).abs() < 5.0 * (2.0 / n).sqrt(), "variance {}", m2 / n);
        assert!((m4 / n - 3.0).abs() < 5.0 * (96.0 / n).sqrt(), "fourth moment {}", m4 / n);
    }
}
