//! The pass over one float type: compiled once by [`crate::single`] and once by
//! [`crate::double`], each of which gives it `Real`, `Vec3`, the conversions and the matching
//! instantiations of `lumen-geometry` and `lumen-shading`.

// The kernel files name these as `super::…`: the instantiation's types and conversions.
use super::{affine, geometry, real, real3, shading, to_f32, Real, Vec3};

mod data;
mod tile;
mod trace;

pub use data::{RenderCamera, RenderGeometry, SceneView};
pub use trace::{
    render_frame, render_pass, render_rows, shade_pixel, trace, trace_observed, LightEval,
    PixelTrace,
};
