#![doc = include_str!("../README.md")]
//!
//! # Design
//!
//! The five-term luminance model of lumen as pure functions.
//!
//! Emission, ambient, diffuse, specular and transmission, for directional,
//! point and spot lights, exactly as lumen's scene contract states them
//! (`docs/scene-format.md`). Nothing here knows about rays, geometry, the ECS
//! or files: the caller brings the unit normal `n` at the hit, the unit
//! direction `v` of the incoming ray and, per light, whether it is occluded.
// One `unsafe` call, in `wide`: the AVX2 build of the lanes, behind a run-time check.
#![deny(unsafe_code)]
#![warn(missing_docs)]
// `single` and `double` compile the same model file, once per precision: that is the point.
#![allow(clippy::duplicate_mod)]

pub mod double;
// Hidden: its items are re-exported at the crate root, which is the stable path; the module
// only exists to compile the shared source once in f32 (beside `double`).
#[doc(hidden)]
pub mod single;

pub use single::*;

#[cfg(test)]
mod lanes_tests;
#[cfg(test)]
mod tests;

/// Calls `f` compiled with AVX2 enabled when the CPU has it (eight f32 lanes per instruction
/// instead of four), else as it is. The results are the same: the lanes' operations are exact
/// IEEE operations in any register width, and Rust never fuses a multiply and an add.
#[inline(always)]
#[allow(unsafe_code)]
fn wide<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && !narrow() {
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the CPU has AVX2, checked just above; nothing else is required of the caller.
        return unsafe { avx2(f) };
    }
    f()
}

#[cfg(test)]
thread_local! {
    /// Set by a test to run the lanes in the baseline build on this thread.
    static NARROW: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread's lanes are to run in the baseline build (tests only).
#[inline(always)]
fn narrow() -> bool {
    #[cfg(test)]
    return NARROW.get();
    #[cfg(not(test))]
    false
}
