//! The machine's vector FMA throughput on one core, for the bound in docs/performance.md. `rustc -O
//! benchmarks/fma_peak.rs -o /tmp/fma_peak && taskset -c 1 /tmp/fma_peak` (x86-64 with FMA: 512-bit
//! FMAs where the core has AVX-512F, 256-bit ones where it has AVX2, the widths the kernel is
//! compiled for).
use std::arch::x86_64::*;
use std::time::Instant;

/// Twelve independent chains of 512-bit FMAs (enough to hide the latency on two FMA ports).
#[target_feature(enable = "avx512f,fma")]
unsafe fn independent_fmas(n: usize) -> f64 {
    let (b, c) = (_mm512_set1_pd(0.999_999), _mm512_set1_pd(1e-7));
    let mut a = [_mm512_set1_pd(1.0); 12];
    for _ in 0..n {
        for x in a.iter_mut() {
            *x = _mm512_fmadd_pd(*x, b, c);
        }
    }
    a.iter().map(|&x| _mm512_reduce_add_pd(x)).sum()
}

/// The same with 256-bit FMAs.
#[target_feature(enable = "avx2,fma")]
unsafe fn independent_fmas_256(n: usize) -> f64 {
    let (b, c) = (_mm256_set1_pd(0.999_999), _mm256_set1_pd(1e-7));
    let mut a = [_mm256_set1_pd(1.0); 12];
    for _ in 0..n {
        for x in a.iter_mut() {
            *x = _mm256_fmadd_pd(*x, b, c);
        }
    }
    let mut lanes = [0.0; 4];
    a.iter()
        .map(|&x| {
            _mm256_storeu_pd(lanes.as_mut_ptr(), x);
            lanes.iter().sum::<f64>()
        })
        .sum()
}

/// One chain of dependent scalar FMAs: its rate times the FMA latency (4 cycles on these cores)
/// estimates the clock.
#[target_feature(enable = "fma")]
unsafe fn dependent_fmas(n: usize) -> f64 {
    let mut x = 1.0f64;
    for _ in 0..n {
        x = x.mul_add(0.999_999_9, 1e-9);
    }
    x
}

fn main() {
    assert!(is_x86_feature_detected!("fma"), "needs FMA");
    let n = 100_000_000;
    if is_x86_feature_detected!("avx512f") {
        let t = Instant::now();
        let s = unsafe { independent_fmas(n) };
        println!("512-bit FMAs per second: {:.3e} (checksum {s:.3})", 12.0 * n as f64 / t.elapsed().as_secs_f64());
    }
    if is_x86_feature_detected!("avx2") {
        let t = Instant::now();
        let s = unsafe { independent_fmas_256(n) };
        println!("256-bit FMAs per second: {:.3e} (checksum {s:.3})", 12.0 * n as f64 / t.elapsed().as_secs_f64());
    }
    let t = Instant::now();
    let x = unsafe { dependent_fmas(n) };
    let rate = n as f64 / t.elapsed().as_secs_f64();
    println!("dependent FMAs per second: {rate:.3e}, clock ≈ {:.2} GHz at 4 cycles each ({x:.3})", 4.0 * rate / 1e9);
}
