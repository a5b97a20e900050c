//! Instruction-set selection at run time for the numeric kernels.
//!
//! Kernels are written once, as plain Rust over slices, and called through
//! [`simd_dispatch!`](crate::simd_dispatch): it compiles the call twice, for the baseline target
//! and inside a function with AVX2 and FMA enabled, and takes the wide version when the
//! processor has both (detected once, then a cached flag). Both versions execute the same
//! IEEE-754 operations in the same order — Rust never contracts `a * b + c` into a fused
//! multiply-add on its own and never reassociates — so results are bit-identical whichever
//! version runs, on any machine; the wider registers only let the compiler do several nodes at
//! once. Where a kernel asks for a fused multiply-add (`f64::mul_add`), the result is the
//! correctly rounded `a * b + c` in both versions: one instruction in the wide one, a call of the
//! C library's `fma` in the baseline (which computes it in software on a processor without FMA,
//! slowly but with the same bits). Kernels meant for this are `#[inline(always)]` so that they
//! are compiled into the wide function.

/// Name of the environment variable that, when set (to anything) before the first kernel runs,
/// forces the baseline build everywhere: the way to check that both builds give the same bits.
pub const BASELINE_ENV: &str = "CELLSIM_BASELINE_KERNELS";

/// True when the wide build is to run: the processor supports AVX2 and FMA and [`BASELINE_ENV`]
/// is not set (decided once, then a cached flag).
#[inline]
pub fn has_avx2() -> bool {
    static WIDE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *WIDE.get_or_init(|| {
        let supported = {
            #[cfg(target_arch = "x86_64")]
            {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                false
            }
        };
        supported && std::env::var_os(BASELINE_ENV).is_none()
    })
}

/// Evaluates the expression `kernel(args...)` compiled with AVX2 and FMA when the processor has
/// both, else compiled for the baseline: `simd_dispatch!(my_kernel(x, y))`.
///
/// `kernel` must be a function (`#[inline(always)]`, so that it is compiled into the AVX2 copy;
/// the closure that calls it is `#[inline(always)]` too, or a large kernel stays in a
/// separate baseline function and the AVX2 copy runs baseline code).
/// The macro expands to a call of a local `#[target_feature(enable = "avx2,fma")]` function
/// behind a run-time check; the `unsafe` it needs is confined to this expansion.
#[macro_export]
macro_rules! simd_dispatch {
    ($kernel:path, $($arg:expr),* $(,)?) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            #[inline]
            fn wide<A, R>(f: A) -> R
            where
                A: FnOnce() -> R,
            {
                f()
            }
            if $crate::simd::has_avx2() {
                // SAFETY: the processor supports AVX2 and FMA (checked just above), the only
                // requirement of calling a function compiled with `target_feature(avx2,fma)`.
                #[allow(unsafe_code)]
                let r = unsafe { wide(#[inline(always)] || $kernel($($arg),*)) };
                r
            } else {
                $kernel($($arg),*)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            $kernel($($arg),*)
        }
    }};
}
