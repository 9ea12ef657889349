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
#![forbid(unsafe_code)]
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

/// [`lumen_wide::wide`]: the lanes in their AVX2 build where the CPU has it (eight f32 lanes
/// per instruction instead of four); a test can ask for the baseline build on its thread.
#[inline(always)]
fn wide<R>(f: impl FnOnce() -> R) -> R {
    lumen_wide::wide(cfg!(test) && lumen_wide::baseline(), f)
}
