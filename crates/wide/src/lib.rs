#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! [`wide`] is generic and `#[inline(always)]`, so it is compiled in the caller's crate, and
//! the closure with it: the AVX2 build of the caller's code is the one `#[target_feature]`
//! function below, into which the closure is inlined. A closure that is not inlined there (one
//! called through a pointer, or too large for LLVM) runs in the baseline build, AVX2 or not.
//!
//! The switch to the baseline build is a thread-local a test sets ([`set_baseline`]); a
//! caller passes [`baseline`] only in its test build, so that the release build tests nothing
//! but the CPU.
// One `unsafe` call, in `wide`: the AVX2 build, behind a run-time check.
#![deny(unsafe_code)]
#![warn(missing_docs)]

use std::cell::Cell;

/// Calls `f` compiled with AVX2 enabled when the CPU has it and `baseline` is false, else as
/// it is.
#[inline(always)]
#[allow(unsafe_code)]
pub fn wide<R>(baseline: bool, f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if !baseline && std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the CPU has AVX2, checked just above; nothing else is required of the caller.
        return unsafe { avx2(f) };
    }
    let _ = baseline;
    f()
}

thread_local! {
    static BASELINE: Cell<bool> = const { Cell::new(false) };
}

/// Whether a test asked this thread for the baseline build ([`set_baseline`]).
#[inline]
pub fn baseline() -> bool {
    BASELINE.get()
}

/// For tests: asks for the baseline build on this thread (`true`) or for the AVX2 one where
/// the CPU has it (`false`, the start).
pub fn set_baseline(on: bool) {
    BASELINE.set(on);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_builds_give_the_scalar_sums() {
        // Sums a scalar loop gives, lane by lane: exact in any register width.
        let a: [f32; 8] = std::array::from_fn(|i| i as f32 * 0.1);
        let b: [f32; 8] = std::array::from_fn(|i| 1.0 / (i as f32 + 1.0));
        let mut scalar = [0.0f32; 8];
        for (s, (x, y)) in scalar.iter_mut().zip(a.iter().zip(&b)) {
            *s = x + y;
        }
        for baseline in [false, true] {
            let lanes = wide(baseline, || {
                std::array::from_fn::<f32, 8, _>(|i| a[i] + b[i])
            });
            assert_eq!(lanes.map(f32::to_bits), scalar.map(f32::to_bits));
        }
    }

    #[test]
    fn the_switch_is_per_thread() {
        set_baseline(true);
        assert!(baseline());
        assert!(!std::thread::spawn(baseline).join().unwrap());
        set_baseline(false);
        assert!(!baseline());
    }
}
