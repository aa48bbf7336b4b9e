//! Runtime choice of vector width for the hot loops.
//!
//! [`multiversion!`] compiles a function's body three times on x86-64 (AVX-512F + FMA, AVX2 + FMA,
//! and the x86-64 baseline) and calls the widest one the CPU supports; elsewhere only the portable
//! body exists. The binary still runs on any x86-64. Rust never contracts `a * b + c` into a fused
//! operation on its own and `mul_add` is fused in every version, so all versions give the same
//! bits.

/// `multiversion! { fn name / portable_name(args) -> R { body } }` defines `name`, which
/// dispatches, and `portable_name`, the body itself (for tests comparing the two).
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident / $portable:ident ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        #[inline(always)]
        fn $portable($($arg: $ty),*) $(-> $ret)? $body

        $(#[$m])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,fma")]
                unsafe fn avx512($($arg: $ty),*) $(-> $ret)? {
                    $portable($($arg),*)
                }
                #[target_feature(enable = "avx2,fma")]
                unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $portable($($arg),*)
                }
                let fma = std::arch::is_x86_feature_detected!("fma");
                if fma && std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports AVX-512F and FMA, checked just above.
                    return unsafe { avx512($($arg),*) };
                }
                if fma && std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $portable($($arg),*)
        }
    };
}

pub(crate) use multiversion;
