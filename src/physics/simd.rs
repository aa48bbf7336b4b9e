//! Runtime choice of vector width for the hot loops.
//!
//! [`multiversion!`] compiles a function's body three times on x86-64 (AVX-512F + FMA, AVX2 + FMA,
//! and the x86-64 baseline) and calls the widest one the CPU supports; elsewhere only the portable
//! body exists. The binary still runs on any x86-64. Rust never contracts `a * b + c` into a fused
//! operation on its own and `mul_add` is fused in every version, so all versions give the same
//! bits.

/// `multiversion! { fn name / portable, avx2, avx512 (args) -> R { body } }` defines `name`, which
/// dispatches, `portable`, the body itself, and on x86-64 the `unsafe` wide versions `avx2` and
/// `avx512` (callable only where [`wide_support`] says so), for tests comparing them.
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident / $portable:ident, $avx2:ident, $avx512:ident ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        #[inline(always)]
        fn $portable($($arg: $ty),*) $(-> $ret)? $body

        /// # Safety
        /// The CPU must support AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn $avx2($($arg: $ty),*) $(-> $ret)? {
            $portable($($arg),*)
        }

        /// # Safety
        /// The CPU must support AVX-512F and FMA.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f,fma")]
        unsafe fn $avx512($($arg: $ty),*) $(-> $ret)? {
            $portable($($arg),*)
        }

        $(#[$m])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                let (avx2, avx512) = $crate::physics::simd::wide_support();
                if avx512 {
                    // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                    return unsafe { $avx512($($arg),*) };
                }
                if avx2 {
                    // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                    return unsafe { $avx2($($arg),*) };
                }
            }
            $portable($($arg),*)
        }
    };
}

pub(crate) use multiversion;

/// Whether this CPU runs the AVX2 + FMA and the AVX-512F + FMA versions.
#[cfg(target_arch = "x86_64")]
pub(crate) fn wide_support() -> (bool, bool) {
    let fma = std::arch::is_x86_feature_detected!("fma");
    (
        fma && std::arch::is_x86_feature_detected!("avx2"),
        fma && std::arch::is_x86_feature_detected!("avx512f"),
    )
}
