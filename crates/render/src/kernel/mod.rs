//! The pass over one float type: compiled once by `single.rs` and once by
//! `double.rs`, each of which gives it `Real`, `Vec3`, the conversions and the matching
//! instantiations of `lumen-geometry` and `lumen-shading` (the kernel files take them from
//! `super::super`).

mod data;
mod tile;
mod trace;

pub use data::{RenderCamera, RenderGeometry, SceneView};
pub use trace::{
    render_frame, render_pass, render_rows, shade_pixel, trace, trace_observed, LightEval,
    PixelTrace,
};
