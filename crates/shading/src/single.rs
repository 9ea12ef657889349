//! The model in f32: the fast path every render uses by default (re-exported at the crate root).
//!
//! `model.rs` is compiled once here and once in [`crate::double`], with `Real` and `Vec3` set
//! by each module, so the two precisions evaluate the very same formulas.

/// The working float type of this instantiation.
pub type Real = f32;
/// 3-vector of [`Real`].
pub type Vec3 = glam::Vec3;

#[path = "model.rs"]
mod model;

pub use model::*;

#[path = "lanes.rs"]
mod lanes;

pub use lanes::*;
