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
//!
//! Which build runs is a process-wide setting ([`set_kernels`]) that the program decides, not
//! this crate: by default the wide build where the processor has AVX2 and FMA; a front end (the
//! `cellsim` binary, the benchmarks, the Python module) or a test asks for the baseline build
//! with `set_kernels(Kernels::Baseline)`, the front ends when [`BASELINE_ENV`] is set.

use std::sync::atomic::{AtomicU8, Ordering};

/// Name of the environment variable that the front ends (the `cellsim` binary, the benchmarks,
/// the Python module) read at start-up: when it is set (to anything) they call
/// `set_kernels(Kernels::Baseline)`, the way to check from outside that both builds give the
/// same bits. This crate never reads the environment.
pub const BASELINE_ENV: &str = "CELLSIM_BASELINE_KERNELS";

/// Which build of the kernels runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Kernels {
    /// The AVX2 + FMA build where the processor has both, the baseline build elsewhere (the
    /// default).
    #[default]
    Widest,
    /// The baseline build everywhere.
    Baseline,
}

/// Not decided yet: the first kernel call detects the processor's features.
const UNDECIDED: u8 = 0;
/// The baseline build runs.
const BASELINE: u8 = 1;
/// The AVX2 + FMA build runs.
const WIDE: u8 = 2;

/// The build that runs, as one of the three values above.
static BUILD: AtomicU8 = AtomicU8::new(UNDECIDED);

/// Whether the processor supports AVX2 and FMA.
fn wide_supported() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Chooses the build of every kernel called from now on, in every thread. Both builds give the
/// same bits, so a change between two steps (or within one) changes no result, only the speed.
pub fn set_kernels(kernels: Kernels) {
    let build = match kernels {
        Kernels::Widest if wide_supported() => WIDE,
        Kernels::Widest | Kernels::Baseline => BASELINE,
    };
    BUILD.store(build, Ordering::Relaxed);
}

/// True when the wide build is to run: the processor supports AVX2 and FMA and
/// [`set_kernels`] did not ask for the baseline (detected once, then a cached value).
#[inline]
pub fn has_avx2() -> bool {
    match BUILD.load(Ordering::Relaxed) {
        WIDE => true,
        BASELINE => false,
        _ => {
            // A race with `set_kernels` keeps the caller's choice: only an undecided value is
            // replaced.
            let detected = if wide_supported() { WIDE } else { BASELINE };
            match BUILD.compare_exchange(UNDECIDED, detected, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => detected == WIDE,
                Err(chosen) => chosen == WIDE,
            }
        }
    }
}

/// Evaluates the expression `kernel(args...)` compiled with AVX2 and FMA when the processor has
/// both (and [`set_kernels`] did not ask for the baseline), else compiled for the baseline:
/// `simd_dispatch!(my_kernel, x, y)`.
///
/// Not part of the crate's API: it is exported for the workspace's crates whose kernels must
/// follow the same choice of build (`cellsim-integrator`'s kicks, `cellsim-sim`'s blow-up
/// check), and may change in any release.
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
